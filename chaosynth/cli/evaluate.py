"""``chaosynth evaluate``: every method on the same split, one table (held-out, long, in-sample)."""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from chaosynth import presets
from chaosynth.cli.common import VIDEO_SUFFIXES, find_skeleton, input_kind, load_for_model  # noqa: F401 - VIDEO_SUFFIXES importable here as before
from chaosynth.cli.options import (
    FPS,
    FiniteFloat,
    Progress,
    emit_json,
    force_option,
    info,
    jobs_option,
    json_option,
    quiet_option,
)
from chaosynth.errors import InputError, ParameterError

if TYPE_CHECKING:
    from chaosynth.params import PredictParams

#: Methods in table order when --methods is not given (then any other registered one).
METHOD_ORDER = (
    "coherent",
    "kernel",
    "lds",
    "lds-stable",
    "lds-noisefree",
    "lds-det",
    "pca-ar",
    "loop",
    "last",
    "video-texture",
)


def parse_methods(value: str | None, kind: str = "video") -> list[str]:
    """``"kernel,lds"`` -> names, checked against the registry (default: all, in table order).

    ``coherent`` (the texture command's renderer) exists for videos only.
    """
    from chaosynth.predict import available_methods

    known = available_methods() + (["coherent"] if kind == "video" else [])
    if value is None:
        return [m for m in METHOD_ORDER if m in known] + [m for m in known if m not in METHOD_ORDER]
    names = [v.strip() for v in value.split(",") if v.strip()]
    if not names:
        raise ParameterError("--methods: give at least one method, e.g. kernel,lds,loop")
    bad = [n for n in names if n not in known]
    if bad:
        raise ParameterError(f"--methods: unknown method {bad[0]!r}; choose from {', '.join(known)}")
    seen = []
    for n in names:
        if n not in seen:
            seen.append(n)
    return seen


def command_defaults(ctx: click.Context | None, name: str) -> dict:
    """Model option defaults of the command ``name``.

    :func:`chaosynth.presets.command_defaults`, updated by its --config table
    (already checked against that command's options).
    """
    out = presets.command_defaults(name)
    root = ctx.find_root() if ctx is not None else None
    if root is not None and root.default_map:
        out.update(root.default_map.get(name, {}))
    return out


def method_params(defaults: dict, methods: list[str], **extra: Any) -> dict[str, PredictParams]:
    """One PredictParams per method: the command's defaults with ``method`` replaced."""
    from chaosynth.cli.options import predict_params

    base = predict_params(dict(defaults), **extra)  # takes the model options it knows, ignores the rest
    return {m: replace(base, method=m) for m in methods}


def _crop(value: str | None):
    if value is None:
        return None
    try:
        vals = tuple(int(v) for v in value.split(","))
    except ValueError:
        vals = ()
    if len(vals) != 4 or min(vals) < 0 or vals[2] < 1 or vals[3] < 1:
        raise ParameterError(f"--crop {value!r}: expected ROW,COL,HEIGHT,WIDTH in pixels, e.g. 0,0,64,64")
    return vals


class _Stages:
    """One stderr progress bar per stage label."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.label: str | None = None
        self.bar: Progress | None = None

    def __call__(self, label: str, done: int, total: int) -> None:
        if self.quiet:
            return
        if label != self.label or self.bar is None:
            self.close()
            self.label, self.bar = label, Progress(label, self.quiet)
        self.bar(done, total)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


@click.command("evaluate")
@click.argument("input", type=click.Path())
@click.option(
    "--methods",
    default=None,
    help="Comma list of methods (default: all: coherent (videos only), kernel, lds, lds-stable, lds-noisefree, "
    "lds-det, pca-ar, loop, last, video-texture).",
)
@click.option(
    "--train-fraction",
    type=FiniteFloat(),
    default=presets.EVAL_TRAIN_FRACTION,
    show_default=True,
    help="Held-out split: train on this share of the frames, predict the rest (strictly between 0 and 1).",
)
@click.option(
    "--length",
    type=FiniteFloat(),
    default=presets.EVAL_LENGTH,
    show_default=True,
    help="Long synthesis length as a multiple of the input length (> 1).",
)
@click.option(
    "--report",
    type=click.Path(file_okay=False),
    default=None,
    help="Write a folder with report.html, PNG plots and side-by-side clips.",
)
@click.option("--gray", is_flag=True, help="Video: evaluate the grey-level clip.")
@click.option("--crop", default=None, help="Video: keep the window ROW,COL,HEIGHT,WIDTH (input pixels) first.")
@click.option(
    "--downscale",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Video: average NxN pixel blocks (after --crop).",
)
@click.option("--max-frames", type=click.IntRange(min=1), default=None, help="Use only the first N frames/samples.")
@click.option(
    "--asf",
    type=click.Path(dir_okay=False),
    default=None,
    help="AMC input: skeleton (default: beside INPUT, same stem or CMU subject prefix 07_01.amc -> 07.asf).",
)
@click.option("--fps", type=FPS, default=None, help="Frame rate (default: the video's; 120 for AMC).")
@jobs_option("Worker processes for the kernel model's patches (default: all cores; at most the core count).")
@click.option(
    "--scheduler",
    default=None,
    help="dask.distributed scheduler address for the kernel model's patches, or 'local' for a LocalCluster.",
)
@quiet_option
@force_option
@json_option
@click.pass_context
def command(
    ctx: click.Context,
    input: str,
    methods: str | None,
    train_fraction: float,
    length: float,
    report: str | None,
    gray: bool,
    crop: str | None,
    downscale: int,
    max_frames: int | None,
    asf: str | None,
    fps: float | None,
    jobs: int | None,
    scheduler: str | None,
    quiet: bool,
    force: bool,
    as_json: bool,
) -> None:
    """Compare forecasting methods on INPUT: one row per method.

    INPUT is a video, an AMC motion (its ASF beside it) or a series (CSV, NPY,
    text).  Three protocols, the same split for every method:

    \b
    held-out   train on the first --train-fraction of the frames, roll out
               from the last training frame, compare with the true rest
               (MSE/PSNR/SSIM at 1, 5, 10, 25 frames and all; mocap: joint-
               angle and joint-position error; series: NRMSE), valid time;
    long       train on everything, synthesize --length x the input: stability,
               seams, jumps, saturation, near-copies, spectrum and histogram
               distance over the source-halves distance (1.0 = as close as the
               source is to itself); videos: the appearance of the frames
               (grain, seam score, structure, off-palette colour), and
               --report draws a contact sheet;
    in-sample  the paper's Tables 1-2: synthesize from an early training frame
               and compare with the source (copying the input scores 0).

    Each method uses the defaults of the command that would synthesize INPUT
    (texture, mocap or series), including their --config tables.
    """  # noqa: D301 - click needs the real \b (backspace) character to keep a paragraph unwrapped
    from chaosynth import evaluate as E
    from chaosynth.io.atomic import check_output

    t0 = time.perf_counter()
    from chaosynth.io.paths import input_file

    inp = input_file(input, folder_ok=True)
    kind = input_kind(inp)
    names = parse_methods(methods, kind)
    E.check_fraction(train_fraction)  # before any reading
    E.check_length(length)
    if kind != "video":
        for flag, val in (("--gray", gray or None), ("--crop", crop), ("--downscale", None if downscale == 1 else 1)):
            if val is not None:
                raise InputError(f"{flag} applies to video input only")
    if kind != "mocap" and asf is not None:
        raise InputError("--asf applies to AMC input only")
    crop_box = _crop(crop)
    if report is not None:
        check_output(report, force=force, inputs=[inp], directory=True)
    stages = _Stages(quiet)
    keep = report is not None
    try:
        if kind == "video":
            ev, described = _video(
                ctx,
                inp,
                names,
                train_fraction,
                length,
                gray,
                crop_box,
                downscale,
                max_frames,
                fps,
                jobs,
                stages,
                keep,
                quiet,
                scheduler,
            )
        elif kind == "mocap":
            ev, described = _mocap(ctx, inp, names, train_fraction, length, asf, fps, max_frames, stages, keep, quiet)
        else:
            ev, described = _series(ctx, inp, names, train_fraction, length, max_frames, stages, keep, quiet)
    finally:
        stages.close()
    summary = {"input": str(inp), **described, **ev.summary}
    t_eval = time.perf_counter()
    if report is not None:
        from chaosynth.report import write_report

        info(f"writing report {report}...", quiet)
        write_report(report, ev, summary, title=inp.name)
        summary["report"] = str(Path(report) / "report.html")
    summary["seconds_total"] = round(time.perf_counter() - t0, 3)
    summary["seconds_report"] = round(time.perf_counter() - t_eval, 3) if report is not None else 0.0
    for name, errs in summary["errors"].items():
        for section, msg in errs.items():
            info(f"note: {name} {section} failed: {msg}", quiet)
    if as_json:
        emit_json(summary)
        return
    click.echo(E.format_table(summary))
    click.echo("")
    for line in E.COLUMN_NOTES[kind]:
        click.echo(f"* {line}")
    info(
        f"{len(names)} method(s) in {summary['seconds_total']:.1f} s"
        + (f"; report {summary['report']}" if report is not None else ""),
        quiet,
    )


def _video(
    ctx,
    inp,
    names,
    train_fraction,
    length,
    gray,
    crop,
    downscale,
    max_frames,
    fps,
    jobs,
    stages,
    keep,
    quiet,
    scheduler=None,
):
    from chaosynth import evaluate as E
    from chaosynth.io.video import read_video
    from chaosynth.parallel import make_executor

    d = command_defaults(ctx, "texture")
    params = method_params(d, names, standardize=presets.TEXTURE_STANDARDIZE)
    clip = read_video(inp, gray=gray, max_frames=max_frames)
    frames, notes = E.prepare_frames(clip.frames, crop=crop, downscale=downscale, gray=gray and not clip.is_gray)
    if max_frames is not None and clip.n_frames >= max_frames:
        notes.insert(0, f"first {max_frames} frames read")
    notes[:0] = clip.notes
    t, h, w, c = frames.shape
    info(
        f"{inp.name}: {clip.n_frames} frames {clip.width}x{clip.height}x{clip.channels}"
        + (f"; evaluated as {t} frames {w}x{h}x{c} ({'; '.join(notes)})" if notes else ""),
        quiet,
    )
    from chaosynth.resources import check_texture_memory

    check_texture_memory(
        frames.shape,
        int(round(length * t)) - t,
        patch=d["patch"],
        jobs=jobs,
        method="kernel" if "kernel" in names else "baseline",
        option=f"--length {length:g}",
    )
    executor, close = make_executor(jobs, scheduler) if "kernel" in names else (None, lambda: None)
    try:
        ev = E.evaluate_video(
            frames,
            params,
            train_fraction=train_fraction,
            length=length,
            patch=d["patch"],
            overlap=d["overlap"],
            executor=executor,
            on_progress=stages,
            keep_outputs=keep,
        )
    finally:
        close()
    ev.fps = float(fps or clip.fps)
    return ev, {"preprocessing": notes, "fps": ev.fps, "source_size": [clip.height, clip.width, clip.channels]}


def _mocap(ctx, inp, names, train_fraction, length, asf, fps, max_frames, stages, keep, quiet):
    from chaosynth import evaluate as E
    from chaosynth.io.paths import input_file
    from chaosynth.mocap.amc import read_amc
    from chaosynth.mocap.asf import read_asf

    input_file(inp)
    skel_path = Path(asf) if asf is not None else find_skeleton(inp)
    input_file(skel_path)
    d = command_defaults(ctx, "mocap")
    extra = {"standardize": d["standardize"]} if "standardize" in d else {}
    params = method_params(d, names, **extra)
    rate = float(fps or presets.MOCAP_FPS)
    skeleton = read_asf(skel_path)
    motion = read_amc(inp, skeleton, fps=rate)
    values = motion.values
    notes = []
    if max_frames is not None and max_frames < len(values):
        notes.append(f"first {max_frames} of {len(values)} frames")
        values = values[:max_frames]
    info(f"{inp.name}: {len(values)} frames, {skeleton.n_channels} channels ({skel_path.name}) at {rate:g} fps", quiet)
    from chaosynth.resources import check_motion_memory

    check_motion_memory(len(values), values.shape[1], int(round(length * len(values))), option=f"--length {length:g}")
    ev = E.evaluate_motion(
        skeleton,
        values,
        params,
        fps=rate,
        train_fraction=train_fraction,
        length=length,
        on_progress=stages,
        keep_outputs=keep,
    )  # the pipeline's own model options
    return ev, {"skeleton": str(skel_path), "preprocessing": notes}


def _series(ctx, inp, names, train_fraction, length, max_frames, stages, keep, quiet):
    from chaosynth import evaluate as E

    d = command_defaults(ctx, "series")
    params = method_params(d, names)
    s, constant = load_for_model(str(inp))
    values = s.values
    notes = []
    if max_frames is not None and max_frames < len(values):
        notes.append(f"first {max_frames} of {len(values)} samples")
        values = values[:max_frames]
    info(f"{inp.name}: {len(values)} samples x {values.shape[1]} channel(s)", quiet)
    from chaosynth.resources import check_motion_memory

    check_motion_memory(
        len(values), values.shape[1], int(round(length * len(values))), option=f"--length {length:g}", unit="samples"
    )
    ev = E.evaluate_series(
        values, params, train_fraction=train_fraction, length=length, on_progress=stages, keep_outputs=keep
    )
    ev.names = list(s.names)
    return ev, {"channels_names": list(s.names), "preprocessing": notes}


__all__ = ["command", "input_kind", "parse_methods", "command_defaults", "method_params"]
