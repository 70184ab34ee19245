"""Appearance of long texture syntheses on the shared clips (issue #11's table), with contact sheets.

Every clip of ../shared/data/dynamic-textures is continued to 3x its length by
``chaosynth texture`` (run as a subprocess, so start-up counts in the seconds and
every option the CLI has can be tried), in colour where the clip is colour, for
each method asked for.  The DynTex clips also as 128x128 centre crops;
``flame_1280x720.mp4`` as the crop rows 264:456, columns 200:392 of its first 100
frames and as a 320x180 downscale (4x4 block means) of its first 116 frames (the
117th is black); ``tree.avi``'s first 50 frames (a hand enters from frame 54).

Figures per clip and method: grain (whole continuation and the first 5 frames),
seam score, structure ratio, off-palette colour (:mod:`chaosynth.metrics.appearance`),
and the time statistics of :func:`chaosynth.metrics.texture_report` (windowed std
range, mean drift, saturation excess, jumps above the source's 99th percentile,
near-copy fraction).  Checks against issue #11's bands.  Writes into ``--out``
(default ``bench-output/appearance``, not committed): ``appearance.md`` (the
table, also printed on stdout), ``results.json`` and one contact sheet per clip
(``<clip>.png``: a row per method).

Methods (``--methods``, repeatable or space separated): ``coherent`` (or
``default``) = the CLI defaults; ``paper`` = ``--config configs/paper.toml``; any
other name N = ``--method N`` (e.g. ``kernel``, ``video-texture``); ``LABEL=ARGS`` =
the CLI defaults plus ARGS (shell-split texture options; a leading ``--config
FILE`` goes before the subcommand), e.g. ``"p32=--patch 32"``.

Run: .venv/bin/python benchmarks/bench_appearance.py [--quick] [--only fire5]
[--methods coherent kernel video-texture] [--jobs 2] [--out DIR]
(``--quick``: the five 64x64 clips only).  The full run is long (DynTex 352x288x250
colour clips to 750 frames with the kernel model take minutes each).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "dynamic-textures"
sys.path.insert(0, str(ROOT))

from chaosynth.contact_sheet import write_contact_sheet  # noqa: E402
from chaosynth.io.video import read_video, write_video  # noqa: E402
from chaosynth.jsonsafe import jsonable  # noqa: E402
from chaosynth.metrics import (  # noqa: E402
    appearance_report,
    seam_score,
    straight_edges,
    texture_report,
    windowed_mean_drift,
)

LENGTH = 3  # output length as a multiple of the input's
DEFAULT_METHODS = ("coherent", "kernel", "video-texture")
SMALL = ["fire5_exemplar", "ocean_De_exemplar", "waterfall1_exemplar", "waterfall3_exemplar", "goldenlines_exemplar"]

# (label, file, first frames, crop (row0, row1, col0, col1) or "centre128", downscale)
CLIPS = [
    *[(stem, f"gpeyre-siims2014/{stem}.avi", None, None, 1) for stem in SMALL],
    ("tree", "opencv-samples/tree.avi", 50, None, 1),
    ("flag", "dyntex-clips/571c110_flag.avi", None, None, 1),
    ("flag 128 crop", "dyntex-clips/571c110_flag.avi", None, "centre128", 1),
    ("boiling_water", "dyntex-clips/55fa210_boiling_water.avi", None, None, 1),
    ("boiling_water 128 crop", "dyntex-clips/55fa210_boiling_water.avi", None, "centre128", 1),
    ("flame 192 crop", "hd-clips/flame_1280x720.mp4", 100, (264, 456, 200, 392), 1),
    ("flame 320x180", "hd-clips/flame_1280x720.mp4", 116, None, 4),
]

# issue #11's bands
BANDS = {
    "grain": "0.9-1.1 (whole and each of the first 5)",
    "seam": "<= 1.2",
    "struct": ">= 0.9",
    "colour": "<= 0.5%",
    "std": "0.7-1.3",
    "drift": "<= 0.25",
    "sat": "< 0.01",
    "jumps": "0 above the source's 99th percentile",
    "copy": "<= 50%",
}


def method_args(spec: str) -> tuple[str, list[str], list[str]]:
    """(label, global CLI args, texture args) of one ``--methods`` entry."""
    if "=" in spec:
        label, rest = spec.split("=", 1)
        args = shlex.split(rest)
    elif spec in ("coherent", "default"):
        label, args = "coherent", []  # the command's defaults
    elif spec == "paper":
        label, args = spec, ["--config", str(ROOT / "configs" / "paper.toml")]
    else:
        label, args = spec, ["--method", spec]
    glob: list[str] = []
    while args[:1] == ["--config"] and len(args) >= 2:
        glob += args[:2]
        args = args[2:]
    return label.strip(), glob, args


def load(file: str, first: int | None, crop, downscale: int) -> np.ndarray:
    """The clip as the benchmark uses it, uint8 (T, H, W, C); C = 1 when every pixel is grey."""
    from chaosynth.evaluate import prepare_frames

    fr = read_video(DATA / file, max_frames=first).frames
    if crop == "centre128":
        h, w = fr.shape[1:3]
        box = ((h - 128) // 2, (w - 128) // 2, 128, 128)
    elif crop is not None:
        r0, r1, c0, c1 = crop
        box = (r0, c0, r1 - r0, c1 - c0)
    else:
        box = None
    fr, _ = prepare_frames(fr, crop=box, downscale=downscale)
    if fr.shape[-1] == 3 and np.array_equal(fr[..., 0], fr[..., 1]) and np.array_equal(fr[..., 1], fr[..., 2]):
        fr = np.ascontiguousarray(fr[..., :1])
    return fr


def synthesize(frames: np.ndarray, fps: float, glob: list[str], args: list[str], jobs: int, work: Path):
    """Run ``chaosynth texture`` on ``frames``; returns (continuation, seconds, CLI JSON summary)."""
    src = work / "input.mkv"
    out = work / "output.mkv"
    write_video(src, frames, fps)
    cmd = [
        sys.executable,
        "-m",
        "chaosynth.cli.main",
        *glob,
        "texture",
        str(src),
        "--frames",
        str(LENGTH * len(frames)),
        "-o",
        str(out),
        "--continuation-only",
        "--force",
        "--json",
        "-q",
        "--jobs",
        str(jobs),
        *args,
    ]
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    seconds = time.perf_counter() - t0
    if res.returncode != 0:
        raise RuntimeError(f"{shlex.join(cmd)}\n{res.stderr.strip() or res.stdout.strip()}")
    new = read_video(out).frames
    if frames.shape[-1] == 1 and new.shape[-1] == 3:
        new = new[..., :1]
    return new, seconds, json.loads(res.stdout)


def figures(frames: np.ndarray, new: np.ndarray) -> dict:
    t = len(frames)
    full = np.concatenate([frames, new])
    rep = texture_report(frames, full, n_source=t, window=max(2, t // 4))  # bench_texture's window
    rep.update(appearance_report(frames, new))
    return rep


def checks(r: dict) -> str:
    def ok(cond):
        return "✓" if cond else "✗"

    g = [r["grain"], *r["grain_first"]]
    return "".join(
        [
            ok(all(x is not None and 0.9 <= x <= 1.1 for x in g)),
            ok(r["seam_score"] is not None and r["seam_score"] <= 1.2),
            ok(r["structure_ratio"] is not None and r["structure_ratio"] >= 0.9),
            ok(r["off_palette"] <= 0.005),
            ok(r["std_ratio_min"] is not None and 0.7 <= r["std_ratio_min"] and r["std_ratio_max"] <= 1.3),
            ok(r["mean_drift_max"] is not None and r["mean_drift_max"] <= 0.25),
            ok(r["saturation_excess"] < 0.01),
            ok(r["jump_count"] == 0),
            ok(r["near_copy_fraction"] <= 0.5),
        ]
    )


def _f(x, spec=".2f"):
    return "-" if x is None else format(x, spec)


HEADER = (
    "| clip | method | frames | s | grain | first 5 | seam [src halves] | edges [src halves] | struct | colour % "
    "| std | drift [src] "
    "| sat | jumps (>max) | copy % | checks |"
)


def row(
    label: str, method: str, shape, r: dict, seconds: float, floor: float, drift_floor: float, edge_floor: float
) -> str:
    t, h, w, c = shape
    first = " ".join(_f(x) for x in r["grain_first"])
    return (
        f"| {label} {w}x{h}{'' if c == 3 else ' grey'} | {method} | {t}->{LENGTH * t} | {seconds:.1f} "
        f"| {_f(r['grain'])} | {first} | {_f(r['seam_score'])} [{_f(floor)}] "
        f"| {_f(r['straight_edges'])} [{_f(edge_floor)}] | {_f(r['structure_ratio'])} "
        f"| {100 * r['off_palette']:.2f} | {_f(r['std_ratio_min'])}-{_f(r['std_ratio_max'])} "
        f"| {_f(r['mean_drift_max'])} [{_f(drift_floor)}] | {r['saturation_excess']:+.4f} "
        f"| {r['jump_count']} ({r['jump_count_above_max']}) | {100 * r['near_copy_fraction']:.0f} | {checks(r)} |"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="only the five 64x64 clips")
    ap.add_argument("--only", action="append", help="only clips whose label contains this (repeatable)")
    ap.add_argument(
        "--methods",
        "--method",
        nargs="+",
        action="extend",
        default=None,
        help="kernel, paper, any --method name (video-texture, lds, ...), or LABEL='texture options' "
        f"(default: {' '.join(DEFAULT_METHODS)})",
    )
    ap.add_argument("--jobs", type=int, default=2, help="--jobs of each texture run (default 2)")
    ap.add_argument(
        "--out",
        type=Path,
        default=ROOT / "bench-output" / "appearance",
        help="folder for appearance.md, results.json and the contact sheets",
    )
    args = ap.parse_args(argv)
    if not DATA.is_dir():
        print(f"{DATA} is absent: this benchmark needs the shared data", file=sys.stderr)
        return 1
    clips = [c for c in CLIPS if not args.quick or c[0] in SMALL]
    if args.only:
        clips = [c for c in clips if any(o in c[0] for o in args.only)]
    if not clips:
        print("no clip selected", file=sys.stderr)
        return 1
    methods = [method_args(m) for m in (args.methods or DEFAULT_METHODS)]
    args.out.mkdir(parents=True, exist_ok=True)

    lines = [
        f"Texture appearance at {LENGTH}x (`benchmarks/bench_appearance.py"
        f"{' --quick' if args.quick else ''}{''.join(f' --only {shlex.quote(o)}' for o in args.only or [])} "
        f"--methods {' '.join(shlex.quote(m) for m in (args.methods or DEFAULT_METHODS))} --jobs {args.jobs}`). "
        "s = wall seconds of `chaosynth texture` (start-up, reading and writing included); grain = mean spatial "
        "gradient of the continuation / the source's, and each of the first 5 synthesized frames; seam = worst "
        "column/row of the gradient profile over the median, relative to the source [the same figure of the "
        "source's second half against its first: the noise floor]; edges = straight, axis-aligned edge runs in "
        "single frames (the sides of rectangular pieces) / the source's, the worse of rows and columns "
        "(`metrics.straight_edges`; reported, no band) [the source's halves]; struct = median SSIM of a synthesized frame "
        "to its most similar source frame / the same among source frames (|dt| > 2); colour = synthesized pixels "
        "in CIELAB chroma bins the source never uses; std = windowed temporal std ratio range; drift = max "
        "windowed mean drift in source sigmas (windows of T/4 frames) [the same figure of the source's own windows]; sat = saturation excess; jumps = frame jumps above the source's "
        "99th percentile (above its maximum); copy = near-copies of a source frame. Checks in order: "
        + "; ".join(f"{k} {v}" for k, v in BANDS.items())
        + ".",
        "",
        HEADER,
        "|" + "---|" * (HEADER.count("|") - 1),
    ]
    print("\n".join(lines), flush=True)
    results = []
    failed = 0
    with tempfile.TemporaryDirectory(prefix="bench_appearance.") as tmp:
        work = Path(tmp)
        for label, file, first, crop, down in clips:
            frames = load(file, first, crop, down)
            fps = read_video(DATA / file, max_frames=2).fps
            half = len(frames) // 2
            floor = seam_score(frames[:half], frames[half:])["seam_score"]
            drift_floor = float(windowed_mean_drift(frames, frames, max(2, len(frames) // 4)).max())
            edge_floor = straight_edges(frames[:half], frames[half:])["straight_edges"]
            sheet = {}
            for mlabel, glob, margs in methods:
                print(f"{label}: {mlabel}...", file=sys.stderr, flush=True)
                try:
                    new, seconds, cli = synthesize(frames, fps, glob, margs, args.jobs, work)
                except RuntimeError as exc:
                    failed += 1
                    print(f"{label} {mlabel} failed: {exc}", file=sys.stderr, flush=True)
                    line = f"| {label} | {mlabel} | failed: {str(exc).splitlines()[-1][:120]} |"
                    print(line, flush=True)
                    lines.append(line)
                    continue
                r = figures(frames, new)
                line = row(label, mlabel, frames.shape, r, seconds, floor, drift_floor, edge_floor)
                print(line, flush=True)
                lines.append(line)
                sheet[mlabel] = new
                results.append(
                    {
                        "clip": label,
                        "method": mlabel,
                        "cli_args": glob + margs,
                        "shape": list(frames.shape),
                        "seconds": seconds,
                        "seam_floor": floor,
                        "drift_floor": drift_floor,
                        "edge_floor": edge_floor,
                        "checks": checks(r),
                        "figures": r,
                        "cli": {
                            k: cli.get(k)
                            for k in (
                                "timing",
                                "patches",
                                "lag",
                                "dim",
                                "switch_rate",
                                "retried_frames",
                                "limited_frames",
                                "limited_weight_min",
                            )
                        },
                    }
                )
            if sheet:
                name = label.replace(" ", "_") + ".png"
                write_contact_sheet(args.out / name, frames, sheet)
                lines.append(f"<!-- contact sheet: {args.out / name} -->")
    (args.out / "appearance.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    (args.out / "results.json").write_text(json.dumps(jsonable(results), indent=1, allow_nan=False), encoding="utf-8")
    print(f"\nwritten: {args.out / 'appearance.md'}, results.json and {len(clips)} contact sheet(s)", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
