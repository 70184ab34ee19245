"""``chaosynth mocap``: extend a motion-capture walk (AMC + ASF, or a CSV of joint positions)."""

from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Any

import click

from chaosynth import presets
from chaosynth.cli.common import find_skeleton
from chaosynth.cli.options import (
    FPS,
    FiniteFloat,
    emit_json,
    force_option,
    info,
    json_option,
    model_options,
    predict_params,
    quiet_option,
)
from chaosynth.errors import InputError

# The defaults live in chaosynth.presets (the pipeline's MOCAP_PARAMS is built from the same
# values); these names stay importable.
MOCAP_MODEL = presets.MOCAP_MODEL
MOCAP_STANDARDIZE = presets.MOCAP_STANDARDIZE


from chaosynth.jsonsafe import jsonable as _plain  # noqa: E402


def default_output(inp: Path, suffix: str) -> Path:
    """The default output path: ``<stem>.synth<suffix>`` beside ``inp``."""
    return inp.with_name(f"{inp.stem}.synth{suffix}")


def _joint_groups(names: list[str], path: Path) -> list[str]:
    """Joint names of a positions header ``a.x,a.y,a.z,...`` (or ``a_x``, ``aX``; else ``j0``...)."""
    out = []
    for j in range(len(names) // 3):
        cols = names[3 * j : 3 * j + 3]
        stems = {re.sub(r"[._\s-]*[xyzXYZ]$", "", c) for c in cols}
        out.append(stems.pop() if len(stems) == 1 and "" not in stems else f"j{j}")
    return out


def _reference_index(value: str | None, joints: list[str], path: Path) -> int:
    if value is None:
        return 0
    if re.fullmatch(r"-?\d+", value.strip()):
        idx = int(value)
        if not 0 <= idx < len(joints):
            raise InputError(f"--reference-joint {idx}: {path.name} has joints 0..{len(joints) - 1}")
        return idx
    if value in joints:
        return joints.index(value)
    raise InputError(f"--reference-joint {value!r}: no such joint in {path.name} (joints: {', '.join(joints[:12])}"
                     f"{', ...' if len(joints) > 12 else ''})")  # fmt: skip


@click.command("mocap")
@click.argument("input", type=click.Path(dir_okay=False), required=False)
@click.option(
    "--asf",
    type=click.Path(dir_okay=False),
    default=None,
    help="Skeleton. Default: beside INPUT, same stem or the CMU subject prefix (07_01.amc -> 07.asf).",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    default=None,
    help="Output AMC (BVH for a BVH input, CSV with --positions). Default: <stem>.synth.amc (.bvh) next to INPUT.",
)
@click.option(
    "--frames",
    "-n",
    type=click.IntRange(min=1),
    required=True,
    help="Total length of the output in frames (the input frames 0..START included).",
)
@click.option("--start", type=click.IntRange(min=0), default=None, help="Last input frame kept (default: the last).")
@click.option(
    "--fps",
    type=FiniteFloat(min=0, min_open=True, max=100000.0),
    default=presets.MOCAP_FPS,
    show_default=True,
    help="Frame rate of an AMC motion (AMC files do not store it; CMU is 120). A BVH has its Frame Time.",
)
@click.option("--bvh", type=click.Path(dir_okay=False), default=None, help="Also write the result as BVH.")
@click.option(
    "--render",
    type=click.Path(),
    default=None,
    help="Also draw a stick-figure video (.mp4, .gif, .avi, .mkv or a PNG folder).",
)
@click.option(
    "--render-fps",
    type=FPS,
    default=30.0,
    show_default=True,
    help="Frame rate of the --render video; motion frames are subsampled to it.",
)
@click.option("--size", default="480x360", show_default=True, help="--render size WIDTHxHEIGHT.")
@click.option(
    "--positions",
    type=click.Path(dir_okay=False),
    default=None,
    help="Model a CSV of 3-D joint positions (J*3 columns per frame) instead of an AMC; output CSV.",
)
@click.option(
    "--reference-joint",
    default=None,
    help="With --positions: joint (index or header name) the others are taken relative to (default 0).",
)
@click.option(
    "--limits",
    type=click.Choice(["observed", "asf", "none"]),
    default="observed",
    show_default=True,
    help="observed: the recording is written back verbatim and the continuation is clamped to the ASF "
    "joint limits widened to the range the performer reached; asf: clamp every output frame to the "
    "ASF limits -- this clamps the recording too (the first frames then differ from the input), "
    "the root shifted so planted feet stay put; none: no clamping.",
)
@click.option(
    "--standardize",
    type=click.Choice(["channel", "global", "none"]),
    default=MOCAP_STANDARDIZE,
    show_default=True,
    help="Channel scaling before embedding; global keeps degrees, so the big limbs lead the neighbour search.",
)
@click.option(
    "--scheduler",
    default=None,
    help="Run the synthesis as one task on a dask.distributed scheduler (address or 'local').",
)
@click.option(
    "--held-out",
    is_flag=True,
    help="Add held-out accuracy (train on the first 67% as evaluate does, predict the rest) to the summary.",
)
@model_options(**presets.command_defaults("mocap"))
@quiet_option
@force_option
@json_option
def command(
    input: str | None,
    asf: str | None,
    output: str | None,
    frames: int,
    start: int | None,
    fps: float,
    bvh: str | None,
    render: str | None,
    render_fps: float,
    size: str,
    positions: str | None,
    reference_joint: str | None,
    limits: str,
    standardize: str,
    scheduler: str | None,
    held_out: bool,
    quiet: bool,
    force: bool,
    as_json: bool,
    **kw: Any,
) -> None:
    """Extend the motion INPUT (.amc or .bvh) to FRAMES frames.

    The output starts with the input frames 0..START, as recorded, and
    continues them.  A BVH input carries its own skeleton and frame rate and
    is written back as BVH in its own layout (hierarchy, names, offsets,
    channel order, Frame Time, number format).  All
    moving channels are embedded together (a time-aligned multivariate delay
    embedding; --univariate embeds each alone).  Root translation is modelled
    as ground velocity in the heading frame and integrated back, angles are
    unwrapped and wrapped back, near-constant channels carried, and the ASF
    joint limits respected (--limits).

    With --positions FILE.csv (and no INPUT) a table of 3-D joint positions is
    extended instead and written as CSV.
    """
    t0 = time.perf_counter()
    params = predict_params(kw, standardize=standardize)
    if positions is not None:
        if input is not None:
            raise InputError("give either INPUT.amc or --positions FILE.csv, not both")
        for flag, val in (("--asf", asf), ("--bvh", bvh), ("--render", render)):
            if val is not None:
                raise InputError(f"{flag} needs an AMC input; --positions data have no skeleton")
        return _positions(Path(positions), output, frames, start, reference_joint, params, quiet, force, as_json, t0)
    if input is None:
        raise InputError("missing INPUT.amc (or --positions FILE.csv)")
    if reference_joint is not None:
        raise InputError("--reference-joint applies to --positions input only")
    if Path(input).suffix.lower() == ".bvh":
        ctx = click.get_current_context()
        for flag, name, val in (("--asf", "asf", asf), ("--bvh", "bvh", bvh), ("--fps", "fps", None)):
            given = val is not None or ctx.get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE
            if given:
                why = {"--asf": "the skeleton comes from the BVH hierarchy",
                       "--bvh": "the output (-o) is BVH already",
                       "--fps": "the frame rate comes from the BVH Frame Time"}[flag]  # fmt: skip
                raise InputError(f"{flag} does not apply to a BVH input: {why}")
        if limits == "asf":
            raise InputError("--limits asf: a BVH file has no joint limits (use observed or none)")
        return _bvh_input(
            Path(input),
            output,
            frames,
            start,
            render,
            render_fps,
            size,
            limits,
            held_out,
            params,
            quiet,
            force,
            as_json,
            t0,
            scheduler,
        )
    return _amc(
        Path(input),
        asf,
        output,
        frames,
        start,
        fps,
        bvh,
        render,
        render_fps,
        size,
        limits,
        held_out,
        params,
        quiet,
        force,
        as_json,
        t0,
        scheduler,
    )


def _check_length(name, t, start, frames):
    from chaosynth.mocap.pipeline import MIN_FRAMES

    if t < MIN_FRAMES:
        raise InputError(f"{name}: {t} frame(s); at least {MIN_FRAMES} are needed to model the motion")
    s = t - 1 if start is None else start
    if s >= t:
        raise InputError(f"--start {s} is beyond the last frame ({t - 1}) of {name}")
    if frames < s + 2:
        raise InputError(f"--frames {frames} does not extend the {s + 1} input frames kept; ask for at least {s + 2}")
    return s


def _bvh_input(
    inp,
    output,
    frames,
    start,
    render,
    render_fps,
    size,
    limits,
    held_out,
    params,
    quiet,
    force,
    as_json,
    t0,
    scheduler=None,
):
    from chaosynth.io.atomic import check_output

    if not inp.is_file():
        raise InputError(f"{inp}: no such file")
    out = Path(output) if output else default_output(inp, ".bvh")
    if out.suffix.lower() != ".bvh":
        raise InputError(f"output {out}: use the .bvh extension for a BVH input (--render writes video)")
    targets = [check_output(out, force=force, inputs=[inp])]
    wh = None
    if render is not None:
        from chaosynth.io.video import output_kind

        targets.append(check_output(render, force=force, inputs=[inp]))
        output_kind(render)
        wh = _parse_size(size)
    resolved = [p.resolve() for p in targets]
    if len(set(resolved)) != len(resolved):
        raise InputError("the outputs (-o, --render) must be different files")

    from chaosynth.mocap.bvh import read_bvh, write_bvh_like
    from chaosynth.mocap.bvhmotion import bvh_skeleton, synthesize_bvh
    from chaosynth.mocap.pipeline import MOCAP_DETREND, MOCAP_MODEL_OPTIONS

    bvh = read_bvh(inp)
    model = bvh_skeleton(bvh)
    skeleton = model.skeleton
    t = len(bvh.motion)
    s = _check_length(inp.name, t, start, frames)
    from chaosynth.resources import check_motion_memory

    check_motion_memory(t, skeleton.n_channels, frames - s - 1, option=f"--frames {frames}")
    fps = bvh.fps
    info(f"{inp.name}: {t} frames at {fps:g} fps, {len(bvh.names)} joints, {bvh.motion.shape[1]} channels "
         f"(unit taken as {model.unit}); synthesizing {frames - s - 1} frames", quiet)  # fmt: skip
    t_read = time.perf_counter()
    motion, values, stats = _remote(
        scheduler,
        synthesize_bvh,
        model,
        frames,
        params=params,
        start=s,
        limits=limits,
        model_options=MOCAP_MODEL_OPTIONS,
        on_stage=None if scheduler else (lambda label: info(f"  {label}...", quiet)),
    )
    t_synth = time.perf_counter()
    write_bvh_like(out, bvh, motion, keep=s + 1)
    written: dict[str, str | int] = {"bvh": str(out)}
    if render is not None:
        written["render"] = str(render)
        written["render_frames"] = _render(render, skeleton, values, fps, render_fps, wh, quiet)
    t_write = time.perf_counter()
    source = model.values()
    _report(
        inp,
        None,
        written,
        fps,
        stats,
        skeleton,
        source,
        values,
        s,
        frames,
        False,
        None,
        held_out,
        params,
        MOCAP_DETREND,
        MOCAP_MODEL_OPTIONS,
        quiet,
        as_json,
        (t0, t_read, t_synth, t_write),
    )


def _report(
    inp,
    skel_path,
    written,
    fps,
    stats,
    skeleton,
    source,
    values,
    s,
    frames,
    clamped,
    limits_array,
    held_out,
    params,
    detrend,
    model_options,
    quiet,
    as_json,
    times,
):
    from chaosynth.mocap.quality import held_out_errors, long_synthesis_report

    t0, t_read, t_synth, t_write = times
    quality = None
    if frames - s - 1 >= 8:
        quality = long_synthesis_report(skeleton, source, values, fps=fps, start=s, detrend=detrend, clamped=clamped,
                                        limits=limits_array)  # fmt: skip
    held = None
    if held_out:
        held = held_out_errors(skeleton, source, params=params, fps=fps, detrend=detrend, model_options=model_options)
    t_end = time.perf_counter()
    stats.pop("per_channel", None)
    summary = {
        "input": str(inp), **({"skeleton": str(skel_path)} if skel_path is not None else {}), "outputs": written,
        "fps": fps, **stats,
        "quality": quality, **({"held_out": held} if held is not None else {}),
        "timing": {"read": round(t_read - t0, 3), "synthesize": round(t_synth - t_read, 3),
                   "write": round(t_write - t_synth, 3), "quality": round(t_end - t_write, 3),
                   "total": round(t_end - t0, 3)},
    }  # fmt: skip
    if as_json:
        emit_json(_plain(summary))
    elif not quiet:
        info(f"wrote {', '.join(v for k, v in written.items() if k != 'render_frames')}: {frames} frames "
             f"({stats['frames_synthesised']} new) in {summary['timing']['total']:.1f} s", quiet)  # fmt: skip
        if quality is not None:
            failed = [k for k, ok in quality["passed"].items() if not ok]
            info(f"  gait period {quality['gait_period_synth_s']:.3f} s "
                 f"(source {quality['gait_period_source_s']:.3f}), "
                 f"speed {quality['forward_speed_synth']:.2f} m/s (source {quality['forward_speed_source']:.2f}), "
                 f"checks {'all passed' if not failed else 'failed: ' + ', '.join(failed)}", quiet)  # fmt: skip


def _parse_size(size: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", size)
    if not m or int(m.group(1)) < 16 or int(m.group(2)) < 16:
        raise InputError(f"--size {size!r}: expected WIDTHxHEIGHT in pixels, e.g. 480x360 (at least 16x16)")
    return int(m.group(1)), int(m.group(2))


def _remote(scheduler, fn, /, *args, **kwargs):
    """``fn(*args, **kwargs)``, on a dask scheduler as one task when ``scheduler`` is given."""
    if scheduler is None:
        return fn(*args, **kwargs)
    from chaosynth.parallel import make_executor

    executor, close = make_executor(1, scheduler)
    try:
        return executor.submit(fn, *args, **kwargs).result()
    finally:
        close()


def _amc(
    inp,
    asf,
    output,
    frames,
    start,
    fps,
    bvh,
    render,
    render_fps,
    size,
    limits,
    held_out,
    params,
    quiet,
    force,
    as_json,
    t0,
    scheduler=None,
):
    from chaosynth.io.atomic import check_output
    from chaosynth.io.paths import input_file

    input_file(inp)
    skel_path = input_file(Path(asf) if asf else find_skeleton(inp))
    out = Path(output) if output else default_output(inp, ".amc")
    if out.suffix.lower() != ".amc":
        raise InputError(f"output {out}: use the .amc extension (--bvh and --render write the other formats)")
    inputs = [inp, skel_path]
    targets = [check_output(out, force=force, inputs=inputs)]
    if bvh is not None:
        targets.append(check_output(bvh, force=force, inputs=inputs))
        if Path(bvh).suffix.lower() != ".bvh":
            raise InputError(f"--bvh {bvh}: use the .bvh extension")
    wh = None
    if render is not None:
        from chaosynth.io.video import output_kind

        targets.append(check_output(render, force=force, inputs=inputs, directory=output_kind(render) == "png"))
        wh = _parse_size(size)
    resolved = [p.resolve() for p in targets]
    if len(set(resolved)) != len(resolved):
        raise InputError("the outputs (-o, --bvh, --render) must be different files")

    from chaosynth.mocap.amc import read_amc, write_amc
    from chaosynth.mocap.asf import read_asf
    from chaosynth.mocap.pipeline import MOCAP_DETREND, MOCAP_MODEL_OPTIONS, synthesize_motion

    skeleton = read_asf(skel_path)
    motion = read_amc(inp, skeleton, fps=fps)
    t = motion.n_frames
    s = _check_length(inp.name, t, start, frames)
    from chaosynth.resources import check_motion_memory

    check_motion_memory(t, skeleton.n_channels, frames - s - 1, option=f"--frames {frames}")
    info(f"{inp.name}: {t} frames, {skeleton.n_channels} channels ({skel_path.name}); "
         f"synthesizing {frames - s - 1} frames", quiet)  # fmt: skip
    t_read = time.perf_counter()
    values, stats = _remote(
        scheduler,
        synthesize_motion,
        motion,
        frames,
        params=params,
        start=s,
        limits=limits,
        model_options=MOCAP_MODEL_OPTIONS,
        on_stage=None if scheduler else (lambda label: info(f"  {label}...", quiet)),
    )
    t_synth = time.perf_counter()
    result = motion.with_values(values, keep=s + 1)
    write_amc(out, result)
    written: dict[str, str | int] = {"amc": str(out)}
    if bvh is not None:
        from chaosynth.mocap.bvh import write_bvh

        write_bvh(bvh, skeleton, values, fps)
        written["bvh"] = str(bvh)
    if render is not None:
        n_video = _render(render, skeleton, values, fps, render_fps, wh, quiet)
        written["render"] = str(render)
        written["render_frames"] = n_video
    t_write = time.perf_counter()
    from chaosynth.mocap.pipeline import observed_limits

    lim = observed_limits(skeleton, motion.values) if limits == "observed" else None
    _report(
        inp,
        skel_path,
        written,
        fps,
        stats,
        skeleton,
        motion.values,
        values,
        s,
        frames,
        limits == "asf",
        lim,
        held_out,
        params,
        MOCAP_DETREND,
        MOCAP_MODEL_OPTIONS,
        quiet,
        as_json,
        (t0, t_read, t_synth, t_write),
    )


def _render(path, skeleton, values, fps, render_fps, size, quiet) -> int:
    from chaosynth.io.video import VideoWriter
    from chaosynth.mocap.render import iter_stick_figure

    step = max(1, int(round(fps / render_fps)))
    sub = values[::step]
    info(f"  rendering {len(sub)} frames...", quiet)
    w, h = size
    with VideoWriter(path, fps / step, (h, w, 3)) as writer:
        for img in iter_stick_figure(skeleton, sub, size=(w, h)):
            writer.write(img)
    return len(sub)


def _positions(inp, output, frames, start, reference_joint, params, quiet, force, as_json, t0):
    import numpy as np

    from chaosynth.io.atomic import check_output
    from chaosynth.io.series import read_series, write_series

    out = Path(output) if output else default_output(inp, ".csv")
    if out.suffix.lower() != ".csv":
        raise InputError(f"output {out}: use the .csv extension for --positions")
    check_output(out, force=force, inputs=[inp])
    table = read_series(inp)
    t, c = table.values.shape
    if c % 3:
        raise InputError(f"{inp.name}: {c} columns; expected 3 per joint (x, y, z)")
    joints = _joint_groups(table.names, inp) if table.has_header else [f"j{j}" for j in range(c // 3)]
    ref = _reference_index(reference_joint, joints, inp)

    from chaosynth.mocap.pipeline import MOCAP_MODEL_OPTIONS, synthesize_positions

    s = _check_length(inp.name, t, start, frames)
    from chaosynth.resources import check_motion_memory

    check_motion_memory(t, c, frames - s - 1, option=f"--frames {frames}")
    info(f"{inp.name}: {t} frames of {c // 3} joints; synthesizing {frames - s - 1} frames", quiet)
    t_read = time.perf_counter()
    pos, stats = synthesize_positions(table.values.reshape(t, -1, 3), frames, reference=ref, params=params, start=s,
                                      model_options=MOCAP_MODEL_OPTIONS,
                                      on_stage=lambda label: info(f"  {label}...", quiet))  # fmt: skip
    t_synth = time.perf_counter()
    write_series(out, pos.reshape(len(pos), -1), table.names, header=table.has_header)
    t_end = time.perf_counter()
    stats.pop("per_channel", None)
    new = pos[s + 1 :]
    src = table.values.reshape(t, -1, 3)
    rel_s = src - src[:, ref : ref + 1]
    rel_n = new - new[:, ref : ref + 1]
    sd_s = rel_s.reshape(t, -1).std(axis=0)
    moving = sd_s > 1e-12
    ratio = rel_n.reshape(len(new), -1).std(axis=0)[moving] / sd_s[moving] if len(new) > 1 else np.array([])
    quality = {
        "std_ratio_min": float(ratio.min()) if ratio.size else None,
        "std_ratio_max": float(ratio.max()) if ratio.size else None,
        "jump_source": float(np.linalg.norm(np.diff(src, axis=0), axis=-1).max()),
        "jump_synth": float(np.linalg.norm(np.diff(pos[s:], axis=0), axis=-1).max()),
    }
    summary = {
        "input": str(inp), "outputs": {"csv": str(out)}, "reference_joint_name": joints[ref], **stats,
        "quality": quality,
        "timing": {"read": round(t_read - t0, 3), "synthesize": round(t_synth - t_read, 3),
                   "write": round(t_end - t_synth, 3), "total": round(t_end - t0, 3)},
    }  # fmt: skip
    if as_json:
        emit_json(_plain(summary))
    else:
        info(
            f"wrote {out}: {frames} frames ({stats['frames_synthesised']} new) in {summary['timing']['total']:.1f} s",
            quiet,
        )
