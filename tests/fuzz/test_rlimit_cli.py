"""The CLI under a memory limit (RLIMIT_AS): an oversized --frames is refused up front, not killed or OOM."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from chaosynth.io.video import write_video

REPO = Path(__file__).resolve().parents[2]
LIMIT = 2 * 1024**3


def _limited(args, cwd):
    def pre():
        resource.setrlimit(resource.RLIMIT_AS, (LIMIT, LIMIT))

    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run(
        [sys.executable, "-m", "chaosynth.cli.main", *map(str, args)],
        preexec_fn=pre,
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=120,
    )


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS semantics are Linux's")
def test_oversized_frames_refused_under_rlimit(tmp_path):
    t = np.arange(20)[:, None, None, None]
    x = np.arange(16)[None, None, :, None]
    clip = tmp_path / "c.avi"
    write_video(clip, (120 + 90 * np.sin(t / 3 + x / 4)).astype(np.uint8).repeat(16, axis=1), 10)
    ok = _limited(["texture", clip, "-n", 30, "-j", 1, "-q", "-o", tmp_path / "small.avi"], tmp_path)
    if ok.returncode != 0:
        pytest.skip(f"this environment needs more than {LIMIT >> 20} MB of address space: {ok.stderr[-200:]}")
    t0 = time.monotonic()
    r = _limited(["texture", clip, "-n", 10**7, "-j", 1, "-o", tmp_path / "big.avi"], tmp_path)
    assert r.returncode == 1, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines[-1].startswith("Error: --frames 10000000: the run would need about"), r.stderr
    assert "available" in lines[-1] and "fit" in lines[-1]
    assert "Traceback" not in r.stderr and time.monotonic() - t0 < 60
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.avi", "small.avi"]
