"""``chaosynth texture``: extend a dynamic-texture clip (read -> synthesize -> write)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import click

from chaosynth import presets
from chaosynth.cli.options import (
    FPS,
    Progress,
    emit_json,
    force_option,
    info,
    info_notes,
    json_option,
    model_options,
    predict_params,
    quiet_option,
    texture_grid_options,
)
from chaosynth.errors import InputError

# The defaults live in chaosynth.presets; these names stay importable.
TEXTURE_MODEL = presets.TEXTURE_MODEL
TEXTURE_METHOD = presets.TEXTURE_METHOD
MIN_FRAMES = presets.TEXTURE_MIN_FRAMES


def _no_op() -> None:
    """The closer when no executor was started."""


def default_output(inp: Path) -> Path:
    """The default output path beside ``inp``: ``<dir>.synth`` for a folder, else ``<stem>.synth<suffix>``."""
    if inp.is_dir():
        return inp.with_name(inp.name + ".synth")
    return inp.with_name(f"{inp.stem}.synth{inp.suffix}")


@click.command("texture")
@click.argument("input", type=click.Path())
@click.option(
    "-o",
    "--output",
    type=click.Path(),
    default=None,
    help="Output video (.avi/.mkv lossless FFV1, .mp4 H.264, .gif) or a folder of PNGs. "
    "Default: <stem>.synth.<ext> next to INPUT.",
)
@click.option("--frames", "-n", type=click.IntRange(min=1), required=True, help="Total length of the output in frames.")
@texture_grid_options
@click.option("--fps", type=FPS, default=None, help="Output frame rate (default: the input's).")
@click.option(
    "--start", type=click.IntRange(min=0), default=None, help="Frame the synthesis continues from (default: the last)."
)
@click.option(
    "--input-frames",
    type=click.IntRange(min=1),
    default=None,
    help="Use only the first N frames of INPUT (e.g. to leave out an ending that is not texture).",
)
@click.option("--continuation-only", is_flag=True, help="Write only the new frames.")
@click.option("--crf", type=click.IntRange(0, 51), default=18, show_default=True, help="H.264 quality for .mp4 output.")
@model_options(**presets.command_defaults("texture"))
@quiet_option
@force_option
@json_option
def command(
    input: str,
    output: str | None,
    frames: int,
    patch: int | None,
    overlap: int | None,
    jobs: int | None,
    scheduler: str | None,
    gray: bool,
    fps: float | None,
    start: int | None,
    input_frames: int | None,
    continuation_only: bool,
    crf: int,
    quiet: bool,
    force: bool,
    as_json: bool,
    **kw: Any,
) -> None:
    """Extend the dynamic texture INPUT to FRAMES frames.

    The output starts with the input clip unchanged and continues it from its
    last frame (or --start).  Each PATCHxPATCH neighbourhood is one multivariate
    series (one channel per pixel and colour), embedded and predicted jointly.
    """
    from chaosynth.cli.common import needs_executor, progress_unit
    from chaosynth.io.atomic import check_output
    from chaosynth.io.video import VideoWriter, output_kind, read_video
    from chaosynth.parallel import make_executor
    from chaosynth.texture.pipeline import synthesize_texture

    t_start = time.perf_counter()
    inp = Path(input)
    out = Path(output) if output else default_output(inp)
    check_output(out, force=force, inputs=[inp], directory=output_kind(out) == "png")
    if patch is not None and overlap is not None and overlap >= patch:
        raise InputError(f"--overlap {overlap} must be smaller than --patch {patch}")
    params = predict_params(kw, standardize=presets.TEXTURE_STANDARDIZE)
    clip = read_video(inp, gray=gray, max_frames=input_frames)
    info_notes(clip.notes, quiet)
    t = clip.n_frames
    if t < 2:
        raise InputError(f"{inp.name}: has {t} frame(s); a clip needs at least {MIN_FRAMES} frames to model its motion")
    if t < MIN_FRAMES:
        raise InputError(f"{inp.name}: {t} frames are too short for the embedding; give at least {MIN_FRAMES}")
    s = t - 1 if start is None else start
    if s >= t:
        raise InputError(f"--start {s} is beyond the last frame ({t - 1}) of {inp.name}")
    if frames < s + 1:
        raise InputError(f"--frames {frames} is shorter than the {s + 1} input frames kept; ask for at least {s + 1}")
    n_new = frames - (s + 1)
    from chaosynth.resources import check_texture_memory

    check_texture_memory(
        clip.frames.shape, n_new, patch=patch, jobs=jobs, method=params.method, option=f"--frames {frames}"
    )
    info(
        f"{inp.name}: {t} frames {clip.width}x{clip.height}x{clip.channels} at {clip.fps:g} fps; "
        f"synthesizing {n_new} frames",
        quiet,
    )
    t_read = time.perf_counter()
    executor, close = make_executor(jobs, scheduler) if needs_executor(params, scheduler) else (None, _no_op)
    bar = Progress(progress_unit(params), quiet)
    try:
        new, stats = synthesize_texture(
            clip.frames,
            n_new,
            params=params,
            patch=patch,
            overlap=overlap,
            start=s,
            executor=executor,
            on_progress=bar,
            on_stage=lambda m: info(m, quiet),
        )
    finally:
        bar.close()
        close()
    t_synth = time.perf_counter()
    rate = fps or clip.fps
    shape = clip.frames.shape[1:]
    with VideoWriter(out, rate, shape, crf=crf) as writer:
        if not continuation_only:
            for f in clip.frames[: s + 1]:
                writer.write(f)
        for f in new:
            writer.write(f)
    t_end = time.perf_counter()
    stats.pop("border_lines", None)
    summary = {
        "input": str(inp),
        "output": str(out),
        "input_frames": t,
        "output_frames": (0 if continuation_only else s + 1) + n_new,
        "synthesized_frames": n_new,
        "start": s,
        "size": [clip.height, clip.width, clip.channels],
        "fps": rate,
        "input_notes": list(clip.notes),
        **stats,
        "timing": {
            "read": round(t_read - t_start, 3),
            "synthesize": round(t_synth - t_read, 3),
            "write": round(t_end - t_synth, 3),
            "total": round(t_end - t_start, 3),
        },
    }
    if as_json:
        emit_json(summary)
    else:
        lag, dim = stats.get("lag"), stats.get("dim")
        if isinstance(lag, dict):  # per-patch kernel: lag/dimension histograms over pixels
            how = f"lag median {lag.get('median')}, dim median {dim.get('median')}"
        else:
            grid = f"strips {stats.get('patch')} px wide" if stats.get("strips") else f"patch {stats.get('patch')}"
            how = f"{stats.get('method')}, {grid}, lag {lag}, dim {dim}"
        info(f"wrote {out}: {summary['output_frames']} frames in {summary['timing']['total']:.1f} s ({how})", quiet)
