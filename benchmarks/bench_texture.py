"""Texture quality on the real clips at 3x their length (the "Texture quality" section of BENCHMARKS.md).

For every clip in ../shared/data/dynamic-textures: the synthesis with the CLI defaults, the
figures the texture issue asks for next to the source's own figures, and a pass/fail column.
Also the paper-literal variant and the naive loop, for comparison.

Run: .venv/bin/python benchmarks/bench_texture.py [--quick] [--variants]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "dynamic-textures"

from chaosynth import presets  # noqa: E402
from chaosynth.io.video import read_video  # noqa: E402
from chaosynth.metrics import texture_report, windowed_mean_drift, windowed_std_ratio  # noqa: E402
from chaosynth.parallel import make_executor  # noqa: E402
from chaosynth.params import PredictParams  # noqa: E402
from chaosynth.texture.pipeline import synthesize_texture  # noqa: E402

CLIPS = [
    ("gpeyre-siims2014/fire5_exemplar.avi", None),
    ("gpeyre-siims2014/ocean_De_exemplar.avi", None),
    ("gpeyre-siims2014/waterfall1_exemplar.avi", None),
    ("gpeyre-siims2014/waterfall3_exemplar.avi", None),
    ("gpeyre-siims2014/goldenlines_exemplar.avi", None),
    ("opencv-samples/tree.avi", None),  # first 50 frames: a hand enters the picture from frame 54
    ("dyntex-clips/571c110_flag.avi", 128),
    ("dyntex-clips/55fa210_boiling_water.avi", 128),
]

# the texture command's kernel model (--method kernel): the measured settings on the kernel grid
DEFAULT = dict(
    patch=presets.KERNEL_PATCH,
    overlap=presets.KERNEL_OVERLAP,
    params=PredictParams(standardize=presets.TEXTURE_STANDARDIZE, **presets.TEXTURE_MODEL),
)
PAPER = dict(
    patch=presets.KERNEL_PATCH,
    overlap=0,
    params=PredictParams(standardize="none", bandwidth=0.5, pull=1.0, consistent=False, branch=False),
)


def load(name, crop):
    fr = read_video(DATA / name, gray=True, max_frames=50 if name.endswith("tree.avi") else None).frames
    if crop:
        h, w = fr.shape[1:3]
        y, x = (h - crop) // 2, (w - crop) // 2
        fr = np.ascontiguousarray(fr[:, y : y + crop, x : x + crop])
    return fr


def run(fr, cfg, executor):
    t = fr.shape[0]
    t0 = time.perf_counter()
    new, st = synthesize_texture(fr, 2 * t, executor=executor, **cfg)
    el = time.perf_counter() - t0
    full = np.concatenate([fr, new])
    xs, ys = st["border_lines"]
    rep = texture_report(fr, full, n_source=t, patch_borders=(xs, ys) if xs and ys else None, window=max(2, t // 4))
    rep["seconds"] = el
    return rep


def verdict(r):
    ok = []
    ok.append(r["saturation_excess"] < 0.01)
    ok.append(0.7 <= r["std_ratio_min"] and r["std_ratio_max"] <= 1.3)
    ok.append(r["mean_drift_max"] <= 0.25)
    ok.append(r.get("seam_ratio_change") is None or abs(r["seam_ratio_change"]) <= 0.15)
    ok.append(r["jump_count"] == 0)
    return "".join("✓" if o else "✗" for o in ok)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="only the 64x64 clips")
    ap.add_argument("--variants", action="store_true", help="also the paper-literal variant and the naive loop")
    ap.add_argument("--only", default=None, help="only clips whose name contains this")
    args = ap.parse_args()
    if not DATA.is_dir():
        sys.exit(f"{DATA} is absent: this benchmark needs the shared data")
    clips = CLIPS[:5] if args.quick else CLIPS
    if args.only:
        clips = [c for c in clips if args.only in c[0]]
    ex, close = make_executor(2)
    print(
        "Columns: sat = output pixels at 0/255 beyond the source's share; sd = windowed temporal std ratio "
        "(min-max, window T/4); drift = max |window mean - source mean| / source temporal sigma; "
        "seam = change of the border/elsewhere gradient ratio vs the source; jumps = frame differences above "
        "the source's 99th percentile; copy = near-copy fraction / longest run; spec, hist = distance to the "
        "source over the source-halves distance. Source self figures in brackets (its own windows). "
        "Checks: sat, sd, drift, seam, jumps.\n"
    )
    print(
        "| clip | frames | s | sat | sd [source] | drift [source] | seam | jumps (max ratio) | copy / run | spec | hist | checks |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    try:
        for name, crop in clips:
            fr = load(name, crop)
            t = fr.shape[0]
            sd_self = windowed_std_ratio(fr, fr, t // 4)
            dr_self = windowed_mean_drift(fr, fr, t // 4)
            variants = [("default", DEFAULT)] + ([("paper", PAPER)] if args.variants else [])
            for label, cfg in variants:
                r = run(fr, cfg, ex)
                seam = r.get("seam_ratio_change")
                print(
                    f"| {Path(name).stem}{' (' + label + ')' if args.variants else ''}"
                    f"{f' {crop}x{crop} crop' if crop else ''} | {t}->{3 * t} | {r['seconds']:.0f} | "
                    f"{r['saturation_excess']:.4f} | {r['std_ratio_min']:.2f}-{r['std_ratio_max']:.2f} "
                    f"[{sd_self.min():.2f}-{sd_self.max():.2f}] | {r['mean_drift_max']:.2f} [{dr_self.max():.2f}] | "
                    f"{seam if seam is None else f'{seam:+.3f}'} | {r['jump_count']} ({r['jump_max_ratio']:.2f}) | "
                    f"{r['near_copy_fraction']:.2f} / {r['near_copy_longest_run']} | {r['spectrum_ratio']:.2f} | "
                    f"{r['histogram_ratio']:.2f} | {verdict(r)} |",
                    flush=True,
                )
            if args.variants:
                loop = np.concatenate([fr, fr, fr])
                r = texture_report(fr, loop, n_source=t, window=max(2, t // 4))
                print(
                    f"| {Path(name).stem} (naive loop x3) | {t}->{3 * t} | 0 | {r['saturation_excess']:.4f} | "
                    f"{r['std_ratio_min']:.2f}-{r['std_ratio_max']:.2f} | {r['mean_drift_max']:.2f} | - | "
                    f"{r['jump_count']} ({r['jump_max_ratio']:.2f}) | {r['near_copy_fraction']:.2f} / "
                    f"{r['near_copy_longest_run']} | {r['spectrum_ratio']:.2f} | {r['histogram_ratio']:.2f} | "
                    f"{verdict(r)} |",
                    flush=True,
                )
    finally:
        close()


if __name__ == "__main__":
    main()
