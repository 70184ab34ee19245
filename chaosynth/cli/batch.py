"""``chaosynth batch``: extend every clip in a folder (the texture pipeline, file after file).

Each clip is read, continued by :func:`chaosynth.texture.extend.extend_clip`
(in this process, with one executor shared by all clips) and written atomically
to ``OUTDIR/<stem>.synth<ext>``.  A clip whose output already exists is skipped
unless ``--force``, so an interrupted batch resumes where it stopped (outputs
appear only when complete).  One bad clip does not stop the others; the exit
code is 1 when any clip failed.
"""

from __future__ import annotations

import concurrent.futures as cf
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from chaosynth import presets
from chaosynth.cli.options import (
    MAX_FRAMES_FACTOR,
    FiniteFloat,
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
from chaosynth.errors import ChaosynthError, InputError
from chaosynth.presets import TEXTURE_MIN_FRAMES as MIN_FRAMES  # noqa: F401 (kept importable)

if TYPE_CHECKING:
    from chaosynth.params import PredictParams

WRITABLE = (".avi", ".mkv", ".mp4", ".gif")


def output_for(inp: Path, outdir: Path, ext: str | None) -> Path:
    """``OUTDIR/<stem>.synth<ext>``; a PNG folder gives a folder ``<name>.synth``."""
    if inp.is_dir():
        return outdir / f"{inp.name}.synth"
    suffix = ext or (inp.suffix.lower() if inp.suffix.lower() in WRITABLE else ".avi")
    return outdir / f"{inp.stem}.synth{suffix}"


def _is_output_name(p: Path) -> bool:
    return p.name.endswith(".synth") or p.stem.endswith(".synth")


def list_inputs(folder: Path, pattern: str, outdir: Path) -> list[Path]:
    """Entries of ``folder`` matching ``pattern``, sorted; hidden and temporary files left out.

    When the outputs go into the input folder, earlier outputs (``*.synth.*``)
    are not taken as inputs.
    """
    same = folder.resolve() == outdir.resolve()
    out = []
    for p in sorted(folder.glob(pattern)):
        if p.name.startswith(".") or (same and _is_output_name(p)):
            continue
        out.append(p)
    return out


def _reason(exc: BaseException) -> str:
    if isinstance(exc, ChaosynthError):
        msg = str(exc)
    elif isinstance(exc, MemoryError):
        msg = "out of memory; use a smaller --frames-factor, or a smaller --patch or fewer --jobs"
    elif isinstance(exc, OSError):
        msg = f"{exc.strerror or exc}: {exc.filename or ''}".rstrip(": ")
    else:
        msg = f"{type(exc).__name__}: {exc}"
    msg = " ".join(msg.split())
    return msg if len(msg) <= 300 else msg[:297] + "..."


def _output_problem(out: Path, inp: Path, force: bool) -> str | None:
    """Why ``out`` may not be written for ``inp`` (the rules of :func:`chaosynth.io.atomic.check_output`)."""
    from chaosynth.io.atomic import check_output
    from chaosynth.io.video import output_kind

    try:
        check_output(out, force=force, inputs=[inp], directory=output_kind(out) == "png")
    except ChaosynthError as exc:
        return str(exc)
    return None


def process_clip(
    inp: Path,
    out: Path,
    *,
    frames_factor: float,
    patch: int | None,
    overlap: int | None,
    gray: bool,
    params: PredictParams,
    crf: int,
    executor: cf.Executor | None,
    quiet: bool,
    jobs: int | None = None,
) -> dict:
    """Read, extend and write one clip; returns the summary of ``texture --json``."""
    from chaosynth.cli.common import progress_unit
    from chaosynth.io.video import VideoWriter, read_video
    from chaosynth.texture.extend import extend_clip

    t0 = time.perf_counter()
    clip = read_video(inp, gray=gray)
    info_notes(clip.notes, quiet)
    t_read = time.perf_counter()
    bar = Progress(f"{inp.name} {progress_unit(params)}", quiet)
    try:
        new, stats = extend_clip(
            clip.frames,
            frames_factor,
            name=inp.name,
            params=params,
            patch=patch,
            overlap=overlap,
            jobs=jobs,
            executor=executor,
            on_progress=bar,
            on_stage=lambda m: info(m, quiet),
        )
    finally:
        bar.close()
    t_synth = time.perf_counter()
    with VideoWriter(out, clip.fps, clip.frames.shape[1:], crf=crf) as writer:
        for f in clip.frames:
            writer.write(f)
        for f in new:
            writer.write(f)
    t_end = time.perf_counter()
    head = {k: stats.pop(k) for k in ("input_frames", "output_frames", "synthesized_frames", "size")}
    return {
        **head,
        "fps": clip.fps,
        "input_notes": list(clip.notes),
        **stats,
        "timing": {
            "read": round(t_read - t0, 3),
            "synthesize": round(t_synth - t_read, 3),
            "write": round(t_end - t_synth, 3),
            "total": round(t_end - t0, 3),
        },
    }


@click.command("batch")
@click.argument("folder", type=click.Path(file_okay=False))
@click.option(
    "-o",
    "--output",
    "outdir",
    type=click.Path(file_okay=False),
    required=True,
    help="Folder of the outputs (created if missing): <stem>.synth<ext> per clip.",
)
@click.option(
    "--frames-factor",
    type=FiniteFloat(min=1, min_open=True, max=MAX_FRAMES_FACTOR),
    default=3.0,
    show_default=True,
    help="Length of each output as a multiple of its input's length.",
)
@click.option("--pattern", default="*.avi", show_default=True, help="Which entries of FOLDER to process (glob).")
@click.option(
    "--ext",
    type=click.Choice(WRITABLE),
    default=None,
    help="Output format (default: the input's extension, .avi when that cannot be written).",
)
@texture_grid_options
@click.option("--crf", type=click.IntRange(0, 51), default=18, show_default=True, help="H.264 quality for .mp4 output.")
@model_options(**presets.command_defaults("batch"))
@quiet_option
@force_option
@json_option
@click.pass_context
def command(
    ctx: click.Context,
    /,
    folder: str,
    outdir: str,
    frames_factor: float,
    pattern: str,
    ext: str | None,
    patch: int | None,
    overlap: int | None,
    jobs: int | None,
    scheduler: str | None,
    gray: bool,
    crf: int,
    quiet: bool,
    force: bool,
    as_json: bool,
    **kw: Any,
) -> None:
    """Extend every clip in FOLDER matching --pattern to --frames-factor times its length.

    One status line per clip (done / skipped / failed: reason) and a final
    count.  Clips whose output exists are skipped unless --force.  Exit code 0
    when every clip was done or skipped, 1 when any failed.
    """
    from chaosynth.cli.common import needs_executor
    from chaosynth.parallel import make_executor

    t_start = time.perf_counter()
    src, dst = Path(folder), Path(outdir)
    if not src.is_dir():
        raise InputError(f"{src}: not a folder")
    if patch is not None and overlap is not None and overlap >= patch:
        raise InputError(f"--overlap {overlap} must be smaller than --patch {patch}")
    if dst.exists() and not dst.is_dir():
        raise InputError(f"output {dst} exists and is not a folder")
    params = predict_params(kw, standardize=presets.TEXTURE_STANDARDIZE)
    inputs = list_inputs(src, pattern, dst)
    if not inputs:
        raise InputError(f"{src}: nothing matches {pattern!r}")
    dst.mkdir(parents=True, exist_ok=True)

    def say(line: str) -> None:
        if as_json:
            info(line, quiet)
        else:
            click.echo(line)

    executor: cf.Executor | None = None
    close: Callable[[], None] | None = None
    need_pool = needs_executor(params, scheduler)
    records: list[dict[str, Any]] = []
    claimed: dict[Path, Path] = {}
    try:
        for i, inp in enumerate(inputs, start=1):
            out = output_for(inp, dst, ext)
            rec: dict[str, Any] = {"input": str(inp), "output": str(out)}
            tag = f"[{i}/{len(inputs)}] {inp.name}"
            key = out.resolve()
            if key in claimed:
                rec.update(status="failed", reason=f"output {out.name} is also the output of {claimed[key].name}")
            elif out.exists() and not force:
                rec.update(status="skipped", reason=f"{out} exists")
            elif (problem := _output_problem(out, inp, force)) is not None:
                rec.update(status="failed", reason=problem)
            else:
                claimed[key] = inp
                t0 = time.perf_counter()
                try:
                    if executor is None and need_pool:
                        executor, close = make_executor(jobs, scheduler)
                    rec.update(
                        process_clip(
                            inp,
                            out,
                            frames_factor=frames_factor,
                            patch=patch,
                            overlap=overlap,
                            gray=gray,
                            params=params,
                            crf=crf,
                            executor=executor,
                            quiet=quiet,
                            jobs=jobs,
                        )
                    )
                    rec["status"] = "done"
                except (KeyboardInterrupt, SystemExit):
                    raise
                except Exception as exc:
                    if executor is None and need_pool:  # no executor at all (e.g. dask missing): nothing can run
                        raise
                    reason = _reason(exc)
                    for prefix in (f"{inp}: ", f"{inp.name}: "):
                        if reason.startswith(prefix):
                            reason = reason[len(prefix) :]
                    rec.update(status="failed", reason=reason, seconds=round(time.perf_counter() - t0, 3))
                    cause = exc.__cause__ or exc
                    if not isinstance(cause, ChaosynthError) and close is not None:
                        # A crashed worker can leave a process pool broken: start afresh for the next clip.
                        close()
                        executor = close = None
            records.append(rec)
            if rec["status"] == "done":
                say(
                    f"{tag}: done -> {out} ({rec['input_frames']} -> {rec['output_frames']} frames, "
                    f"{rec['timing']['total']:.1f} s)"
                )
            elif rec["status"] == "skipped":
                say(f"{tag}: skipped ({out} exists; --force redoes it)")
            else:
                say(f"{tag}: failed: {rec['reason']}")
    finally:
        if close is not None:
            close()
    counts = {s: sum(r["status"] == s for r in records) for s in ("done", "skipped", "failed")}
    if as_json:
        emit_json(
            {
                "input_dir": str(src),
                "output_dir": str(dst),
                "pattern": pattern,
                "frames_factor": frames_factor,
                "files": records,
                "counts": counts,
                "seconds": round(time.perf_counter() - t_start, 3),
            }
        )
    else:
        say(f"{len(records)} files: {counts['done']} done, {counts['skipped']} skipped, {counts['failed']} failed")
    if counts["failed"]:
        ctx.exit(1)
