"""Synthetic signals whose embedding parameters are known."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp


def lorenz_x(n: int, dt: float = 0.01, transient: int = 2000) -> np.ndarray:
    def f(_t, s):
        return [10 * (s[1] - s[0]), s[0] * (28 - s[2]) - s[1], s[0] * s[1] - 8 / 3 * s[2]]

    t = np.arange(n + transient) * dt
    sol = solve_ivp(f, (0, t[-1]), [1.0, 1.0, 1.0], t_eval=t, rtol=1e-9, atol=1e-9)
    return sol.y[0, transient:]


def henon_x(n: int, transient: int = 100) -> np.ndarray:
    x = np.zeros(n + transient)
    y = np.zeros(n + transient)
    x[0] = 0.1
    for i in range(n + transient - 1):
        x[i + 1] = 1 - 1.4 * x[i] ** 2 + y[i]
        y[i + 1] = 0.3 * x[i]
    return x[transient:]


def paper_signals(n: int = 600, period: float = 37.3) -> dict[str, np.ndarray]:
    """The paper's Fig. 5 inputs: two-channel sine, triangle and ramp (non-whole period)."""
    t = np.arange(n)

    def tri(u):
        return 2 * np.abs((u % 1) - 0.5)

    return {
        "sine": np.stack([np.sin(2 * np.pi * t / period), np.cos(2 * np.pi * t / period)], 1),
        "triangle": np.stack([tri(t / period), tri(t / period + 0.25)], 1),
        "ramp": np.stack([(t / period) % 1, (t / period + 0.5) % 1], 1),
    }


def ar_texture(
    rng: np.random.Generator,
    t: int = 60,
    h: int = 24,
    w: int = 32,
    c: int | None = None,
    phi: float = 0.9,
    mean: float = 128.0,
    sd: float = 25.0,
) -> np.ndarray:
    """Stationary AR(1) video in time: consecutive frames correlated, far ones not."""
    shape = (h, w) if c is None else (h, w, c)
    x = np.empty((t,) + shape)
    x[0] = rng.standard_normal(shape)
    for i in range(1, t):
        x[i] = phi * x[i - 1] + math.sqrt(1 - phi**2) * rng.standard_normal(shape)
    return mean + sd * x


def tiny_sine_avi(path: Path, width: int = 16, frames: int = 20) -> Path:
    """A small grey AVI of a drifting sine (``frames`` x ``width`` x ``width``), for CLI tests; returns ``path``."""
    from chaosynth.io.video import write_video

    t = np.arange(frames)[:, None, None, None]
    x = np.arange(width)[None, None, :, None]
    write_video(path, (120 + 90 * np.sin(t / 3 + x / 4)).astype(np.uint8).repeat(width, axis=1), 10)
    return path


def packet_offsets(path: Path) -> list[int]:
    """Byte offsets of the video packets in ``path``, in order (to cut a file inside a chosen frame's data)."""
    import av

    with av.open(str(path)) as c:
        return sorted(p.pos for p in c.demux(c.streams.video[0]) if p.size)
