"""Memory and time of ``series`` and ``analyze`` against rows (10^5, 10^6 x 2 columns), for BENCHMARKS.md.

Use: python benchmarks/bench_reliability.py [ROWS ...]   (default 100000 1000000; the 10^6 analyze takes minutes)
Each run is a fresh CLI process measured by benchmarks/peak_rss.py (summed RSS of the process tree).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def main(rows: list[int]) -> None:
    with tempfile.TemporaryDirectory() as d:
        print("| command | rows | peak RSS (MB) | wall (s) |\n|---|---:|---:|---:|")
        for n in rows:
            t = np.arange(n)
            x = np.stack([np.sin(t * 0.05) + 0.1 * np.sin(t * 0.37), np.cos(t * 0.05)], 1)
            csv = Path(d) / f"s{n}.csv"
            np.savetxt(csv, x, delimiter=",", header="a,b", comments="", fmt="%.8f")
            for args in (
                ["series", str(csv), "-n", "10", "-o", str(Path(d) / "o.csv"), "--force", "-q"],
                ["analyze", str(csv), "-q"],
            ):
                r = subprocess.run(
                    [sys.executable, str(HERE / "peak_rss.py"), sys.executable, "-m", "chaosynth.cli.main", *args],
                    capture_output=True,
                    text=True,
                )
                line = r.stderr.strip().splitlines()[-1]
                vals = dict(kv.split("=") for kv in line.split())
                print(f"| {args[0]} | {n} | {vals['peak_rss_mb']} | {vals['wall_s']} |", flush=True)


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [100_000, 1_000_000])
