"""Command-line interface (click): one module per command, plus the options, config and signal handling they share."""
