"""Skill-based choice of the embedding: tau and d by out-of-sample forecast error.

Mutual information and false nearest neighbours choose the delay and the
dimension from geometry alone.  Empirical dynamic modelling instead chooses
them by how well the model forecasts data it was not fitted on.  Here the
last ``validation`` fraction of the training series is held out, the kernel
model is fitted on the rest for every candidate ``(tau, d)`` near the MI/FNN
choice, and each candidate is scored by its iterated forecasts from evenly
spaced origins in the held-out part (each from the true history up to its
origin).  The winner is refitted on the whole series by the caller.

Candidates.  Every channel's lag is scaled by one common factor from
:data:`LAG_FACTORS` (rounded, at least 1) and every dimension shifted by one
common offset from :data:`DIM_OFFSETS` (at least 1), so a multivariate series
costs no more than a scalar one.  Optionally the number of neighbours and the
bandwidth are then searched on :data:`K_CHOICES` x :data:`H_CHOICES`.

Score.  ``sqrt(mean((forecast - truth)^2 / sd_c^2))`` over the origins, the
horizons ``1..H`` and the active channels (``sd_c`` the channel's standard
deviation over the held-out part): a normalised RMS error, lower is better.
The default horizon is one embedding window of the MI/FNN choice,
``tau (d - 1)``, kept within [10, 50] steps: one-step errors on finely sampled
flows do not show the nonlinear skill (REFERENCES.md), long horizons measure
mostly chaos.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.embedding.estimate import EmbeddingEstimate, estimate_embedding
from chaosynth.errors import ParameterError
from chaosynth.validation import as_series

#: ``mi-fnn``: mutual information and false nearest neighbours; ``skill``: forecast skill.
SELECT_METHODS = ("mi-fnn", "skill")
#: Default of the kernel model itself (texture and mocap patches, library calls): MI/FNN.
MODEL_SELECT = "mi-fnn"
#: Default of ``chaosynth series`` and ``chaosynth analyze`` on a series: skill, with N_n and h
#: (lower NRMSE in 9 of 12 (series, horizon) cells of the series benchmarks, geometric mean of
#: the ratios 0.39; BENCHMARKS.md, "Skill-based selection"), at 1-6 s instead of 0.1 s.
SERIES_SELECT = "skill"
SERIES_TUNE_KH = True
LAG_FACTORS = (0.75, 0.875, 1.125, 1.25)
DIM_OFFSETS = (-1, 0, 1, 2)
K_CHOICES = (4, 8, 16)
#: Skill is scored on at most the last this many samples (the base MI/FNN estimate still sees
#: the whole series): every candidate refits the model, so a 10^6-sample series would cost
#: 27 fits of 800,000 rows (130 s in all, measured); 20,000 recent samples are plenty to rank them.
SKILL_MAX_SAMPLES = 20_000
H_CHOICES = (0.25, 0.5, 1.0, 2.0)


@dataclass(frozen=True)
class Candidate:
    """One scored setting."""

    lags: tuple[int, ...]
    dims: tuple[int, ...]
    neighbours: int
    bandwidth: float
    score: float


@dataclass(frozen=True)
class SkillSelection:
    """The MI/FNN choice, the skill choice, and the evidence.

    Attributes
    ----------
    base : EmbeddingEstimate
        Lags and dimensions from mutual information and FNN/Cao.
    estimate : EmbeddingEstimate
        The chosen lags and dimensions (rules ``"skill"`` where they differ from
        the base); pass it to the predictor as ``estimate=``.
    base_score, score : float
        Held-out normalised RMS error of the base and of the chosen setting.
    neighbours, bandwidth : int, float
        The chosen N_n and h (the model's own when ``tune_kh`` is off).
    horizon, n_origins, n_validation : int
    table : tuple of Candidate
        Every setting scored, in the order tried (the base first).
    """

    base: EmbeddingEstimate
    estimate: EmbeddingEstimate
    base_score: float
    score: float
    neighbours: int
    bandwidth: float
    horizon: int
    n_origins: int
    n_validation: int
    table: tuple[Candidate, ...] = field(default=(), repr=False)

    def summary(self) -> dict[str, Any]:
        """JSON-ready description: both choices and their scores."""
        return {
            "method": "skill",
            "horizon": self.horizon,
            "origins": self.n_origins,
            "validation_samples": self.n_validation,
            "mi_fnn": {"lags": self.base.lags.tolist(), "dims": self.base.dims.tolist(), "score": self.base_score},
            "skill": {
                "lags": self.estimate.lags.tolist(),
                "dims": self.estimate.dims.tolist(),
                "neighbours": self.neighbours,
                "bandwidth": self.bandwidth,
                "score": self.score,
            },
            "candidates": len(self.table),
        }


def enough_samples(n_samples: int, validation: float = 0.2) -> bool:
    """Whether a series of ``n_samples`` leaves a fitting part of >= 16 and a held-out part of >= 2 samples."""
    n_val = int(round(validation * n_samples))
    return n_val >= 2 and n_samples - n_val >= 16


def default_horizon(base: EmbeddingEstimate) -> int:
    """One embedding window of the base choice, ``max tau (d - 1)``, within [10, 50]."""
    active = ~base.constant
    if not active.any():
        return 10
    window = int((base.lags[active] * (base.dims[active] - 1)).max())
    return int(np.clip(window, 10, 50))


def _candidates(
    base: EmbeddingEstimate, lag_factors: Sequence[float], dim_offsets: Sequence[int], max_dim: int
) -> list[tuple[tuple[int, ...], tuple[int, ...]]]:
    active = ~base.constant
    seen: set[tuple[tuple[int, ...], tuple[int, ...]]] = set()
    out = []
    for f in (1.0, *lag_factors):
        lags = np.where(active, np.maximum(1, np.round(base.lags * f)).astype(np.int64), base.lags)
        for o in (0, *dim_offsets):
            dims = np.where(active, np.clip(base.dims + o, 1, max(max_dim, 1)), base.dims)
            key = (tuple(lags.tolist()), tuple(dims.tolist()))
            if key not in seen:
                seen.add(key)
                out.append(key)
    return out


class HistoryForecaster(Protocol):
    """What :func:`forecast_score` needs of a model (the kernel model has it)."""

    def forecast_from(self, history: np.ndarray, steps: int) -> np.ndarray:
        """Iterate the model ``steps`` frames on from the last state of ``history``."""
        ...


def forecast_score(
    model: HistoryForecaster, x: np.ndarray, origins: np.ndarray, horizon: int, sd: np.ndarray, active: np.ndarray
) -> float:
    """Normalised RMS error of iterated forecasts of ``horizon`` steps from each origin."""
    sq = np.zeros(horizon)
    for o in origins:
        f = model.forecast_from(x[:o], horizon)
        e = (f[:, active] - x[o : o + horizon][:, active]) / sd
        sq += np.sum(e * e, axis=1)
    return float(np.sqrt(np.sum(sq) / (len(origins) * horizon * int(active.sum()))))


def select_by_skill(
    x: ArrayLike,
    *,
    estimate: EmbeddingEstimate | None = None,
    validation: float = 0.2,
    horizon: int | None = None,
    n_origins: int = 40,
    lag_factors: Sequence[float] = LAG_FACTORS,
    dim_offsets: Sequence[int] = DIM_OFFSETS,
    tune_kh: bool = False,
    max_lag: int | None = None,
    max_dim: int = 10,
    dim_method: str = "fnn",
    fnn_threshold: float = 0.05,
    model_options: dict[str, Any] | None = None,
) -> SkillSelection:
    """Choose lags and dimensions (and optionally N_n, h) by held-out forecast error.

    Parameters
    ----------
    x : np.ndarray [shape=(T, C)]
        The training series.
    estimate : EmbeddingEstimate, optional
        The MI/FNN choice, if already computed (else estimated here on all of x).
    validation : float
        Fraction of x held out at its end, in (0, 0.5].
    horizon : int, optional
        Forecast steps scored from each origin; default :func:`default_horizon`.
    n_origins : int
        Evenly spaced origins in the held-out part.
    lag_factors, dim_offsets : sequences
        The search around the base choice (module docstring).
    tune_kh : bool
        Then also search N_n in :data:`K_CHOICES` and h in :data:`H_CHOICES`.
    max_lag, max_dim, dim_method, fnn_threshold :
        For the base estimate (as :func:`estimate_embedding`); ``max_dim`` also
        caps the dimensions tried.
    model_options : dict, optional
        Keyword options of :class:`chaosynth.predict.kernel.KernelPredictor`
        (everything but ``lags``, ``dims`` and ``estimate``).

    Returns
    -------
    SkillSelection

    Examples
    --------
    >>> import numpy as np
    >>> from chaosynth.embedding.skill import select_by_skill
    >>> t = np.arange(400)
    >>> x = (np.sin(2 * np.pi * t / 25) + 0.5 * np.sin(2 * np.pi * t / 9.3))[:, None]
    >>> sel = select_by_skill(x)
    >>> sel.base.lags.tolist(), sel.base.dims.tolist()  # mutual information + FNN
    ([3], [4])
    >>> sel.estimate.lags.tolist(), sel.estimate.dims.tolist()  # by held-out forecast error
    ([4], [5])
    >>> bool(sel.score < 0.8 * sel.base_score)
    True
    """
    from chaosynth.predict.kernel import KernelPredictor  # the predictor imports this package

    x = as_series(x, "x", min_length=8)
    t, c = x.shape
    validation = float(validation)
    if not 0.0 < validation <= 0.5:
        raise ParameterError(f"validation: must be in (0, 0.5], got {validation}")
    n_origins = int(n_origins)
    if n_origins < 1:
        raise ParameterError(f"n_origins: must be >= 1, got {n_origins}")
    opts = dict(model_options or {})
    for key in ("lags", "dims", "estimate"):
        opts.pop(key, None)
    base = (
        estimate
        if estimate is not None
        else estimate_embedding(
            x, max_lag=max_lag, max_dim=max_dim, dim_method=dim_method, fnn_threshold=fnn_threshold, keep_curves=False
        )
    )
    active = ~base.constant
    if t > SKILL_MAX_SAMPLES:
        x = x[-SKILL_MAX_SAMPLES:]
        t = SKILL_MAX_SAMPLES
    n_val = int(round(validation * t))
    t_fit = t - n_val
    h = default_horizon(base) if horizon is None else int(horizon)
    if h < 1:
        raise ParameterError(f"horizon: must be >= 1, got {horizon}")
    h = min(h, max(1, n_val // 2))
    if not enough_samples(t, validation) or not active.any():
        raise ParameterError(
            f"x: {t} samples are too few for skill selection (needs a fitting part of >= 16 samples and a "
            f"held-out part of >= 2; have {t_fit} and {n_val}); use the MI/FNN choice"
        )
    origins = np.unique(np.linspace(t_fit, t - h, min(n_origins, t - h - t_fit + 1)).round().astype(np.int64))
    sd = x[t_fit:, active].std(axis=0)
    sd = np.where(sd > 0, sd, 1.0)
    k0 = int(opts.get("neighbours", 8))
    h0 = float(opts.get("bandwidth", 0.5))
    fit_part = x[:t_fit]

    def score(lags: Sequence[int], dims: Sequence[int], k: int, bw: float) -> float:
        est = replace(base, lags=np.asarray(lags, dtype=np.int64), dims=np.asarray(dims, dtype=np.int64))
        try:
            model = KernelPredictor(**{**opts, "neighbours": k, "bandwidth": bw}, estimate=est).fit(fit_part)
        except ParameterError:  # the candidate's span does not fit the fitting part
            return np.inf
        return forecast_score(model, x, origins, h, sd, active)

    table = []
    for cand_lags, cand_dims in _candidates(base, lag_factors, dim_offsets, max_dim):
        table.append(Candidate(cand_lags, cand_dims, k0, h0, score(cand_lags, cand_dims, k0, h0)))
    base_score = table[0].score
    best = min(table, key=lambda cand: cand.score)  # first of equals: the base wins ties
    if tune_kh:
        for k in K_CHOICES:
            for bw in H_CHOICES:
                if (k, bw) != (k0, h0):
                    table.append(Candidate(best.lags, best.dims, k, bw, score(best.lags, best.dims, k, bw)))
        best = min(table, key=lambda cand: cand.score)
    lags = np.asarray(best.lags, dtype=np.int64)
    dims = np.asarray(best.dims, dtype=np.int64)
    lag_rules = np.where(lags != base.lags, "skill", base.lag_rules).astype(str)
    dim_rules = np.where(dims != base.dims, "skill", base.dim_rules).astype(str)
    chosen = replace(base, lags=lags, dims=dims, lag_rules=lag_rules, dim_rules=dim_rules)
    return SkillSelection(
        base=base,
        estimate=chosen,
        base_score=float(base_score),
        score=float(best.score),
        neighbours=int(best.neighbours),
        bandwidth=float(best.bandwidth),
        horizon=int(h),
        n_origins=int(origins.size),
        n_validation=int(n_val),
        table=tuple(table),
    )
