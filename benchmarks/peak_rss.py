"""Run a command; sample the summed RSS of it and its descendants every 0.1 s; print the peak (MB) on stderr.

Use: python benchmarks/peak_rss.py COMMAND ARGS...   (Linux: reads /proc)
Summed RSS counts shared library pages once per process, so it overstates a
pool's total by about 100 MB per worker; differences between runs are exact.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path


def _tree(pid: int) -> list[int]:
    kids: dict[int, list[int]] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            kids.setdefault(int(stat.rsplit(")", 1)[1].split()[1]), []).append(int(d.name))
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo += kids.get(p, [])
    return out


def _rss(pid: int) -> int:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def main(cmd: list[str]) -> int:
    t0 = time.time()
    proc = subprocess.Popen(cmd)
    peak = 0
    while proc.poll() is None:
        peak = max(peak, sum(_rss(q) for q in _tree(proc.pid)))
        time.sleep(0.1)
    print(f"peak_rss_mb={peak / 1e6:.0f} wall_s={time.time() - t0:.1f} rc={proc.returncode}", file=sys.stderr)
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
