"""The series benchmarks' data and forecast protocol (numpy only, shared with the peers' venv).

Each benchmark trains on the first ``train`` samples and forecasts iteratively
from ``origins`` in the held-out part, using only the history up to the origin;
NRMSE = RMS error at each horizon over the origins / std of the held-out part.

- lorenz: x of Lorenz (sigma 10, rho 28, beta 8/3), RK4, dt 0.01, start (1, 1, 1),
  1,000 transient steps dropped; 10,000 samples, train 0..4,999, 20 origins in
  5,000..9,400 (issue #13's protocol).
- rossler: x of Roessler (a = b = 0.2, c = 5.7), RK4, dt 0.1, same protocol.
- laser: Santa Fe A (shared nolitsa_laser.dat), train 4,000, 100 origins 4,000..8,950.
- breath: Santa Fe B1 chest volume (shared nolitsa_br1.dat, column 2), train 2,048,
  196 origins 2,048..3,998.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "chaotic-series"
HORIZONS = (1, 10, 50)


def rk4(f, s0, n: int, dt: float, transient: int) -> np.ndarray:
    s = np.array(s0, dtype=float)
    out = np.empty((n, s.size))
    for i in range(n + transient):
        k1 = f(s)
        k2 = f(s + dt / 2 * k1)
        k3 = f(s + dt / 2 * k2)
        k4 = f(s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if i >= transient:
            out[i - transient] = s
    return out


def lorenz(n: int = 10_000) -> np.ndarray:
    def f(s):
        return np.array([10 * (s[1] - s[0]), s[0] * (28 - s[2]) - s[1], s[0] * s[1] - 8 / 3 * s[2]])

    return rk4(f, (1.0, 1.0, 1.0), n, 0.01, 1000)[:, 0]


def rossler(n: int = 10_000) -> np.ndarray:
    def f(s):
        return np.array([-s[1] - s[2], s[0] + 0.2 * s[1], 0.2 + s[2] * (s[0] - 5.7)])

    return rk4(f, (1.0, 1.0, 1.0), n, 0.1, 1000)[:, 0]


def benchmarks(names=None) -> dict:
    """``{name: (series, train, origins)}``; the shared series only where the data exist."""
    out = {
        "lorenz": (lorenz(), 5000, np.linspace(5000, 9400, 20).astype(int)),
        "rossler": (rossler(), 5000, np.linspace(5000, 9400, 20).astype(int)),
    }
    if (DATA / "nolitsa_laser.dat").exists():
        out["laser"] = (np.loadtxt(DATA / "nolitsa_laser.dat"), 4000, np.arange(4000, 9000, 50))
    if (DATA / "nolitsa_br1.dat").exists():
        out["breath"] = (np.loadtxt(DATA / "nolitsa_br1.dat")[:, 1], 2048, np.arange(2048, 4000, 10))
    return {k: v for k, v in out.items() if names is None or k in names}


def score(forecast_from, x: np.ndarray, train: int, origins, horizons=HORIZONS) -> dict:
    """NRMSE per horizon of ``forecast_from(history, steps) -> (steps,)`` over the origins."""
    hmax = max(horizons)
    err = {h: [] for h in horizons}
    for o in origins:
        f = np.asarray(forecast_from(x[:o], hmax), dtype=float).ravel()
        for h in horizons:
            err[h].append(f[h - 1] - x[o + h - 1])
    sd = x[train:].std()
    return {h: float(np.sqrt(np.mean(np.square(e))) / sd) for h, e in err.items()}
