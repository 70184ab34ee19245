"""Video textures (Schödl, Szeliski, Salesin & Essa, SIGGRAPH 2000).

A video texture replays frames of the source clip, jumping from frame i to a
frame j whose look resembles the natural successor ``i + 1``:

1. ``D[i, j] = ||x_i - x_j||`` (L2 between frames) through the T x T Gram matrix
   of the centred clip (memory O(T * C), no C x C matrix);
2. ``D'`` filters D along its diagonals with a binomial kernel of ``2 m`` taps,
   ``D'[i, j] = sum_{k=-m}^{m-1} w_k D[i+k, j+k]`` (weights renormalised where
   the window leaves the clip), so a jump also matches the neighbouring frames,
   i.e. the dynamics;
3. the cost of the transition i -> j is ``c[i, j] = D'[i+1, j] ** power``.  The
   last frame has no successor; instead of a dead end it gets
   ``c[T-1, j] = D'[T-1, j-1] ** power`` (j >= 1: jump to j when j's predecessor
   looks like frame T-1), so every frame has somewhere to go;
4. with ``avoid_dead_ends`` the Q-learning-style future cost of the paper is
   added, ``c''[i, j] = c[i, j] + alpha * min_k c''[j, k]`` (solved exactly by
   policy iteration), which steers away from frames whose only exits are poor,
   typically those just before the end of the clip;
5. ``P[i, j] ∝ exp(-c''[i, j] / sigma)`` with ``sigma = sigma_scale`` times the
   mean nonzero transition cost ``c``.

Forecasting samples the next source frame from row ``P[i]`` at every step with a
seeded generator and returns the visited frames.
"""

from __future__ import annotations

from math import comb

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.predict.base import Baseline, check_start, check_steps, register
from chaosynth.validation import as_series, check_bool, check_seed, positive_float, require_fitted, unit_interval

__all__ = ["VideoTexturePredictor", "frame_distances", "filter_distances"]


def frame_distances(x: np.ndarray) -> np.ndarray:
    """L2 distances between all frames of ``x [shape=(T, C)]``, ``[shape=(T, T)]``.

    Computed from the Gram matrix of the mean-centred frames (centring changes no
    distance but keeps the cancellation in ``|a|^2 + |b|^2 - 2 a.b`` small).
    """
    xc = x - x.mean(axis=0)
    g = xc @ xc.T
    sq = np.diag(g)
    d2 = sq[:, None] + sq[None, :] - 2.0 * g
    np.clip(d2, 0.0, None, out=d2)
    d = np.sqrt(d2)
    np.fill_diagonal(d, 0.0)
    sym: np.ndarray = 0.5 * (d + d.T)
    return sym


def binomial_taps(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Offsets ``-m..m-1`` and normalised binomial weights of the 2m-tap kernel (m = 0: identity)."""
    if m == 0:
        return np.array([0]), np.array([1.0])
    offsets = np.arange(-m, m)
    w = np.array([comb(2 * m - 1, k) for k in range(2 * m)], dtype=np.float64)
    return offsets, w / w.sum()


def filter_distances(d: np.ndarray, m: int) -> np.ndarray:
    """Filter ``d [shape=(T, T)]`` along its diagonals with the 2m-tap binomial kernel.

    ``out[i, j] = sum_k w_k d[i+k, j+k] / sum_k w_k`` over the offsets k for which
    both ``i + k`` and ``j + k`` are inside the clip.
    """
    t = d.shape[0]
    offsets, weights = binomial_taps(m)
    acc = np.zeros_like(d)
    norm = np.zeros_like(d)
    for k, w in zip(offsets, weights):
        k = int(k)
        if abs(k) >= t:
            continue
        if k >= 0:
            acc[: t - k, : t - k] += w * d[k:, k:]
            norm[: t - k, : t - k] += w
        else:
            acc[-k:, -k:] += w * d[: t + k, : t + k]
            norm[-k:, -k:] += w
    filtered: np.ndarray = acc / norm
    return filtered


def _future_costs(cost: np.ndarray, alpha: float, max_iter: int = 200) -> np.ndarray:
    """Solve ``m[j] = min_k (cost[j, k] + alpha * m[k])`` by policy iteration.

    ``cost`` may hold ``inf`` for forbidden transitions; every row needs a finite entry.
    """
    t = cost.shape[0]
    rows = np.arange(t)
    policy = np.argmin(cost, axis=1)
    m = np.zeros(t)
    for _ in range(max_iter):
        p = np.zeros((t, t))
        p[rows, policy] = 1.0
        m = np.linalg.solve(np.eye(t) - alpha * p, cost[rows, policy])
        q = cost + alpha * m[None, :]
        best = np.argmin(q, axis=1)
        current = q[rows, policy]
        improve = q[rows, best] < current - 1e-12 * np.maximum(np.abs(current), 1.0)
        if not improve.any():
            break
        policy = np.where(improve, best, policy)
    return m


@register("video-texture")
class VideoTexturePredictor(Baseline):
    """Schödl et al. (2000) video textures: a random walk over the source frames.

    Parameters
    ----------
    sigma_scale : float, default 0.05
        ``sigma`` of ``P ∝ exp(-cost / sigma)`` as a fraction of the mean nonzero
        transition cost; small values keep to the best (natural or near-identical)
        transitions, large values jump more freely.
    filter_taps : int, default 2
        Half-width m of the 2m-tap binomial diagonal filter (0: no filtering).
    seed : int, default 0
        Each :meth:`forecast` call samples from a fresh ``np.random.default_rng(seed)``.
    avoid_dead_ends : bool, default True
        Add the discounted future cost (paper section 3.3).
    alpha : float, default 0.99
        Discount of the future cost, in [0, 1).
    power : float, default 1.0
        Exponent p applied to the filtered distances in the transition cost.

    Attributes (after fit)
    ----------------------
    frames : ndarray [shape=(T, C)]
        Copy of the source clip.
    distances : ndarray [shape=(T, T)]
        Raw frame distances D.
    filtered_distances : ndarray [shape=(T, T)]
        D' (diagonal-filtered).
    transition_costs : ndarray [shape=(T, T)]
        ``c[i, j]`` including the future cost when ``avoid_dead_ends``
        (``inf`` where forbidden: only ``c[T-1, 0]``).
    future_costs : ndarray [shape=(T,)]
        ``min_k c''[j, k]`` of every frame j (zeros without ``avoid_dead_ends``).
    sigma : float
    transition_matrix : ndarray [shape=(T, T)]
        Row-stochastic ``P[i, j]``, probability of showing frame j after frame i.
    """

    name = "video-texture"

    def __init__(
        self,
        sigma_scale: float = 0.05,
        filter_taps: int = 2,
        seed: int = 0,
        avoid_dead_ends: bool = True,
        alpha: float = 0.99,
        power: float = 1.0,
    ) -> None:
        self.sigma_scale = positive_float(sigma_scale, "sigma_scale")
        if isinstance(filter_taps, bool) or not isinstance(filter_taps, (int, np.integer)) or filter_taps < 0:
            raise ParameterError(f"filter_taps: expected a non-negative integer, got {filter_taps!r}")
        self.filter_taps = int(filter_taps)
        self.seed = check_seed(seed)
        self.avoid_dead_ends = check_bool(avoid_dead_ends, "avoid_dead_ends")
        self.alpha = unit_interval(alpha, "alpha", "[0, 1)")
        self.power = positive_float(power, "power")
        self.frames: np.ndarray | None = None
        self.distances: np.ndarray | None = None
        self.filtered_distances: np.ndarray | None = None
        self.transition_costs: np.ndarray | None = None
        self.future_costs: np.ndarray | None = None
        self.transition_matrix: np.ndarray | None = None
        self.sigma: float | None = None

    def fit(self, x: ArrayLike) -> VideoTexturePredictor:
        """Build the transition matrix of ``x [shape=(T, C)]``, T >= 2."""
        x = as_series(x, "x", min_length=2)
        t = x.shape[0]
        d = frame_distances(x)
        dp = filter_distances(d, self.filter_taps)
        cost = np.empty((t, t))
        cost[:-1] = dp[1:] ** self.power
        cost[-1, 0] = np.inf
        cost[-1, 1:] = dp[-1, :-1] ** self.power
        finite = cost[np.isfinite(cost)]
        nonzero = finite[finite > 0]
        sigma = self.sigma_scale * float(nonzero.mean()) if nonzero.size else 1.0
        m = _future_costs(cost, self.alpha) if self.avoid_dead_ends else np.zeros(t)
        total = cost + self.alpha * m[None, :]
        logits = -(total - total.min(axis=1, keepdims=True)) / sigma
        p = np.exp(logits)
        p /= p.sum(axis=1, keepdims=True)
        self.frames = x.copy()
        self.distances, self.filtered_distances = d, dp
        self.future_costs = m
        self.transition_costs, self.sigma, self.transition_matrix = total, sigma, p
        self._cdf = np.cumsum(p, axis=1)
        self._last_nonzero = t - 1 - np.argmax(p[:, ::-1] > 0, axis=1)
        return self

    def indices(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Source-frame index of every forecast row, ``[shape=(steps,)]`` (seeded walk)."""
        require_fitted(self, "transition_matrix")
        assert self.frames is not None  # for mypy: fitted
        steps = check_steps(steps)
        t = self.frames.shape[0]
        start = check_start(start, t)
        rng = np.random.default_rng(self.seed)
        u = rng.random(steps)
        out = np.empty(steps, dtype=np.intp)
        cur = start
        for k in range(steps):
            cdf = self._cdf[cur]
            nxt = int(np.searchsorted(cdf, u[k] * cdf[-1], side="right"))
            cur = min(nxt, int(self._last_nonzero[cur]))
            out[k] = cur
        return out

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """The frames visited after frame ``start``; returns ``[shape=(steps, C)]``."""
        idx = self.indices(steps, start=start)
        assert self.frames is not None  # for mypy: indices() checked it
        frames: np.ndarray = self.frames[idx]
        return frames
