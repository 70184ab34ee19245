"""``--config FILE.toml``: one table of option defaults per command, checked strictly.

Every table must name a command and every key one of its options (long name,
dashes or underscores); each value must have the option's type exactly -- an
integer option takes an integer (``3.7`` is refused, not truncated), a number
option a finite number (TOML's ``1e400`` is infinite), a flag ``true`` or
``false``, a text option a string -- and pass the option's own range check.
Anything else is a one-line usage error (exit 2) naming the file, the table and
the key, with the nearest valid name for a misspelling.
"""

from __future__ import annotations

import difflib
import importlib
import math
import tomllib
from pathlib import Path
from typing import IO, Any

import click


class ConfigError(click.UsageError):
    """A bad --config file: shown as one ``Error: ...`` line, exit code 2."""

    def show(self, file: IO[Any] | None = None) -> None:
        """Print the error as one ``Error: ...`` line on stderr (or ``file``)."""
        click.echo(f"Error: {self.format_message()}", err=True, file=file)


def _suggest(name: str, choices) -> str:
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def _kind(value) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    return f"a {type(value).__name__}"


def option_names(cmd: click.Command) -> dict[str, click.Option]:
    """Config spellings (``param_name`` and each long option with ``_`` for ``-``) -> option."""
    out: dict[str, click.Option] = {}
    for p in cmd.params:
        if not isinstance(p, click.Option) or p.name in (None, "help"):
            continue
        out[p.name] = p
        for o in p.opts:
            if o.startswith("--"):
                out[o[2:].replace("-", "_")] = p
    return out


def check_value(value: Any, opt: click.Option, cmd: click.Command, where: str) -> Any:
    """``value`` converted by ``opt``'s type, or :class:`ConfigError` naming ``where``."""
    t = opt.type
    if opt.is_flag and not opt.count:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {_kind(value)} ({value!r})")
        return value
    if isinstance(value, (dict, list)) or isinstance(value, bool):
        raise ConfigError(f"{where}: expected {_expected(t)}, got {_kind(value)}")
    if isinstance(t, click.types.IntParamType):
        if not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {_kind(value)} ({value!r})")
    elif isinstance(t, click.types.FloatParamType):
        if not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: expected a number, got {_kind(value)} ({value!r})")
        if not math.isfinite(value):
            raise ConfigError(f"{where}: expected a finite number, got {value!r}")
    elif isinstance(t, (click.Choice, click.Path)):
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {_kind(value)} ({value!r})")
    elif isinstance(t, click.types.StringParamType):
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"{where}: expected a finite number or a string, got {value!r}")
        if not isinstance(value, (str, int, float)):
            raise ConfigError(f"{where}: expected a string, got {_kind(value)}")
        value = str(value)
    try:
        return t.convert(value, opt, click.Context(cmd))
    except click.BadParameter as exc:
        raise ConfigError(f"{where}: {exc.message}") from None


def _expected(t) -> str:
    if isinstance(t, click.types.IntParamType):
        return "an integer"
    if isinstance(t, click.types.FloatParamType):
        return "a number"
    return "a string"


def load_config(path: str | Path, commands: dict[str, click.Command] | None = None) -> dict:
    """Read and check the TOML file at ``path``; return click's ``default_map``.

    Parameters
    ----------
    commands : dict, optional
        Command name -> click command (default: every chaosynth command).

    Raises
    ------
    ConfigError
        For a missing or unreadable file, invalid TOML, an unknown table or key,
        or a value of the wrong type or out of range.
    """
    from chaosynth.cli.main import COMMANDS
    from chaosynth.errors import InputError
    from chaosynth.io.paths import input_file

    p = Path(path)
    try:
        input_file(p, folder_ok=True)
    except InputError as exc:
        if p.exists():  # a device, FIFO or socket: reading it would never end
            raise ConfigError(str(exc)) from None
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{p}: is a folder, not a TOML file") from None
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read ({exc.strerror or exc})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: not valid TOML ({' '.join(str(exc).split())})") from None
    default_map: dict[str, dict] = {}
    for table, body in data.items():
        if not isinstance(body, dict):
            raise ConfigError(f"{p}: top-level key {table!r} must be a table named after a command, e.g. [texture]")
        if commands is not None:
            cmd = commands.get(table)
        else:
            cmd = importlib.import_module(f"chaosynth.cli.{table}").command if table in COMMANDS else None
        if cmd is None:
            raise ConfigError(
                f"{p}: [{table}]: no such command{_suggest(table, COMMANDS)} (tables: {', '.join(COMMANDS)})"
            )
        names = option_names(cmd)
        out: dict = {}
        for key, value in body.items():
            norm = key.replace("-", "_")
            where = f"{p}: [{table}] {key}"
            opt = names.get(norm)
            if opt is None:
                hint = _suggest(norm, names)
                raise ConfigError(f"{where}: no such option of {table}{hint.replace('_', '-') if hint else ''}")
            if opt.name in out:
                raise ConfigError(f"{where}: set twice (as {opt.name!r} too)")
            out[opt.name] = check_value(value, opt, cmd, where)
        default_map[table] = out
    return default_map
