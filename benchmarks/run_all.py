"""Run every ``benchmarks/bench_*.py`` script and print their markdown, one after another.

Each script is a standalone program printing markdown on stdout (a section of
BENCHMARKS.md).  ``--quick`` is passed on to the scripts that accept it;
``--only NAME`` runs the scripts whose name contains NAME.  Exit code 1 when a
script failed (the others still run).

Run: ``make bench`` or ``.venv/bin/python benchmarks/run_all.py [--quick] [--only scale]``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def scripts(only: list[str] | None = None) -> list[Path]:
    found = sorted(HERE.glob("bench_*.py"))
    if only:
        found = [p for p in found if any(o in p.stem for o in only)]
    return found


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="pass --quick to the scripts that have it")
    ap.add_argument("--only", action="append", help="run only scripts whose name contains this (repeatable)")
    args = ap.parse_args(argv)
    todo = scripts(args.only)
    if not todo:
        print("no benchmark scripts found", file=sys.stderr)
        return 1
    failed = []
    for path in todo:
        cmd = [sys.executable, str(path)]
        if args.quick and "--quick" in path.read_text(encoding="utf-8"):
            cmd.append("--quick")
        print(f"<!-- {path.name}{' --quick' if '--quick' in cmd else ''} -->", flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call(cmd, cwd=HERE.parent)
        print(f"\n<!-- {path.name}: exit {rc} after {time.perf_counter() - t0:.0f} s -->\n", flush=True)
        if rc != 0:
            failed.append(path.name)
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
