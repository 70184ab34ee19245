"""Speed of ``chaosynth texture`` (the coherent default) against issue #11's goals, start-up included.

Each row runs the command as a user would, in a fresh process from a scratch folder:
``python -m chaosynth.cli.main texture IN --frames N [--gray] -o OUT.mkv -q``, with
this tree on ``PYTHONPATH``.  Wall time is the best of ``--repeat`` runs (the machine's
speed varies from hour to hour; BENCHMARKS.md, "Speed (coherent)"); peak memory is the
larger of the command's own peak RSS (``wait4``) and the summed RSS of its process tree,
sampled every 0.1 s (the coherent renderer runs in the command's own process).

Run: ``.venv/bin/python benchmarks/bench_speed.py [--quick] [--repeat 3]`` (also in
``make bench``).  Needs ../shared/data/dynamic-textures; ``--quick``: the 64x64 clip only.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from peak_rss import _rss, _tree  # noqa: E402 - the benchmarks' own helper, run as a script

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "dynamic-textures"

#: label, input (under DATA), texture options, goal seconds (None: no goal), goal peak MB
GOALS: list[tuple[str, str, list[str], float | None, float | None]] = [
    ("fire5 64x64x100 colour -> 300", "gpeyre-siims2014/fire5_exemplar.avi", ["--frames", "300"], 3.0, None),
    ("fire5 64x64x100 grey -> 300", "gpeyre-siims2014/fire5_exemplar.avi", ["--frames", "300", "--gray"], None, None),
    (
        "boiling water 352x288x250 grey -> 750",
        "dyntex-clips/55fa210_boiling_water.avi",
        ["--frames", "750", "--gray"],
        30.0,
        None,
    ),
    ("flag 352x288x250 grey -> 750", "dyntex-clips/571c110_flag.avi", ["--frames", "750", "--gray"], 30.0, None),
    (
        "boiling water 352x288x250 colour -> 750",
        "dyntex-clips/55fa210_boiling_water.avi",
        ["--frames", "750"],
        90.0,
        None,
    ),
    ("flag 352x288x250 colour -> 750", "dyntex-clips/571c110_flag.avi", ["--frames", "750"], 90.0, None),
    (
        "flame 1280x720x100 grey -> 300",
        "hd-clips/flame_1280x720.mp4",
        ["--input-frames", "100", "--frames", "300", "--gray"],
        90.0,
        2000.0,
    ),
]
QUICK = 2


def run_once(inp: Path, opts: list[str], folder: Path) -> tuple[float, float, int]:
    """Wall seconds, peak MB of the process tree and exit code of one command."""
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    cmd = [sys.executable, "-m", "chaosynth.cli.main", "texture", str(inp), *opts, "-o", "out.mkv", "-q", "--force"]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=folder, env=env)  # not the repository: python -m puts the cwd first
    peak = 0
    while True:
        done, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if done:
            break
        peak = max(peak, sum(_rss(q) for q in _tree(proc.pid)))
        time.sleep(0.1)
    wall = time.perf_counter() - t0
    # the sampled tree misses a short peak; wait4 gives the command's own largest RSS exactly (KB on Linux)
    peak = max(peak, usage.ru_maxrss * 1024)
    return wall, peak / 1e6, os.waitstatus_to_exitcode(status)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="only the 64x64 clip")
    ap.add_argument("--repeat", type=int, default=2, help="runs per row; the best wall time is shown (default 2)")
    args = ap.parse_args(argv)
    if not DATA.is_dir():
        print(f"{DATA} is absent: this benchmark needs the shared data", file=sys.stderr)
        return 1
    rows = GOALS[:QUICK] if args.quick else GOALS
    print(
        f"Produced by `.venv/bin/python benchmarks/bench_speed.py{' --quick' if args.quick else ''} --repeat {args.repeat}`"
    )
    print(f"(load average before: {os.getloadavg()[0]:.1f}).\n")
    print("| clip | best wall s | all runs s | peak MB | goal | met? |")
    print("|---|---:|---|---:|---|---|")
    failed = 0
    with tempfile.TemporaryDirectory(prefix="chaosynth-speed-") as tmp:
        for label, rel, opts, goal_s, goal_mb in rows:
            runs = [run_once(DATA / rel, opts, Path(tmp)) for _ in range(max(1, args.repeat))]
            if any(rc != 0 for _, _, rc in runs):
                print(f"| {label} | failed (exit {[rc for _, _, rc in runs]}) | | | | |")
                failed += 1
                continue
            best, peak = min(r[0] for r in runs), max(r[1] for r in runs)
            goal = (f"<= {goal_s:g} s" if goal_s else "") + (f" within {goal_mb / 1000:g} GB" if goal_mb else "")
            met = (
                ""
                if goal_s is None
                else ("met" if best <= goal_s and (goal_mb is None or peak <= goal_mb) else "missed")
            )
            every = " / ".join(f"{r[0]:.2f}" for r in runs)
            print(f"| {label} | {best:.2f} | {every} | {peak:.0f} | {goal} | {met} |", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
