"""Nadaraya-Watson kernel regression in a multivariate delay embedding (paper eq. 5-6).

The next state follows the weighted displacement of the nearest neighbours on
the attractor:

    z_{t+1} = sum_k w_k (y_{k+1} + pull * (z_t - y_k))

``pull = 1`` is the paper's ``sum_k w_k (y_{k+1} - y_k + z_t)``; ``pull < 1``
draws the state back toward the neighbours' successors, i.e. onto the
attractor (``pull = 0`` is plain regression of the successor).

Distance scale.  The bandwidth ``h`` is measured in units of the attractor's
typical spacing ``s``: the median distance from a training row to its nearest
training row outside the Theiler window.  Weights are
``K(||z - y_k|| / (h s))``, so the same ``h`` works for data in [0, 1], in degrees
or in grey levels, and for any embedding width.  Gaussian weights are computed
relative to the nearest neighbour (``exp(-(u_k^2 - u_1^2) / 2)``), so they never
underflow to 0/0 when every neighbour is far.

Consistent delays (``consistent=True``, default).  A predicted row has one new
sample per channel (its newest coordinate); every other coordinate is a delayed
copy of a value already known or predicted.  The consistent mode predicts only
the new samples and rebuilds the row from the history, so a row never disagrees
with its own past.  ``consistent=False`` iterates the full predicted row as in
the paper.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.embedding.delay import CapReport, DelayLayout, cap_layout, embed
from chaosynth.embedding.estimate import DIM_METHODS, EmbeddingEstimate, estimate_embedding
from chaosynth.embedding.skill import MODEL_SELECT, SELECT_METHODS, SkillSelection
from chaosynth.errors import ParameterError
from chaosynth.neighbours import pairwise_sq_dists, smallest_k
from chaosynth.predict.base import ModelSummary, check_start, check_steps, register
from chaosynth.predict.no_stall import LOOP_PERIODS, NoStallGuard, dominant_period, loop_settings
from chaosynth.validation import as_series, check_bool, check_seed, positive_float, positive_int, require_fitted

KERNELS = ("gaussian", "epanechnikov")
STANDARDIZE = ("channel", "global", "none")
K_GRID = (1, 2, 3, 5, 8, 12, 20)
H_GRID = (0.125, 0.25, 0.5, 1.0, 2.0, 4.0)


def kernel_weights(d2: np.ndarray, scale2: np.ndarray | float, kernel: str) -> np.ndarray:
    """Normalised kernel weights along the last axis.

    Parameters
    ----------
    d2 : np.ndarray [shape=(..., k)]
        Squared distances of the k neighbours.
    scale2 : float or np.ndarray [shape=(...)]
        ``(h s)^2``.
    kernel : {"gaussian", "epanechnikov"}

    Returns
    -------
    np.ndarray [shape=(..., k)]
        Non-negative, summing to 1 along the last axis.
    """
    scale2 = np.asarray(scale2, dtype=np.float64)
    u2: np.ndarray = d2 / np.maximum(scale2[..., None] if scale2.ndim else scale2, 1e-300)
    w: np.ndarray
    if kernel == "gaussian":
        w = np.exp(-0.5 * (u2 - u2.min(axis=-1, keepdims=True)))
    else:
        w = np.maximum(1.0 - u2, 0.0)
        empty = w.sum(axis=-1) <= 0
        if np.any(empty):
            # No neighbour inside the support: widen this query's bandwidth to
            # just beyond its farthest neighbour.
            far = u2.max(axis=-1, keepdims=True) * (1.0 + 1e-6)
            w = np.where(empty[..., None], np.maximum(1.0 - u2 / np.maximum(far, 1e-300), 0.0), w)
            still = w.sum(axis=-1) <= 0
            if np.any(still):
                w = np.where(still[..., None], 1.0, w)
    normalised: np.ndarray = w / w.sum(axis=-1, keepdims=True)
    return normalised


#: Memory for one block of query-to-row distances in :func:`attractor_scale`.
SCALE_BLOCK_BYTES = 32 * 1024 * 1024
#: Long series of few coordinates (a 10^6-row CSV) use a kd-tree in :func:`attractor_scale`:
#: the blocked brute force costs 1000 x rows distances (18 s for 10^6 rows).
TREE_MIN_ROWS = 50_000
TREE_MAX_COLUMNS = 16


def attractor_scale(rows: np.ndarray, *, theiler: int = 1, max_points: int = 1000) -> float:
    """Median distance from a row to its nearest row outside the Theiler window.

    Up to ``max_points`` evenly spaced rows are used as queries (deterministic).
    Returns 1e-9 of the attractor's spread when most rows have an exact
    duplicate, and 1.0 for degenerate input (all rows equal).
    """
    n = rows.shape[0]
    q = np.unique(np.linspace(0, n - 1, min(n, max_points)).round().astype(np.int64))
    if n >= TREE_MIN_ROWS and rows.shape[1] <= TREE_MAX_COLUMNS:
        nn = _nearest_outside_window_tree(rows, q, theiler)
        return _scale_from(nn, rows)
    # Queries in blocks, so memory is ~SCALE_BLOCK_BYTES whatever the length (a
    # (1000, n) float64 matrix and its Theiler mask cost 24 KB per row at once).
    block = max(1, min(q.size, SCALE_BLOCK_BYTES // (8 * max(n, 1))))
    nn = np.empty(q.size)
    for s0 in range(0, q.size, block):
        qb = q[s0 : s0 + block]
        d2 = pairwise_sq_dists(rows[qb], rows)
        for i, j in enumerate(qb):
            d2[i, max(0, j - theiler) : j + theiler + 1] = np.inf
        nn[s0 : s0 + block] = d2.min(axis=1)
    return _scale_from(nn, rows)


def _nearest_outside_window_tree(rows: np.ndarray, q: np.ndarray, theiler: int) -> np.ndarray:
    """Squared distance from each row ``q`` to its nearest row more than ``theiler`` steps away (kd-tree)."""
    from scipy.spatial import cKDTree

    n = rows.shape[0]
    tree = cKDTree(rows)
    nn = np.full(q.size, np.inf)
    todo = np.arange(q.size)
    k = min(n, 2 * theiler + 2)
    while todo.size:
        dd, ii = tree.query(rows[q[todo]], k=k)
        dd, ii = dd.reshape(todo.size, -1), ii.reshape(todo.size, -1)
        ok = (np.abs(ii - q[todo][:, None]) > theiler) & (ii < n)
        got = ok.any(axis=1)
        first = ok.argmax(axis=1)
        nn[todo[got]] = dd[got, first[got]] ** 2
        todo = todo[~got]
        if k >= n:
            break
        k = min(n, 2 * k)
    return nn


def _scale_from(nn: np.ndarray, rows: np.ndarray) -> float:
    nn = nn[np.isfinite(nn)]
    if nn.size == 0:
        return 1.0
    s = float(np.sqrt(np.median(nn)))
    if s <= 0:
        # The trajectory repeats exactly (a whole-sample period): its spacing is
        # 0, so any neighbour at a positive distance is far away relative to it.
        spread = float(np.sqrt(np.mean(np.var(rows, axis=0)) * rows.shape[1]))
        s = 1e-9 * spread if spread > 0 else 1.0
    return s


def _check_periods(periods: Iterable[float]) -> tuple[float, float]:
    try:
        lo, hi = (float(p) for p in periods)
    except (TypeError, ValueError):
        raise ParameterError(f"loop_periods: expected (shortest, longest) in samples, got {periods!r}") from None
    if not 0 < lo < hi:
        raise ParameterError(f"loop_periods: need 0 < shortest < longest, got {lo}, {hi}")
    return lo, hi


@register("kernel")
class KernelPredictor:
    """Chaotic phase-space model: delay embedding + Nadaraya-Watson regression.

    Parameters
    ----------
    neighbours : int
        N_n, neighbours used per prediction.
    bandwidth : float
        h, in units of the attractor spacing (see module docstring); paper 0.5.
    kernel : {"gaussian", "epanechnikov"}
    lags, dims : int or sequence of int, optional
        Fixed delay / dimension (one, or one per channel); estimated otherwise.
    max_lag, max_dim, dim_method, fnn_threshold :
        Passed to :func:`chaosynth.embedding.estimate_embedding`.
    univariate : bool
        Embed and predict every channel on its own (the paper's comparison).
    consistent : bool
        Keep delay coordinates consistent with known values (module docstring).
    pull : float
        In [0, 1]; 1 is the paper's update.
    auto : bool
        Choose ``neighbours`` and ``bandwidth`` by leave-one-out one-step error on
        the training rows (grid :data:`K_GRID` x :data:`H_GRID`).
    standardize : {"channel", "global", "none"}
        Scale channels before embedding: each to unit variance (mixed units,
        e.g. mocap), all by one common factor, or not at all.
    clip : float or None
        Predicted samples are kept within the training range widened by this
        fraction of it on each side (a guard against blow-up); None disables.
    max_span_fraction : float
        Cap of the embedding span as a fraction of the input length.
    theiler : int
        Window (in rows) excluded around a row when measuring the attractor
        spacing and in leave-one-out tuning.
    estimate : EmbeddingEstimate, optional
        Precomputed lags/dims (overrides estimation).
    branch : bool
        Keep to one branch of the future: each neighbour's proposal
        ``y_{k+1} + pull (z - y_k)`` is down-weighted by the kernel of its
        distance to the nearest neighbour's proposal (a bilateral weight), so
        neighbours whose futures split (a ramp's wrap, two ways a flame can
        flicker) are not averaged into a blend that neither would produce.
        When all proposals agree it changes nothing.
    local_linear : bool
        Beyond the paper: add a weighted ridge regression of the neighbours'
        successors on their offsets from the query (a local linear map fitted in
        the k-dimensional span of the neighbours, solved as a k x k system, so it
        costs little in thousands of dimensions).  Corrects the first-order bias
        of the plain weighted mean that makes a limit cycle's phase drift.
    ridge : float
        Ridge of the local linear fit, relative to the trace of the neighbours'
        weighted Gram matrix.
    no_stall : bool
        Forbid, at each step, the training rows from ``j - stall_window`` to
        ``j``, where ``j`` is the dominant neighbour of the previous step
        (:class:`chaosynth.predict.no_stall.NoStallGuard`).  On a
        trajectory that follows the training data the next dominant neighbour
        is ``j + 1`` and nothing changes; without the rule a state near the end
        of the training data keeps finding its own predecessor and freezes at a
        fixed point of the update (measured: the ocean clip's motion stopped).
        Multivariate mode only.
    stall_window : int
    stall_memory : int
        How many of the previous steps' dominant neighbours the no-stall rule
        remembers (1: only the last one).  With a long ``stall_window`` (to
        force long loops through the training data) a larger memory keeps a
        state that has just jumped back from flipping to the rows it left.
    loop : bool
        The loop rule (:func:`chaosynth.predict.no_stall.loop_settings`),
        applied in ``fit``: from the series' dominant period (searched within
        ``loop_periods``) and the number of training rows, set the no-stall
        window so that the state, at the end of the training data, jumps back
        as many whole periods as the rows hold, and its memory to the embedding
        span plus one (the fitted values are ``no_stall_``, ``stall_window_``,
        ``stall_memory_``; the period ``loop_period_``).  Nothing changes when
        less than one period fits or no period is found.
    loop_periods : (float, float)
        Shortest and longest period searched by the loop rule, in samples
        (default 0.3 to 3 s at 120 Hz).
    select : {"mi-fnn", "skill"}
        How lags and dimensions are chosen when neither they nor ``estimate``
        are given: mutual information and FNN/Cao, or held-out forecast skill
        of this same model near that choice
        (:func:`chaosynth.embedding.skill.select_by_skill`; the result is kept
        as ``selection_``).
    select_options : dict, optional
        Keyword options of ``select_by_skill`` (``tune_kh=True`` also chooses
        ``neighbours`` and ``bandwidth``; ``validation``, ``horizon``, ...).
    """

    name = "kernel"

    def __init__(
        self,
        *,
        neighbours: int = 8,
        bandwidth: float = 0.5,
        kernel: str = "gaussian",
        lags: int | Sequence[int] | None = None,
        dims: int | Sequence[int] | None = None,
        max_lag: int | None = None,
        max_dim: int = 10,
        dim_method: str = "fnn",
        fnn_threshold: float = 0.05,
        univariate: bool = False,
        consistent: bool = True,
        pull: float = 1.0,
        auto: bool = False,
        standardize: str = "channel",
        clip: float | None = 0.1,
        max_span_fraction: float = 0.34,
        theiler: int = 1,
        estimate: EmbeddingEstimate | None = None,
        branch: bool = True,
        local_linear: bool = False,
        ridge: float = 1e-3,
        no_stall: bool = True,
        stall_window: int = 2,
        stall_memory: int = 1,
        loop: bool = False,
        loop_periods: tuple[float, float] = LOOP_PERIODS,
        seed: int = 0,
        select: str = MODEL_SELECT,
        select_options: dict[str, Any] | None = None,
    ) -> None:
        self.neighbours = positive_int(neighbours, "neighbours")
        self.bandwidth = positive_float(bandwidth, "bandwidth")
        if kernel not in KERNELS:
            raise ParameterError(f"kernel: must be one of {KERNELS}, got {kernel!r}")
        if standardize not in STANDARDIZE:
            raise ParameterError(f"standardize: must be one of {STANDARDIZE}, got {standardize!r}")
        pull = float(pull)
        if not 0.0 <= pull <= 1.0:
            raise ParameterError(f"pull: must be in [0, 1], got {pull}")
        self.kernel = kernel
        self.lags, self.dims = lags, dims
        self.max_lag, self.max_dim = max_lag, int(max_dim)
        if dim_method not in DIM_METHODS:
            raise ParameterError(f"dim_method: must be one of {DIM_METHODS}, got {dim_method!r}")
        self.dim_method, self.fnn_threshold = dim_method, float(fnn_threshold)
        self.univariate = check_bool(univariate, "univariate")
        self.consistent = check_bool(consistent, "consistent")
        self.pull = pull
        self.auto = check_bool(auto, "auto")
        self.standardize = standardize
        self.clip = None if clip is None else float(clip)
        self.max_span_fraction = float(max_span_fraction)
        self.theiler = int(theiler)
        self.estimate = estimate
        self.branch = check_bool(branch, "branch")
        self.local_linear = check_bool(local_linear, "local_linear")
        self.ridge = float(ridge)
        self.no_stall = check_bool(no_stall, "no_stall")
        self.stall_window = int(stall_window)
        if self.stall_window < 0:
            raise ParameterError(f"stall_window: must be >= 0, got {self.stall_window}")
        self.stall_memory = positive_int(stall_memory, "stall_memory")
        self.loop = check_bool(loop, "loop")
        self.loop_periods = _check_periods(loop_periods)
        self.seed = check_seed(seed)  # the kernel model is deterministic; kept so every predictor takes it
        if select not in SELECT_METHODS:
            raise ParameterError(f"select: must be one of {SELECT_METHODS}, got {select!r}")
        self.select = select
        self.select_options = dict(select_options or {})

    def model_options(self) -> dict[str, Any]:
        """The settings of the model itself (what skill selection fits for each candidate)."""
        names = (
            "neighbours",
            "bandwidth",
            "kernel",
            "univariate",
            "consistent",
            "pull",
            "auto",
            "standardize",
            "clip",
            "max_span_fraction",
            "theiler",
            "branch",
            "local_linear",
            "ridge",
            "no_stall",
            "stall_window",
            "stall_memory",
            "loop",
            "loop_periods",
            "seed",
        )
        return {k: getattr(self, k) for k in names}

    # ------------------------------------------------------------------ fit
    def fit(self, x: ArrayLike) -> KernelPredictor:
        """Estimate the embedding of ``x [shape=(T, C)]`` and store its attractor."""
        x = as_series(x, "x", min_length=8)
        t, c = x.shape
        self.n_frames_, self.n_channels_ = t, c
        self.x_ = x
        est = self.estimate
        self.selection_: SkillSelection | None = None
        self.cap_: CapReport | None = None
        self.loop_period_: float | None = None
        self.trajectory_: np.ndarray | None = None
        self.no_stall_, self.stall_window_, self.stall_memory_ = self.no_stall, self.stall_window, self.stall_memory
        k_fit, h_fit = self.neighbours, self.bandwidth
        if est is None and self.select == "skill":
            if self.lags is not None or self.dims is not None:
                raise ParameterError("select='skill' chooses the lags and dimensions: do not also give lags or dims")
            from chaosynth.embedding.skill import select_by_skill

            sel = select_by_skill(
                x,
                max_lag=self.max_lag,
                max_dim=self.max_dim,
                dim_method=self.dim_method,
                fnn_threshold=self.fnn_threshold,
                model_options=self.model_options(),
                **self.select_options,
            )
            self.selection_ = sel
            est = sel.estimate
            k_fit, h_fit = sel.neighbours, sel.bandwidth
        if est is None:
            est = estimate_embedding(
                x,
                lags=self.lags,
                dims=self.dims,
                max_lag=self.max_lag,
                max_dim=self.max_dim,
                dim_method=self.dim_method,
                fnn_threshold=self.fnn_threshold,
                keep_curves=False,
            )
        elif est.lags.shape != (c,):
            raise ParameterError(f"estimate: has {est.lags.size} channels, x has shape {x.shape}")
        self.estimate_ = est
        active = ~est.constant
        if not active.any():
            # Nothing moves: every forecast is the constant frame.
            self.active_ = active
            self.layout_: DelayLayout | None = None
            return self
        self.active_ = active
        xa = x[:, active]
        self.mean_ = xa.mean(axis=0)
        if self.standardize == "channel":
            sd = xa.std(axis=0)
            self.sd_ = np.where(sd > 0, sd, 1.0)
        elif self.standardize == "global":
            self.sd_ = np.full(xa.shape[1], max(float(xa.std()), 1e-12))
        else:
            self.sd_ = np.ones(xa.shape[1])
        z = (xa - self.mean_) / self.sd_
        self.z_ = z
        lo, hi = z.min(axis=0), z.max(axis=0)
        if self.clip is not None:
            pad = self.clip * (hi - lo)
            self.lo_, self.hi_ = lo - pad, hi + pad
        layout = DelayLayout(est.lags[active], est.dims[active])
        min_rows = min(t - 2, max(k_fit + 3, 6))
        layout, self.cap_ = cap_layout(layout, t, min_rows=min_rows, max_span_fraction=self.max_span_fraction)
        if layout.n_rows(t) < 3:
            raise ParameterError(f"x: {t} time steps leave fewer than 3 embedding rows; give a longer input")
        self.layout_ = layout
        rows = embed(z, layout)
        self.rows_ = rows
        self.cand_ = rows[:-1]
        self.succ_ = rows[1:]
        self.centre_: np.ndarray = self.cand_.mean(axis=0)
        cc = self.cand_ - self.centre_
        self.cand_c_ = cc
        if self.univariate:
            self.block_starts_ = layout.block_starts
            self.cand_norm_ = np.add.reduceat(cc * cc, self.block_starts_, axis=1)
            self.scale_: np.ndarray = np.array(
                [
                    attractor_scale(self.cand_[:, s : s + d], theiler=self.theiler)
                    for s, d in zip(layout.block_starts, layout.dims)
                ]
            )
        else:
            self.cand_norm_ = np.einsum("ij,ij->i", cc, cc)
            self.scale_ = np.array(attractor_scale(self.cand_, theiler=self.theiler))  # shape (): one for all
        self.neighbours_ = min(k_fit, self.cand_.shape[0])
        self.bandwidth_ = h_fit
        if self.auto:
            self.neighbours_, self.bandwidth_, self.loo_table_ = self._tune(layout)
        if self.loop:
            self._apply_loop_rule(layout)
        return self

    def _apply_loop_rule(self, layout: DelayLayout) -> None:
        """Set the fitted no-stall settings by the loop rule (:mod:`chaosynth.predict.no_stall`)."""
        period = dominant_period(self.x_, self.loop_periods)
        self.loop_period_ = period
        rule = loop_settings(period, self.cand_.shape[0], self.neighbours_, layout.span)
        if rule is not None:
            self.no_stall_ = True
            self.stall_window_, self.stall_memory_ = rule

    def summary(self) -> ModelSummary:
        """What the fitted model chose (:class:`~chaosynth.predict.base.ModelSummary`).

        ``layout``, ``attractor_rows``, ``neighbours`` and ``bandwidth`` are None
        when no channel moves (every forecast is the constant frame).

        Raises
        ------
        ParameterError
            Before :meth:`fit`.
        """
        require_fitted(self, "x_")
        embedded = self.layout_ is not None
        return ModelSummary(
            method=self.name,
            estimate=self.estimate_,
            active=self.active_,
            layout=self.layout_,
            cap=self.cap_,
            attractor_rows=int(self.cand_.shape[0]) if embedded else None,
            neighbours=int(self.neighbours_) if embedded else None,
            bandwidth=float(self.bandwidth_) if embedded else None,
            selection=self.selection_,
            no_stall=bool(self.no_stall_),
            stall_window=int(self.stall_window_),
            stall_memory=int(self.stall_memory_),
            loop_period=self.loop_period_,
        )

    def attractor(self) -> tuple[np.ndarray, np.ndarray | None]:
        """The attractor's delay rows and the states of the last forecast, for plotting it.

        Both are in the model's own coordinates: the active channels
        standardised (``standardize``) and delay-embedded (``summary().layout``).

        Returns
        -------
        rows : np.ndarray [shape=(R, P)]
            The training series' delay rows, in time order (the last is the
            state of the last training frame).
        trajectory : np.ndarray [shape=(steps, P)] or None
            The states visited by the last :meth:`forecast` or
            :meth:`forecast_from` (row ``i`` is the state after step ``i``);
            None before any forecast, or after one of 0 steps.

        Raises
        ------
        ParameterError
            Before :meth:`fit`, or when no channel moves (the model has no
            attractor; ``summary().layout`` is None).
        """
        require_fitted(self, "x_")
        if self.layout_ is None:
            raise ParameterError(f"{self.name}: no channel moves, so the model has no attractor")
        return self.rows_, self.trajectory_

    def _tune(self, layout: DelayLayout) -> tuple[int, float, dict[tuple[int, float], float]]:
        """Leave-one-out one-step error over the K x H grid (multivariate distances)."""
        cand, succ = self.cand_, self.succ_
        n = cand.shape[0]
        newest = layout.newest_columns
        d2 = pairwise_sq_dists(cand)
        w_loo = max(self.theiler, 1)
        idx = np.arange(n)
        d2[np.abs(idx[:, None] - idx[None, :]) <= w_loo] = np.inf
        kmax = min(max(K_GRID), n - 2 * w_loo - 1)
        if kmax < 1:
            return self.neighbours_, self.bandwidth_, {}
        nb, nd2 = smallest_k(d2, kmax)
        ok = np.isfinite(nd2).all(axis=1)
        nb, nd2 = nb[ok], nd2[ok]
        q = idx[ok]
        target = succ[q][:, newest]
        zq = cand[q][:, newest]
        y1 = succ[:, newest][nb]  # (m, kmax, C)
        y0 = cand[:, newest][nb]
        table: dict[tuple[int, float], float] = {}
        best = (np.inf, self.neighbours_, self.bandwidth_)
        for k in K_GRID:
            if k > kmax:
                break
            for h in H_GRID:
                w = kernel_weights(nd2[:, :k], (h * self.scale_) ** 2, self.kernel)
                pred = np.einsum("mk,mkc->mc", w, y1[:, :k] + self.pull * (zq[:, None, :] - y0[:, :k]))
                err = float(np.mean((pred - target) ** 2))
                table[(k, h)] = err
                if err < best[0] - 1e-12:
                    best = (err, k, h)
        return best[1], best[2], table

    # ------------------------------------------------------------- forecast
    def _neighbours(self, z: np.ndarray, banned: slice | np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Indices (k,) or (k, C) and squared distances of the nearest candidates.

        ``banned`` (the no-stall guard's forbidden rows, a slice or a boolean
        mask over the candidates) is excluded in multivariate mode.
        """
        zc = z - self.centre_
        if self.univariate:
            diff = self.cand_c_ - zc
            d2 = np.add.reduceat(diff * diff, self.block_starts_, axis=1)  # (R, C)
            k = self.neighbours_
            part = (
                np.argpartition(d2, k - 1, axis=0)[:k]
                if k < d2.shape[0]
                else np.broadcast_to(np.arange(d2.shape[0])[:, None], d2.shape).copy()
            )
            vals = np.take_along_axis(d2, part, axis=0)
            return part, vals
        d2 = self.cand_norm_ + zc @ zc - 2.0 * (self.cand_c_ @ zc)
        np.maximum(d2, 0.0, out=d2)
        if banned is not None:
            d2[banned] = np.inf
        idx, vals = smallest_k(d2[None, :], self.neighbours_)
        return idx[0], vals[0]

    def _weights(self, d2: np.ndarray) -> np.ndarray:
        if self.univariate:
            return kernel_weights(d2.T, (self.bandwidth_ * self.scale_) ** 2, self.kernel).T  # (k, C)
        return kernel_weights(d2, (self.bandwidth_ * self.scale_) ** 2, self.kernel)

    def _local_linear(
        self, z: np.ndarray, idx: np.ndarray, w: np.ndarray, prop: np.ndarray, mean_prop: np.ndarray
    ) -> np.ndarray:
        """Correction ``J (z - ybar)`` of a weighted local linear fit (dual form)."""
        y0 = self.cand_[idx]
        ybar = w @ y0
        a = np.sqrt(w)[:, None] * (y0 - ybar)  # (k, P)
        r = np.sqrt(w)[:, None] * (prop - mean_prop)  # residual proposals
        g = a @ a.T
        lam = self.ridge * max(np.trace(g), 1e-300)
        coef = np.linalg.solve(g + lam * np.eye(g.shape[0]), a @ (z - ybar))
        correction: np.ndarray = r.T @ coef
        return correction

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Iterate the model ``steps`` times from frame ``start`` of the training series.

        Returns
        -------
        np.ndarray [shape=(steps, C)]
            Row 0 predicts frame ``start + 1``; units of the training series.
        """
        require_fitted(self, "x_")
        steps = check_steps(steps)
        start = check_start(start, self.n_frames_)
        return self._run(self.x_[: start + 1], steps, "start")

    def forecast_from(self, history: ArrayLike, steps: int) -> np.ndarray:
        """Iterate the model from the last state of an arbitrary ``history``.

        Parameters
        ----------
        history : np.ndarray [shape=(n, C)]
            At least ``span + 1`` samples in the training units (e.g. the true
            past of a held-out point).
        steps : int

        Returns
        -------
        np.ndarray [shape=(steps, C)]
        """
        require_fitted(self, "x_")
        steps = check_steps(steps)
        history = as_series(history, "history", min_length=1)
        if history.shape[1] != self.n_channels_:
            raise ParameterError(f"history: expected {self.n_channels_} channels, got shape {history.shape}")
        return self._run(history, steps, "history")

    def _run(self, past: np.ndarray, steps: int, what: str) -> np.ndarray:
        n0, c = past.shape
        out = np.empty((steps, c))
        out[:] = past[-1]
        self.trajectory_ = None
        if self.layout_ is None or steps == 0:
            return out
        layout = self.layout_
        s = layout.span
        if n0 <= s:
            if what == "start":
                raise ParameterError(
                    f"start: frame {n0 - 1} precedes the first full embedding state (frame {s}); choose start >= {s}"
                )
            raise ParameterError(f"history: needs at least {s + 1} samples for this embedding, got {n0}")
        newest = layout.newest_columns
        cols, chans = layout.column_offset, layout.column_channel
        hist = np.empty((n0 + steps, layout.n_channels))
        hist[:n0] = (past[:, self.active_] - self.mean_) / self.sd_
        z = hist[n0 - 1 + cols, chans]
        traj = np.empty((steps, layout.width))
        ar = np.arange(layout.width)
        n_cand = self.cand_.shape[0]
        stall = (
            self.no_stall_
            and not self.univariate
            and NoStallGuard.applies(n_cand, self.stall_window_, self.neighbours_)
        )
        guard = NoStallGuard(n_cand, self.stall_window_, self.stall_memory_, self.neighbours_) if stall else None
        banned: slice | np.ndarray | None = None
        for i in range(steps):
            idx, d2 = self._neighbours(z, banned)
            if not np.isfinite(d2).all():  # fewer admissible rows than neighbours
                keep = np.isfinite(d2)
                idx, d2 = idx[keep], d2[keep]
            w = self._weights(d2)
            if self.univariate:
                ic = idx[:, chans]  # (k, width): each column uses its channel's neighbours
                prop = self.succ_[ic, ar] + self.pull * (z[None, :] - self.cand_[ic, ar])
                full = np.sum(w[:, chans] * prop, axis=0)
            else:
                prop = self.succ_[idx] + self.pull * (z[None, :] - self.cand_[idx])
                if self.branch and prop.shape[0] > 1:
                    dp = prop - prop[np.argmax(w)]
                    pd2 = np.einsum("ij,ij->i", dp, dp)
                    w = w * kernel_weights(pd2, (self.bandwidth_ * self.scale_) ** 2, self.kernel)
                    w = w / w.sum()
                full = w @ prop
                if self.local_linear and prop.shape[0] > 1:
                    full = full + self._local_linear(z, idx, w, prop, full)
            if guard is not None:
                banned = guard.step(int(idx[np.argmax(w)]))
            new = full[newest]
            if self.clip is not None:
                np.clip(new, self.lo_, self.hi_, out=new)
            tnew = n0 + i
            hist[tnew] = new
            if self.consistent:
                z = hist[tnew + cols, chans]
            else:
                full[newest] = new
                z = full
            traj[i] = z
        self.trajectory_ = traj
        out[:, self.active_] = hist[n0:] * self.sd_ + self.mean_
        return out
