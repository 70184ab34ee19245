"""Motion-capture benchmark: held-out accuracy, long-synthesis checks, settings, speed.

Prints markdown tables (the "Motion capture" section of BENCHMARKS.md) for every
CMU walk in ../shared/data/cmu-mocap-asf-amc (or the bundled 07_01 alone).

Run: ``.venv/bin/python benchmarks/bench_mocap.py [--quick] [--no-tuning]``
(``--quick``: 07_01 only, no settings table, one timing run).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("CHAOSYNTH_SHARED_DATA", ROOT.parent / "shared" / "data")) / "cmu-mocap-asf-amc"

from chaosynth.evaluation.protocol import split_point  # noqa: E402
from chaosynth.mocap.amc import read_amc  # noqa: E402
from chaosynth.mocap.asf import read_asf  # noqa: E402
from chaosynth.mocap.pipeline import (  # noqa: E402
    MOCAP_DETREND,
    MOCAP_MODEL_OPTIONS,
    MOCAP_PARAMS,
    observed_limits,
    synthesize_motion,
)
from chaosynth.mocap.quality import LIMITS, held_out_errors, long_synthesis_report  # noqa: E402
from chaosynth.params import PredictParams  # noqa: E402

TRIALS = ("07_01", "07_02", "07_09", "02_01")


def trials(quick: bool):
    if SHARED.is_dir() and not quick:
        for t in TRIALS:
            skel = read_asf(SHARED / f"{t.split('_')[0]}.asf")
            yield t, skel, read_amc(SHARED / f"{t}.amc", skel)
    else:
        skel = read_asf(ROOT / "samples" / "07.asf")
        yield "07_01", skel, read_amc(ROOT / "samples" / "07_01.amc", skel)


def fmt(x, nd=2):
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{nd}f}"


def held_out_tables(data):
    print("### Held-out accuracy\n")
    print("Train on the first frames of a trial, forecast the rest from the last training frame (no clamping;")
    print("the truth is the recording).  **Angle**: mean absolute wrapped difference over the moving bone")
    print("rotation channels, degrees.  **Position**: mean distance of the forward-kinematics joints, root")
    print("excluded, taken *relative to the root joint* (world orientation, so heading errors count), cm.")
    print("Zero-velocity repeats the last training frame; univariate embeds each channel alone (paper's")
    print("comparison), otherwise with the same settings.\n")
    for label, split in (("first 67 % (round(0.67 T), the split of `evaluate` and `mocap --held-out`)", split_point),
                         ("first T − 121 frames, so that 1 s is held out", lambda t: t - 121)):  # fmt: skip
        print(f"Training on the {label}:\n")
        print("| trial | train / test frames | method | angle 0.25 s | 0.5 s | 1 s | position 0.25 s | 0.5 s | 1 s |")
        print("|---|---|---|---|---|---|---|---|---|")
        wins = {"multivariate": 0, "univariate": 0}
        for name, skel, motion in data:
            t = motion.n_frames
            h = held_out_errors(skel, motion.values, params=MOCAP_PARAMS, fps=motion.fps, train_frames=split(t))
            for meth in ("multivariate", "univariate", "zero-velocity"):
                m = h["methods"][meth]
                a, p = m["angle_deg"], m["position_cm"]
                bold = "**" if meth == "multivariate" else ""
                print(
                    f"| {name} | {h['train_frames']} / {h['test_frames']} | {bold}{meth}{bold} | "
                    + " | ".join(fmt(v) for v in a)
                    + " | "
                    + " | ".join(fmt(v) for v in p)
                    + " |"
                )
            mv, uv, zv = (h["methods"][k] for k in ("multivariate", "univariate", "zero-velocity"))
            for key in ("angle_deg", "position_cm"):
                for i in (1, 2):
                    if np.isfinite(mv[key][i]):
                        wins["multivariate"] += mv[key][i] < zv[key][i]
                        wins["univariate"] += mv[key][i] < uv[key][i]
        print()
        print(
            f"Multivariate below zero-velocity in {wins['multivariate']} and below univariate in "
            f"{wins['univariate']} of the (trial, 0.5 s / 1 s, angle / position) cells shown.\n"
        )


CHECKS = ("limits", "bone_lengths", "gait_period", "std", "forward_speed", "jump", "skating", "channel_jump")


def _long_row(name, k, t, secs, r):
    failed = [c for c in CHECKS if not r["passed"][c]]
    return (f"| {name} | {k}x ({k * t}) | {secs:.1f} | {r['limit_violation']:.1e} | "
            f"{r['bone_length_range_mm']:.1e} | {r['gait_period_source_s']:.3f} / {r['gait_period_synth_s']:.3f}, "
            f"{100 * r['gait_period_worst_rel']:.1f}% | {r['std_ratio_min']:.2f} ({r['std_ratio_min_channel']})–"
            f"{r['std_ratio_max']:.2f} ({r['std_ratio_max_channel']}) ({100 * r['std_ratio_fail_fraction']:.1f}%) | "
            f"{r['forward_speed_source']:.3f} / {r['forward_speed_synth']:.3f}, "
            f"{100 * r['forward_speed_worst_rel']:.1f}% | {r['jump_source_cm']:.2f} / {r['jump_synth_cm']:.2f} | "
            f"{r['channel_jump_ratio']:.2f} ({r['channel_jump_channel']}) | "
            f"{r['skating_source']:.3f} / {r['skating_synth']:.3f} ({r['skating_synth'] / r['skating_source']:.2f}x) | "
            f"{', '.join(failed) or '—'} |")  # fmt: skip


def _report(skel, motion, k, mode):
    t = motion.n_frames
    t0 = time.perf_counter()
    out, stats = synthesize_motion(motion, k * t, limits=mode)
    secs = time.perf_counter() - t0
    lim = observed_limits(skel, motion.values) if mode == "observed" else None
    r = long_synthesis_report(skel, motion.values, out, fps=motion.fps, detrend=MOCAP_DETREND,
                              clamped=mode == "asf", limits=lim)  # fmt: skip
    return r, stats, secs


def _mark(ok):
    return "met" if ok else "**not met**"


def targets_table(data):
    """The #12 targets, default settings, every walk at 3x and 10x (each length its own run)."""
    print("### Targets (issue #12, default settings)\n")
    print("Each walk synthesised to 3x and to 10x its length (two separate runs of `synthesize_motion`")
    print("with the defaults, `--limits observed`); figures on the synthesised frames.  Targets: foot")
    print(f"skating <= {LIMITS['skating_ratio']}x the recording's; largest per-frame joint displacement <= the")
    print(
        f"recording's; per-channel std ratio in 0.8-1.2 on >= {100 * (1 - LIMITS['std_ratio_fail_fraction']):.0f}% of"
    )
    print(f"(channel, window) cells and none below {LIMITS['std_ratio_floor']}; per-channel frame-to-frame change <=")
    print(
        f"{LIMITS['channel_jump_ratio']}x the recording's largest; stride period within "
        f"{100 * LIMITS['gait_period_rel']:.0f}% and forward speed within {100 * LIMITS['forward_speed_rel']:.0f}%"
    )
    print("in every window.\n")
    print("| trial | length | skating / src | jump / src | std cells out of 0.8-1.2 | std min | channel jump | "
          "stride err (worst) | speed err (worst) | all met? |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|")
    tally = {}
    for name, skel, motion in data:
        for k in (3, 10):
            r, _, _ = _report(skel, motion, k, "observed")
            sk = r["skating_synth"] / r["skating_source"]
            jp = r["jump_synth_cm"] / r["jump_source_cm"]
            checks = {
                "skating": sk <= LIMITS["skating_ratio"], "jump": jp <= 1.0,
                "std band": r["std_ratio_fail_fraction"] <= LIMITS["std_ratio_fail_fraction"],
                "std floor": r["std_ratio_min"] >= LIMITS["std_ratio_floor"],
                "channel jump": r["channel_jump_ratio"] <= LIMITS["channel_jump_ratio"],
                "stride": r["gait_period_worst_rel"] <= LIMITS["gait_period_rel"],
                "speed": r["forward_speed_worst_rel"] <= LIMITS["forward_speed_rel"],
            }  # fmt: skip
            for c, ok in checks.items():
                tally.setdefault(c, []).append(ok)
            print(f"| {name} | {k}x | {sk:.2f} | {jp:.2f} | {100 * r['std_ratio_fail_fraction']:.1f}% | "
                  f"{r['std_ratio_min']:.2f} ({r['std_ratio_min_channel']}) | {r['channel_jump_ratio']:.2f} "
                  f"({r['channel_jump_channel']}) | {100 * r['gait_period_worst_rel']:.1f}% | "
                  f"{100 * r['forward_speed_worst_rel']:.1f}% | {'yes' if all(checks.values()) else 'no: ' + ', '.join(c for c, ok in checks.items() if not ok)} |")  # fmt: skip
    print()
    print("The same walks written as BVH by the project (`write_bvh`, ZXY, cm) and synthesised from the BVH")
    print("(`read_bvh` -> `bvh_skeleton` -> `synthesize_bvh`, what `chaosynth mocap walk.bvh` runs), 3x:\n")
    print("| trial (BVH) | skating / src | jump / src | std cells out | std min | channel jump | stride err | "
          "speed err | all met? |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    from chaosynth.mocap.bvh import read_bvh, write_bvh
    from chaosynth.mocap.bvhmotion import bvh_skeleton, synthesize_bvh

    with tempfile.TemporaryDirectory() as tmp:
        for name, skel, motion in data:
            path = Path(tmp) / f"{name}.bvh"
            write_bvh(path, skel, motion.values, motion.fps)
            model = bvh_skeleton(read_bvh(path))
            src = model.values()
            _, vals, _ = synthesize_bvh(model, 3 * len(src))
            r = long_synthesis_report(model.skeleton, src, vals, fps=model.bvh.fps, detrend=MOCAP_DETREND)
            failed = [c for c, ok in r["passed"].items() if not ok]
            print(f"| {name} | {r['skating_synth'] / r['skating_source']:.2f} | "
                  f"{r['jump_synth_cm'] / r['jump_source_cm']:.2f} | {100 * r['std_ratio_fail_fraction']:.1f}% | "
                  f"{r['std_ratio_min']:.2f} | {r['channel_jump_ratio']:.2f} | {100 * r['gait_period_worst_rel']:.1f}% | "
                  f"{100 * r['forward_speed_worst_rel']:.1f}% | {'yes' if not failed else 'no: ' + ', '.join(failed)} |")  # fmt: skip
    print()
    print("Held-out (train on the first T - 121 frames, 1 s held out), multivariate / zero-velocity; the target")
    print("is multivariate <= zero-velocity at every horizon, angles and positions:\n")
    print("| trial | angle 0.25 s | 0.5 s | 1 s | position 0.25 s | 0.5 s | 1 s | met? |")
    print("|---|---|---|---|---|---|---|---|")
    held = []
    for name, skel, motion in data:
        h = held_out_errors(skel, motion.values, params=MOCAP_PARAMS, fps=motion.fps, train_frames=motion.n_frames - 121,
                            detrend=MOCAP_DETREND, model_options=MOCAP_MODEL_OPTIONS)  # fmt: skip
        mv, zv = h["methods"]["multivariate"], h["methods"]["zero-velocity"]
        cells = [(mv[q][i], zv[q][i]) for q in ("angle_deg", "position_cm") for i in range(3)]
        ok = all(a <= b for a, b in cells)
        held.append(ok)
        print(
            f"| {name} | "
            + " | ".join(f"{a:.2f} / {b:.2f}{'' if a <= b else ' ✗'}" for a, b in cells)
            + f" | {_mark(ok)} |"
        )
    print()
    print(
        "Summary: "
        + "; ".join(f"{c} {_mark(all(v))} ({sum(v)}/{len(v)})" for c, v in tally.items())
        + f"; held-out {_mark(all(held))} ({sum(held)}/{len(held)} walks).\n"
    )


def long_tables(data):
    print("### Long synthesis\n")
    print("`synthesize_motion` with the defaults to 3x and 10x the source length (one run each), with `--limits")
    print("observed` (the default: input verbatim, continuation within the ASF limits widened to the input's")
    print("own range) and `--limits asf` (every frame clamped to the ASF limits, the recording too, root")
    print("shifted to keep planted feet).")
    print("Checks on the synthesised frames against the recording.  Windows: consecutive, non-overlapping,")
    print("one source length each.  **Std**: per encoded channel and window, synthesis / source (with asf")
    print("limits: / clamped source, leaving out channels clamping pins; drifting channels levelled as the")
    print("model levels them).  **Stride**: period of both feet's height (first autocorrelation peak within")
    print("85% of the highest), whole continuation and every window.  **Speed**: net root speed per window.")
    print("**Jump**: largest per-frame joint displacement, seam included.  **Channel jump**: largest")
    print("per-frame change of any encoded channel / the source's largest for that channel.  **Skating**:")
    print("mean horizontal speed of the balls of the feet on the ground (`gait.foot_skating`).  s: seconds")
    print("for that synthesis.\n")
    print("| trial | length | s | limit excess | bone len range (mm) | stride src / syn (s), worst | "
          "std ratio min–max (fail %) | speed src / syn (m/s), worst | jump src / syn (cm) | "
          "channel jump | skating src / syn (m/s) | failed |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    notes = []
    for mode in ("observed", "asf"):
        print(f"| **--limits {mode}** | | | | | | | | | | | |")
        for name, skel, motion in data:
            t = motion.n_frames
            for k in (3, 10):
                r, stats, secs = _report(skel, motion, k, mode)
                print(_long_row(name, k, t, secs, r))
            if mode == "asf":
                notes.append(
                    f"{name}: levelled {', '.join(stats['levelled'])}; {stats['input_values_clamped']} "
                    f"input values clamped; largest contact shift {100 * stats['contact_shift_max_m']:.1f} "
                    f"cm; std left out (pinned by limits): {', '.join(r['std_pinned_channels']) or 'none'}"
                )
    print()
    for line in notes:
        print(f"- {line}")
    print()


SETTINGS = [
    ("paper / kernel defaults (k 8, h 0.5, pull 1, channel)", PredictParams(), {}, None),
    ("+ global scaling", PredictParams(standardize="global"), {}, None),
    ("+ k 2, pull 0.8", replace(MOCAP_PARAMS), {}, None),
    ("+ span 3%", replace(MOCAP_PARAMS), {"max_span_fraction": 0.03}, None),
    ("+ loop rule", replace(MOCAP_PARAMS), dict(MOCAP_MODEL_OPTIONS), None),
    ("+ levelling (defaults)", replace(MOCAP_PARAMS), dict(MOCAP_MODEL_OPTIONS), MOCAP_DETREND),
    ("defaults, k 1", replace(MOCAP_PARAMS, neighbours=1), dict(MOCAP_MODEL_OPTIONS), MOCAP_DETREND),
    ("defaults, k 3 h 1", replace(MOCAP_PARAMS, neighbours=3, bandwidth=1.0), dict(MOCAP_MODEL_OPTIONS), MOCAP_DETREND),
    ("defaults, pull 0.9", replace(MOCAP_PARAMS, pull=0.9), dict(MOCAP_MODEL_OPTIONS), MOCAP_DETREND),
    ("defaults, local linear", replace(MOCAP_PARAMS, local_linear=True), dict(MOCAP_MODEL_OPTIONS), MOCAP_DETREND),
    ("defaults, no branch", replace(MOCAP_PARAMS, branch=False), dict(MOCAP_MODEL_OPTIONS), MOCAP_DETREND),
    (
        "defaults, channel scaling",
        replace(MOCAP_PARAMS, standardize="channel"),
        dict(MOCAP_MODEL_OPTIONS),
        MOCAP_DETREND,
    ),
    ("defaults, no seam blending", replace(MOCAP_PARAMS), dict(MOCAP_MODEL_OPTIONS), MOCAP_DETREND, {"blend": False}),
    (
        "defaults, no spread matching",
        replace(MOCAP_PARAMS),
        dict(MOCAP_MODEL_OPTIONS),
        MOCAP_DETREND,
        {"spread": False},
    ),
    (
        "defaults, no foot planting",
        replace(MOCAP_PARAMS),
        dict(MOCAP_MODEL_OPTIONS),
        MOCAP_DETREND,
        {"contacts": False},
    ),
    (
        "model only (no blending, spread matching, planting)",
        replace(MOCAP_PARAMS),
        dict(MOCAP_MODEL_OPTIONS),
        MOCAP_DETREND,
        {"blend": False, "spread": False, "contacts": False},
    ),
]


def tuning_table(data):
    print("### Settings\n")
    print("All walks at 10x, no clamping (the limits are a post-process), so the figures are about the model and")
    print("its clean-up (seam blending, spread matching, foot planting: on in every row unless said).")
    print("Held-out: mean multivariate angle error at 0.25 / 0.5 s (train on the first 67 %).  Failed checks: out of")
    print("4 walks x 2 lengths x 7 checks (limits excluded: unclamped).  Each row adds to the one above")
    print("until the defaults; the rest change one thing.\n")
    print("| settings | held-out angle 0.25 / 0.5 s | failed checks | std fail % | std ratio range | worst stride err | "
          "worst speed err | jump / src | channel jump | skating / src |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|")
    checks = [c for c in CHECKS if c not in ("limits", "channel_jump")]
    for label, params, opts, det, *more in SETTINGS:
        extra = more[0] if more else {}
        fails, stdf, stdlo, stdhi, per, spd, jump, cj, sk, ho = 0, [], [], [], [], [], [], [], [], []
        for _name, skel, motion in data:
            t = motion.n_frames
            out, _ = synthesize_motion(motion, 10 * t, params=params, model_options=opts, detrend=det, limits="none",
                                       **extra)  # fmt: skip
            for k in (3, 10):
                r = long_synthesis_report(skel, motion.values, out[: k * t], fps=motion.fps, detrend=det)
                fails += sum(not r["passed"][c] for c in checks)
                if k == 10:
                    stdf.append(r["std_ratio_fail_fraction"])
                    stdlo.append(r["std_ratio_min"])
                    stdhi.append(r["std_ratio_max"])
                    per.append(r["gait_period_worst_rel"])
                    spd.append(r["forward_speed_worst_rel"])
                    jump.append(r["jump_synth_cm"] / r["jump_source_cm"])
                    cj.append(r["channel_jump_ratio"])
                    sk.append(r["skating_synth"] / r["skating_source"])
            h = held_out_errors(skel, motion.values, params=params, fps=motion.fps, detrend=det, model_options=opts)
            ho.append(h["methods"]["multivariate"]["angle_deg"][:2])
        ho = np.mean(ho, axis=0)
        print(f"| {label} | {ho[0]:.2f} / {ho[1]:.2f} | {fails} / {len(data) * 2 * len(checks)} | "
              f"{100 * np.mean(stdf):.1f} | {min(stdlo):.2f}–{max(stdhi):.2f} | {100 * max(per):.1f}% | "
              f"{100 * max(spd):.1f}% | {max(jump):.2f} | {max(cj):.2f} | {max(sk):.2f} |")  # fmt: skip
    print()


def speed_table(repeat: int):
    print("### Speed\n")
    print("`chaosynth mocap samples/07_01.amc --frames 3000 -q` (316 -> 3,000 frames), a fresh process each")
    print("time, start-up included; wall-clock seconds.\n")
    exe = Path(sys.executable).with_name("chaosynth")
    cmd0 = [str(exe)] if exe.exists() else [sys.executable, "-m", "chaosynth.cli.main"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        from chaosynth.mocap.bvh import write_bvh

        skel = read_asf(ROOT / "samples" / "07.asf")
        bvh_in = Path(tmp) / "07_01.bvh"
        write_bvh(bvh_in, skel, read_amc(ROOT / "samples" / "07_01.amc", skel).values, 120.0)
        amc_in = str(ROOT / "samples" / "07_01.amc")
        for inp, extra, label in ((amc_in, [], "AMC only"), (amc_in, ["--bvh", "o.bvh"], "AMC + BVH"),
                                  (amc_in, ["--render", "o.mp4"], "AMC + stick-figure MP4 (750 frames at 30 fps)"),
                                  (str(bvh_in), [], "BVH in, BVH out (07_01 written as BVH)")):  # fmt: skip
            times = []
            ext = Path(inp).suffix
            for i in range(repeat):
                args = [a if not a.startswith("o.") else str(Path(tmp) / f"{i}{a}") for a in extra]
                cmd = cmd0 + ["mocap", inp, "--frames", "3000", "-q",
                              "-o", str(Path(tmp) / f"{i}{len(rows)}{ext}"), *args]  # fmt: skip
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True)
                times.append(time.perf_counter() - t0)
            rows.append((label, statistics.median(times), min(times)))
    print("| run | median s | best s |")
    print("|---|---|---|")
    for label, med, best in rows:
        print(f"| {label} | {med:.2f} | {best:.2f} |")
    print()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-tuning", action="store_true")
    args = ap.parse_args(argv)
    data = list(trials(args.quick))
    print("## Motion capture\n")
    print(
        f"Produced by `.venv/bin/python benchmarks/bench_mocap.py{' --quick' if args.quick else ''}` "
        f"({', '.join(d[0] for d in data)}, 120 fps).\n"
    )
    targets_table(data)
    held_out_tables(data)
    long_tables(data)
    if not (args.quick or args.no_tuning):
        tuning_table(data)
    speed_table(1 if args.quick else 3)


if __name__ == "__main__":
    main()
