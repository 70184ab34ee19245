"""The ``chaosynth`` command group: --config TOML into click's defaults, errors to exit codes."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from chaosynth import __version__
from chaosynth.errors import ChaosynthError

COMMANDS = ("analyze", "series", "texture", "mocap", "evaluate", "batch")
#: What to change after a MemoryError, per command (the largest costs first).
OOM_HINTS = {
    "texture": "ask for fewer --frames (the new frames are held in memory), or a smaller --patch or fewer --jobs",
    "batch": "use a smaller --frames-factor, or a smaller --patch or fewer --jobs",
    "mocap": "ask for fewer --frames",
    "series": "ask for fewer --steps, or leave out --auto on a long series",
    "evaluate": "use a smaller --length or --max-frames (or --downscale for a video)",
    "analyze": "use a shorter input or a smaller --max-lag / --max-dim",
}


def _load_config(ctx: click.Context, _param, value):
    if value is None:
        return None
    from chaosynth.cli.config import load_config

    ctx.default_map = {**(ctx.default_map or {}), **load_config(value)}
    return Path(value)


class _Group(click.Group):
    """Lazy subcommands (fast start-up) and one-line errors."""

    def list_commands(self, ctx):
        return list(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        import importlib

        try:
            mod = importlib.import_module(f"chaosynth.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"chaosynth.cli.{name}":
                return None
            raise
        return mod.command

    def invoke(self, ctx):
        from chaosynth.cli.signals import signals_as_interrupts
        from chaosynth.io.atomic import command_scope

        try:
            with signals_as_interrupts(), command_scope():
                return super().invoke(ctx)
        except ChaosynthError as exc:
            click.echo(f"Error: {exc}", err=True)
            ctx.exit(1)
        except MemoryError:
            click.echo(
                f"Error: out of memory; {OOM_HINTS.get(ctx.invoked_subcommand, 'try a smaller input')}", err=True
            )
            ctx.exit(1)
        except OSError as exc:
            click.echo(f"Error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), err=True)
            ctx.exit(1)
        except KeyboardInterrupt as exc:
            from chaosynth.cli.signals import Terminated

            if not isinstance(exc, Terminated):
                exc = Terminated(2)  # a KeyboardInterrupt raised by Python itself (SIGINT)
            click.echo(f"Error: {exc.message}", err=True)
            ctx.exit(exc.exit_code)


@click.group(cls=_Group, context_settings={"help_option_names": ["--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="chaosynth")
@click.option(
    "--config",
    type=click.Path(dir_okay=False),
    callback=_load_config,
    is_eager=True,
    expose_value=False,
    help="TOML file of defaults: one [command] table each (flags on the command line win).",
)
def main() -> None:
    """Make short recordings of repetitive motion last as long as you like.

    Each pixel (or mocap channel) is treated as a time series of a deterministic
    nonlinear system: delay-embedded into a phase space and continued by kernel
    regression over its nearest neighbours on the attractor.
    """


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
