"""What several commands share.

Which kind an input is, where its skeleton is, reading a series for a model,
the series commands' lag/dimension selection (``--select``, ``--tune-kh``), and
what the texture commands start and count for a method (a worker pool, the
progress bar's unit).

Command modules (``cli/<command>.py``) import from here and from :mod:`chaosynth.cli.options`, never from
each other (``tests/test_layers.py`` checks it).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

import click
import numpy as np

from chaosynth import presets
from chaosynth.embedding.skill import SELECT_METHODS, SERIES_SELECT, SERIES_TUNE_KH
from chaosynth.errors import InputError

if TYPE_CHECKING:
    from chaosynth.embedding.skill import SkillSelection
    from chaosynth.io.series import Series
    from chaosynth.params import PredictParams

__all__ = ["VIDEO_SUFFIXES", "find_skeleton", "input_kind", "is_video", "load_for_model", "needs_executor",
           "progress_unit", "resolve_select", "select_option", "selection_line", "tune_kh_option"]  # fmt: skip

#: Suffixes read as videos (a folder is a PNG sequence).
VIDEO_SUFFIXES = (".avi", ".mp4", ".mkv", ".mov", ".gif", ".webm")


def needs_executor(params: PredictParams, scheduler: str | None) -> bool:
    """Whether a texture command starts an executor: for a method with workers, or a named scheduler.

    A named scheduler is always connected to, so a wrong address fails whatever the method.
    """
    from chaosynth.texture.pipeline import uses_workers

    return bool(scheduler) or uses_workers(params)


def progress_unit(params: PredictParams) -> str:
    """What a texture command's progress bar counts: ``frames`` (coherent) or ``patches``."""
    return "frames" if params.method == "coherent" else "patches"


def is_video(path: Path) -> bool:
    """A video file by extension, or a folder (of PNG frames)."""
    return path.suffix.lower() in VIDEO_SUFFIXES or path.is_dir()


def input_kind(path: Path) -> str:
    """``video``, ``mocap`` or ``series`` by extension (a folder is a PNG sequence)."""
    if path.is_dir() or path.suffix.lower() in VIDEO_SUFFIXES:
        return "video"
    if path.suffix.lower() == ".amc":
        return "mocap"
    return "series"


def find_skeleton(amc: Path) -> Path:
    """The ASF beside ``amc``.

    Same stem (``walk.amc`` -> ``walk.asf``), or the CMU subject prefix
    (``07_01.amc`` -> ``07.asf``).
    """
    tried = [amc.with_suffix(".asf")]
    m = re.match(r"^(.+?)_[^_]+$", amc.stem)
    if m:
        tried.append(amc.with_name(m.group(1) + ".asf"))
    for p in tried:
        if p.is_file():
            return p
    names = " or ".join(p.name for p in tried)
    raise InputError(f"{amc.name}: no skeleton found beside it (looked for {names}); pass --asf SKELETON.asf")


def load_for_model(path: str, *, min_length: int = presets.SERIES_MIN_LENGTH) -> tuple[Series, list[str]]:
    """Read a series file and check it can be modelled; errors name the file."""
    from chaosynth.io.series import read_series

    s = read_series(path)
    name = Path(path).name
    t, c = s.values.shape
    if t < min_length:
        raise InputError(f"{name}: {t} row(s); at least {min_length} time steps are needed to embed a series")
    rng = np.ptp(s.values, axis=0)
    const = rng == 0
    if const.all():
        raise InputError(f"{name}: every channel is constant; there is no dynamics to model")
    return s, [s.names[i] for i in np.flatnonzero(const)]


# ------------------------------------------------------------------ series: lag/dimension selection

select_option = click.option(
    "--select",
    type=click.Choice(SELECT_METHODS),
    default=None,
    help=f"Lag and dimension by mutual information + FNN, or by held-out forecast skill near that choice "
    f"(default: {SERIES_SELECT}, or mi-fnn when --lag/--dim are given).",
)
tune_kh_option = click.option(
    "--tune-kh/--no-tune-kh",
    default=SERIES_TUNE_KH,
    show_default=True,
    help="With --select skill: also choose --neighbours and --bandwidth by skill (unless given).",
)


def resolve_select(select: str | None, *, fixed: bool, n_samples: int, kernel: bool = True) -> str:
    """The explicit method, else skill unless lags/dims are fixed, the model is a baseline or the series too short."""
    from chaosynth.embedding.skill import enough_samples

    if select is not None:
        return select
    return "mi-fnn" if fixed or not kernel or not enough_samples(n_samples) else SERIES_SELECT


def selection_line(sel: SkillSelection) -> str:
    """One line: both choices and their held-out errors."""

    def fmt(est):
        return ", ".join(f"{int(l)}/{int(d)}" for l, d in zip(est.lags, est.dims))

    return (
        f"lag/dim by MI+FNN {fmt(sel.base)} (held-out error {sel.base_score:.4g}); by skill {fmt(sel.estimate)}, "
        f"N_n {sel.neighbours}, h {sel.bandwidth:g} (held-out error {sel.score:.4g}); "
        f"{sel.n_origins} origins x {sel.horizon} steps in the last {sel.n_validation} samples"
    )
