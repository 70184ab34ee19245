"""Dynamic textures as a linear dynamical system (Doretto et al. 2003).

The clip ``x [shape=(T, C)]`` is mean-centred and reduced by a thin PCA
(:func:`chaosynth.predict.linear.pca_basis`, through the T x T Gram matrix, so
memory stays O(T * C)): ``x[t] - mean ~= C_obs^T s[t]`` with states
``s [shape=(T, n)]`` (``X = S V^T`` in the paper's column convention).  The state
transition is the least-squares ``A = X_2 X_1^+`` on consecutive states, and the
residual covariance ``Q = (X_2 - A X_1)(X_2 - A X_1)^T / (T - 1)`` gives the input
matrix ``B`` with ``B B^T = Q`` (from the eigen-decomposition of Q, which unlike
a Cholesky factor also exists for a singular Q).  Synthesis is

    s[t+1] = A s[t] + B v[t],   v[t] ~ N(0, I) (seeded),   y[t] = C_obs^T s[t] + mean,

or without the ``B v`` term when ``noise=False``.  Observation noise is not
synthesised.

Registered names
----------------
``"lds"``            :class:`LDSPredictor` (noise on, A as estimated)
``"lds-stable"``     :class:`StableLDSPredictor`: eigenvalues of A with modulus
                     above ``max_radius`` (0.999) are pulled back to it
``"lds-noisefree"``  :class:`NoiseFreeLDSPredictor`: ``noise=False``
``"lds-det"``        :class:`DeterministicLDSPredictor`: alias of "lds-noisefree"
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.predict.base import Baseline, check_start, check_steps, register
from chaosynth.predict.linear import PCABasis, pca_basis
from chaosynth.validation import as_series, check_bool, check_seed, positive_int, require_fitted, unit_interval

__all__ = [
    "LDSPredictor",
    "StableLDSPredictor",
    "NoiseFreeLDSPredictor",
    "DeterministicLDSPredictor",
    "clip_spectral_radius",
]


def clip_spectral_radius(a: np.ndarray, max_radius: float = 0.999) -> np.ndarray:
    """Return a real copy of ``a [shape=(n, n)]`` whose eigenvalues have modulus <= ``max_radius``.

    Eigenvalues with ``|lambda| > max_radius`` are rescaled to modulus
    ``max_radius`` keeping their phase; the others and the invariant subspaces are
    kept.  Works on the real Schur form ``a = Z T Z^T``: each 1 x 1 or 2 x 2
    diagonal block of T (a real eigenvalue or a complex-conjugate pair of equal
    modulus) that is too large is scaled by ``max_radius / |lambda|``, which
    scales exactly its eigenvalues, so the result stays real and needs no
    (possibly ill-conditioned) eigenvector inverse.
    """
    a = np.asarray(a, dtype=np.float64)
    if a.size == 0:
        return a.copy()
    from scipy.linalg import schur  # lazy: scipy.linalg is 0.2 s of CLI start-up

    tm, z = schur(a, output="real")
    n = tm.shape[0]
    i = 0
    changed = False
    while i < n:
        size = 2 if i + 1 < n and tm[i + 1, i] != 0.0 else 1
        block = tm[i : i + size, i : i + size]
        radius = float(np.max(np.abs(np.linalg.eigvals(block))))
        if radius > max_radius:
            tm[i : i + size, i : i + size] = block * (max_radius / radius)
            changed = True
        i += size
    if not changed:
        return a.copy()
    clipped: np.ndarray = z @ tm @ z.T
    return clipped


@register("lds")
class LDSPredictor(Baseline):
    """Doretto et al. (2003) dynamic-texture linear dynamical system.

    Parameters
    ----------
    n_components : int, default 20
        State dimension n: principal components kept, capped at ``T - 1`` and at
        the numerical rank of the centred clip.
    noise : bool, default True
        Drive the state with ``B v``, ``v ~ N(0, I)``; ``False`` gives the
        noise-free recursion ``s[t+1] = A s[t]``.
    seed : int, default 0
        Each :meth:`forecast` call draws from a fresh ``np.random.default_rng(seed)``.
    stable : bool, default False
        Clip A's eigenvalues to ``max_radius`` (see :func:`clip_spectral_radius`);
        Q is then estimated from the residuals of the clipped A.
    max_radius : float, default 0.999
        Largest eigenvalue modulus kept when ``stable`` is set; in (0, 1].

    Attributes (after fit)
    ----------------------
    basis : PCABasis
        Mean, observation directions ``components [shape=(n, C)]`` and training
        states ``states [shape=(T, n)]``.
    A : ndarray [shape=(n, n)]
        State transition used for synthesis (clipped when ``stable``).
    A_unconstrained : ndarray [shape=(n, n)]
        The least-squares estimate before any clipping.
    eigenvalues : ndarray [shape=(n,)], complex
        Eigenvalues of ``A``, by decreasing modulus.
    Q : ndarray [shape=(n, n)]
        Residual (process-noise) covariance.
    B : ndarray [shape=(n, n)]
        Input matrix with ``B @ B.T == Q``.
    """

    name = "lds"

    def __init__(
        self, n_components: int = 20, noise: bool = True, seed: int = 0, stable: bool = False, max_radius: float = 0.999
    ) -> None:
        self.n_components = positive_int(n_components, "n_components")
        self.noise = check_bool(noise, "noise")
        self.seed = check_seed(seed)
        self.stable = check_bool(stable, "stable")
        self.max_radius = unit_interval(max_radius, "max_radius", "(0, 1]")
        self.basis: PCABasis | None = None
        self.A: np.ndarray | None = None
        self.A_unconstrained: np.ndarray | None = None
        self.eigenvalues: np.ndarray | None = None
        self.Q: np.ndarray | None = None
        self.B: np.ndarray | None = None

    def fit(self, x: ArrayLike) -> LDSPredictor:
        """Identify (mean, C_obs, A, Q, B) from ``x [shape=(T, C)]``, T >= 2."""
        x = as_series(x, "x", min_length=2)
        basis = pca_basis(x, self.n_components)
        s = basis.states
        s1, s2 = s[:-1], s[1:]
        n = basis.n_components
        if n:
            # s2 ~= s1 @ A^T  <=>  X_2 ~= A X_1 in column convention.
            at, *_ = np.linalg.lstsq(s1, s2, rcond=None)
            a_ls = at.T
        else:
            a_ls = np.zeros((0, 0))
        a = clip_spectral_radius(a_ls, self.max_radius) if self.stable else a_ls.copy()
        resid = s2 - s1 @ a.T
        q = resid.T @ resid / max(s.shape[0] - 1, 1)
        q = 0.5 * (q + q.T)
        w, u = np.linalg.eigh(q) if n else (np.zeros(0), np.zeros((0, 0)))
        b = u * np.sqrt(np.clip(w, 0.0, None))
        ev = np.linalg.eigvals(a) if n else np.zeros(0, dtype=complex)
        ev = ev[np.argsort(-np.abs(ev), kind="stable")]
        self.basis, self.A, self.A_unconstrained = basis, a, a_ls
        self.eigenvalues, self.Q, self.B = ev, q, b
        return self

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Synthesise ``steps`` frames after frame ``start``; returns ``[shape=(steps, C)]``.

        The recursion starts from the PCA state of frame ``start`` (default: the
        last frame), so row 0 is ``C_obs^T (A s[start] + B v[0]) + mean``.
        """
        require_fitted(self, "basis")
        assert self.basis is not None and self.A is not None and self.B is not None  # for mypy: fitted
        steps = check_steps(steps)
        start = check_start(start, self.basis.states.shape[0])
        n = self.basis.n_components
        state = self.basis.states[start].copy()
        rng = np.random.default_rng(self.seed)
        out = np.empty((steps, n))
        at, bt = self.A.T, self.B.T
        for t in range(steps):
            state = state @ at
            if self.noise and n:
                state = state + rng.standard_normal(n) @ bt
            out[t] = state
        return self.basis.reconstruct(out)


@register("lds-stable")
class StableLDSPredictor(LDSPredictor):
    """:class:`LDSPredictor` with ``stable=True``: no eigenvalue of A above ``max_radius``."""

    name = "lds-stable"

    def __init__(
        self, n_components: int = 20, noise: bool = True, seed: int = 0, stable: bool = True, max_radius: float = 0.999
    ) -> None:
        super().__init__(n_components=n_components, noise=noise, seed=seed, stable=stable, max_radius=max_radius)


@register("lds-noisefree")
class NoiseFreeLDSPredictor(LDSPredictor):
    """:class:`LDSPredictor` with ``noise=False``: ``s[t+1] = A s[t]``."""

    name = "lds-noisefree"

    def __init__(
        self,
        n_components: int = 20,
        noise: bool = False,
        seed: int = 0,
        stable: bool = False,
        max_radius: float = 0.999,
    ) -> None:
        super().__init__(n_components=n_components, noise=noise, seed=seed, stable=stable, max_radius=max_radius)


@register("lds-det")
class DeterministicLDSPredictor(NoiseFreeLDSPredictor):
    """Alias of :class:`NoiseFreeLDSPredictor` under the name ``"lds-det"``."""

    name = "lds-det"
