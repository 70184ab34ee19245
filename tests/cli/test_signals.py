"""SIGTERM, SIGHUP and SIGINT clean up like Ctrl-C; pool workers never outlive the parent (even SIGKILL).

Each test runs the real CLI in a subprocess on a tiny clip with two workers and
signals it once the synthesis runs.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from chaosynth.io.video import write_video

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc for the workers")


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = next(ln for ln in Path(f"/proc/{pid}/status").read_text().splitlines() if ln.startswith("State:"))
    except (OSError, StopIteration):
        return False
    return "Z" not in state.split()[1]  # a zombie has exited


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    rng = np.random.default_rng(1)
    t = np.arange(30)[:, None, None, None]
    y, x = np.mgrid[:32, :32]
    f = 120 + 90 * np.sin(2 * np.pi * (t / 7 + x[None, :, :, None] / 32 + y[None, :, :, None] / 40))
    p = tmp_path_factory.mktemp("sig") / "sig.avi"
    write_video(p, (f + rng.normal(0, 5, (30, 32, 32, 1))).clip(0, 255).astype(np.uint8), 10)
    return p


def _start(clip, out):
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "chaosynth.cli.main",
            "texture",
            str(clip),
            "--method",
            "kernel",  # the method that runs in worker processes (the coherent renderer starts none)
            "-n",
            "100000",
            "-j",
            "2",
            "--patch",
            "16",
            "--overlap",
            "4",
            "-o",
            str(out),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
    )
    lines = []
    for line in proc.stderr:
        lines.append(line)
        if "synthesizing" in line:
            break
    deadline = time.monotonic() + 20
    while len(_children(proc.pid)) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)  # into the patches
    workers = _children(proc.pid)
    if not (len(workers) >= 2 and proc.poll() is None):
        if proc.poll() is None:  # no runaway command left behind (it was asked for 100000 frames)
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        pytest.fail(f"expected a running command with 2 workers, got {len(workers)}: {''.join(lines)}")
    return proc, workers, lines


def _gone(pids, seconds=5.0) -> list[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        alive = [p for p in pids if _alive(p)]
        if not alive:
            return []
        time.sleep(0.05)
    return alive


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_signal_cleans_up_and_exits_128_plus_signal(clip, tmp_path, sig):
    out = tmp_path / "out.avi"
    proc, workers, _ = _start(clip, out)
    proc.send_signal(sig)
    try:
        proc.wait(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    err = proc.stderr.read().strip().splitlines()
    assert proc.returncode == 128 + sig, err
    name = "interrupted" if sig == signal.SIGINT else f"terminated by {signal.Signals(sig).name}"
    assert err and err[-1] == f"Error: {name}", err
    assert not any("Traceback" in ln for ln in err), err
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no output, no hidden temporary
    assert _gone(workers) == []


def test_workers_die_with_a_killed_parent(clip, tmp_path):
    proc, workers, _ = _start(clip, tmp_path / "out.avi")
    proc.kill()
    proc.wait(timeout=10)
    assert _gone(workers) == []


def test_signal_during_writing_removes_the_temporary(tmp_path):
    from chaosynth.cli.signals import Terminated, signals_as_interrupts
    from chaosynth.io.atomic import atomic_path

    out = tmp_path / "o.csv"
    with pytest.raises(Terminated) as info:
        with signals_as_interrupts():
            with atomic_path(out) as tmp:
                tmp.write_text("half")
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(5)  # the handler raises before this ends
    assert info.value.exit_code == 143
    assert list(tmp_path.iterdir()) == []
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # restored


def test_signal_during_the_final_rename_is_held_until_it_is_done(tmp_path, monkeypatch):
    from chaosynth.cli.signals import Terminated, signals_as_interrupts
    from chaosynth.io import atomic

    out = tmp_path / "frames"
    atomic_path = atomic.atomic_path
    with atomic_path(out, directory=True) as tmp:
        (tmp / "frame_00000.png").write_bytes(b"old")
    real = atomic.os.rename
    calls = []

    def rename(a, b):  # the signal arrives between moving the old folder aside and moving the new one in
        calls.append((a, b))
        real(a, b)
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(atomic.os, "rename", rename)
    with pytest.raises(Terminated):
        with signals_as_interrupts():
            with atomic_path(out, directory=True) as tmp:
                (tmp / "frame_00000.png").write_bytes(b"new")
    monkeypatch.undo()
    assert (out / "frame_00000.png").read_bytes() == b"new"  # complete, and nothing left aside
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames"]
