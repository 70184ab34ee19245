"""Exact nearest neighbours for few points in many dimensions.

For a few hundred phase-space points with thousands of coordinates (a 25x25 patch
embedded in d ~ 5 delays has ~3,000), a centred float64 matrix product
``|a|^2 + |b|^2 - 2 a.b`` beats kd-trees by an order of magnitude (REFERENCES.md:
24 ms against 488 ms for 500 x 3,000, k = 10).  Centring first keeps the
cancellation error small; float32 is not safe here (a true distance of 0.011 came
out as 2.83), so everything stays float64.
"""

from __future__ import annotations

import numpy as np


def pairwise_sq_dists(a: np.ndarray, b: np.ndarray | None = None) -> np.ndarray:
    """Squared Euclidean distances between the rows of ``a`` and ``b``.

    Parameters
    ----------
    a : np.ndarray [shape=(m, P)]
    b : np.ndarray [shape=(n, P)], optional
        Defaults to ``a`` (then the diagonal is exactly 0).

    Returns
    -------
    np.ndarray [shape=(m, n)]
        Non-negative squared distances.
    """
    same = b is None
    a = np.asarray(a, dtype=np.float64)
    b = a if same else np.asarray(b, dtype=np.float64)
    centre = b.mean(axis=0)
    ac = a - centre
    bc = ac if same else b - centre
    an = np.einsum("ij,ij->i", ac, ac)
    bn = an if same else np.einsum("ij,ij->i", bc, bc)
    d2: np.ndarray = an[:, None] + bn[None, :] - 2.0 * (ac @ bc.T)
    np.maximum(d2, 0.0, out=d2)
    if same:
        np.fill_diagonal(d2, 0.0)
    return d2


def smallest_k(d2: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices and values of the ``k`` smallest entries of each row, sorted.

    Ties are broken by index so that results are deterministic.

    Parameters
    ----------
    d2 : np.ndarray [shape=(m, n)]
    k : int
        ``1 <= k <= n``.

    Returns
    -------
    idx : np.ndarray [shape=(m, k)] of int
    vals : np.ndarray [shape=(m, k)]
    """
    n = d2.shape[1]
    k = min(int(k), n)
    if k < n:
        part = np.argpartition(d2, k - 1, axis=1)[:, :k]
    else:
        part = np.broadcast_to(np.arange(n), d2.shape).copy()
    vals = np.take_along_axis(d2, part, axis=1)
    order = np.lexsort((part, vals), axis=1)
    idx = np.take_along_axis(part, order, axis=1)
    return idx, np.take_along_axis(vals, order, axis=1)


def knn(queries: np.ndarray, data: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Exact ``k`` nearest rows of ``data`` for each row of ``queries``.

    Returns
    -------
    idx : np.ndarray [shape=(m, k)]
    dist : np.ndarray [shape=(m, k)]
        Euclidean distances, ascending.
    """
    idx, d2 = smallest_k(pairwise_sq_dists(queries, data), k)
    return idx, np.sqrt(d2)
