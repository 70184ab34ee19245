"""Linear baselines: the thin PCA shared by the linear models, and PCA + AR.

The PCA works on ``x [shape=(T, C)]`` with C possibly huge (a flattened video
frame, 12288 or 101376 channels) and T small (60-250).  It never forms a C x C
matrix: the principal directions come from the T x T Gram matrix of the centred
data, so memory stays O(T * C).

:class:`PCAARPredictor` (``"pca-ar"``) is the PCA + autoregression baseline
(Liu et al.): every principal-component score follows its own AR(p) process,
fitted by least squares (or Yule-Walker) and driven by seeded Gaussian noise with
the residual variance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.predict.base import Baseline, check_start, check_steps, register
from chaosynth.validation import as_series, check_bool, check_seed, positive_int, require_fitted  # noqa: F401 (re-exported)

__all__ = ["PCABasis", "pca_basis", "PCAARPredictor"]

# Relative eigenvalue floor of the Gram matrix, times T: eigenvalues of G = Xc Xc^T
# below ``w_max * T * eps * 100`` are rounding noise (a singular value ratio of
# roughly 1e-6 for T ~ 100); those directions are dropped.
_GRAM_RTOL = 100.0 * np.finfo(np.float64).eps


@dataclass(frozen=True)
class PCABasis:
    """A thin principal-component basis of a series.

    Attributes
    ----------
    mean : ndarray [shape=(C,)]
        Per-channel mean of the training series.
    components : ndarray [shape=(n, C)]
        Orthonormal principal directions (rows), by decreasing variance.
    states : ndarray [shape=(T, n)]
        Scores of every training frame: ``x - mean ~= states @ components``.
    singular_values : ndarray [shape=(n,)]
        Singular values of the centred series for the kept directions.
    """

    mean: np.ndarray
    components: np.ndarray
    states: np.ndarray
    singular_values: np.ndarray

    @property
    def n_components(self) -> int:
        """Number of principal components ``k``."""
        return int(self.components.shape[0])

    def reconstruct(self, states: np.ndarray) -> np.ndarray:
        """Map scores ``[shape=(k, n)]`` back to frames ``[shape=(k, C)]``."""
        frames: np.ndarray = states @ self.components + self.mean
        return frames


def pca_basis(x: np.ndarray, n_components: int) -> PCABasis:
    """Thin PCA of ``x [shape=(T, C)]`` through the smaller of its Gram and covariance matrices.

    Parameters
    ----------
    x : ndarray [shape=(T, C)]
        Validated float64 series (see :func:`chaosynth.validation.as_series`).
    n_components : int
        Requested number of directions; capped at ``T - 1`` and at the numerical
        rank of the centred series (so it can come out smaller, even 0 for a
        constant series).

    Returns
    -------
    PCABasis
        ``states [shape=(T, n)]`` equals ``U S`` and ``components [shape=(n, C)]``
        equals ``V^T`` of the thin SVD ``x - mean = U S V^T``, truncated to ``n``.

    Notes
    -----
    Memory is O(T * C) (the centred copy and the ``(n, C)`` directions) plus the
    smaller of the ``(T, T)`` Gram and the ``(C, C)`` covariance matrices.
    """
    n_components = positive_int(n_components, "n_components")
    t, c = x.shape
    mean = x.mean(axis=0)
    xc = x - mean
    if c < t:
        # Few channels, long series (a scalar series, a mocap body): the C x C
        # covariance is the small matrix; eigen-decompose it instead.
        w, v = np.linalg.eigh(xc.T @ xc)
        w, v = w[::-1], v[:, ::-1]
    else:
        w, u = np.linalg.eigh(xc @ xc.T)
        w, u = w[::-1], u[:, ::-1]
    w_max = float(w[0]) if w.size else 0.0
    rank = int(np.sum(w > w_max * max(t, c, 1) * _GRAM_RTOL)) if w_max > 0 else 0
    n = min(n_components, t - 1, rank)
    s = np.sqrt(w[:n])
    if c < t:
        components = v[:, :n].T.copy()
        states = xc @ v[:, :n]
    else:
        u = u[:, :n]
        components = (u.T @ xc) / s[:, None] if n else np.zeros((0, c))
        states = u * s
    return PCABasis(mean=mean, components=components, states=states, singular_values=s)


def _ar_least_squares(s: np.ndarray, order: int) -> tuple[np.ndarray, float]:
    """AR(p) coefficients ``a`` of ``s[t] = sum_k a[k] s[t-1-k] + e[t]`` by least squares."""
    t = s.shape[0]
    lags = np.column_stack([s[order - 1 - k : t - 1 - k] for k in range(order)])
    target = s[order:]
    a, *_ = np.linalg.lstsq(lags, target, rcond=None)
    resid = target - lags @ a
    return a, float(np.mean(resid**2))


def _ar_yule_walker(s: np.ndarray, order: int) -> tuple[np.ndarray, float]:
    """AR(p) coefficients from the biased sample autocovariances (Yule-Walker)."""
    t = s.shape[0]
    sc = s - s.mean()
    r = np.array([sc[: t - k] @ sc[k:] / t for k in range(order + 1)])
    if r[0] <= 0:
        return np.zeros(order), 0.0
    from scipy.linalg import solve_toeplitz  # lazy: scipy.linalg is 0.2 s of CLI start-up

    a = solve_toeplitz(r[:order], r[1:])
    return a, float(max(r[0] - a @ r[1:], 0.0))


@register("pca-ar")
class PCAARPredictor(Baseline):
    """PCA + independent AR(p) per principal component (Liu et al.).

    Each frame is ``mean + sum_i s_i[t] * v_i``; every score ``s_i`` follows
    ``s_i[t] = sum_k a_ik s_i[t-1-k] + sigma_i e_i[t]`` with ``e ~ N(0, 1)``.

    Parameters
    ----------
    n_components : int, default 20
        Principal components kept (capped at ``T - 1`` and the rank of the data).
    order : int, default 2
        AR order p of every component; the clip needs ``T >= 2 p + 1`` frames.
    seed : int, default 0
        Seed of the driving noise; each :meth:`forecast` call starts a fresh
        ``np.random.default_rng(seed)``, so equal calls give equal results.
    noise : bool, default True
        Drive the AR recursions with Gaussian noise of the residual variance;
        ``False`` gives the deterministic (mean) recursion.
    method : {"ls", "yule-walker"}, default "ls"
        Estimator of the AR coefficients.

    Attributes (after fit)
    ----------------------
    basis : PCABasis
    coefficients : ndarray [shape=(n, order)]
        ``coefficients[i, k]`` multiplies ``s_i[t-1-k]``.
    noise_std : ndarray [shape=(n,)]
        Residual standard deviation of every component's AR fit.
    """

    name = "pca-ar"

    def __init__(
        self, n_components: int = 20, order: int = 2, seed: int = 0, noise: bool = True, method: str = "ls"
    ) -> None:
        self.n_components = positive_int(n_components, "n_components")
        self.order = positive_int(order, "order")
        self.seed = check_seed(seed)
        self.noise = check_bool(noise, "noise")
        if method not in ("ls", "yule-walker"):
            raise ParameterError(f"method: expected 'ls' or 'yule-walker', got {method!r}")
        self.method = method
        self.basis: PCABasis | None = None
        self.coefficients: np.ndarray | None = None
        self.noise_std: np.ndarray | None = None

    def fit(self, x: ArrayLike) -> PCAARPredictor:
        """Fit the PCA and the per-component AR models on ``x [shape=(T, C)]``."""
        x = as_series(x, "x", min_length=2)
        if x.shape[0] < 2 * self.order + 1:
            raise ParameterError(
                f"x: order {self.order} needs at least {2 * self.order + 1} time steps, got shape {x.shape}"
            )
        basis = pca_basis(x, self.n_components)
        est = _ar_least_squares if self.method == "ls" else _ar_yule_walker
        coef = np.zeros((basis.n_components, self.order))
        var = np.zeros(basis.n_components)
        for i in range(basis.n_components):
            coef[i], var[i] = est(basis.states[:, i], self.order)
        self.basis, self.coefficients, self.noise_std = basis, coef, np.sqrt(var)
        return self

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Run the AR recursions from frame ``start``; returns ``[shape=(steps, C)]``.

        The history before frame 0 (needed when ``start < order - 1``) is taken
        as the component means, i.e. zero scores.
        """
        require_fitted(self, "basis")
        assert self.basis is not None and self.noise_std is not None  # for mypy: fitted
        basis = self.basis
        steps = check_steps(steps)
        start = check_start(start, basis.states.shape[0])
        coef = np.asarray(self.coefficients)
        n, p = coef.shape
        # hist[k] = scores at frame start - k
        hist = np.zeros((p, n))
        for k in range(p):
            if start - k >= 0:
                hist[k] = basis.states[start - k]
        rng = np.random.default_rng(self.seed)
        out = np.empty((steps, n))
        for t in range(steps):
            new = np.einsum("ik,ki->i", coef, hist)
            if self.noise:
                new = new + self.noise_std * rng.standard_normal(n)
            out[t] = new
            hist = np.roll(hist, 1, axis=0)
            hist[0] = new
        return basis.reconstruct(out)
