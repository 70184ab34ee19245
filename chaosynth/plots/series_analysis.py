"""The picture of ``chaosynth analyze SERIES --plot``: MI and dimension curves, a 3-D delay projection.

Every figure has titled axes with units and a legend, so it reads without the code.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from chaosynth.plots.backend import _plt, _save

if TYPE_CHECKING:
    from chaosynth.embedding.estimate import EmbeddingEstimate

__all__ = ["delay_points", "plot_series_analysis"]


def delay_points(x1: np.ndarray, lag: int, n: int = 3) -> np.ndarray:
    """``(x_t, x_{t+lag}, x_{t+2 lag})`` points of one series, [shape=(T - 2 lag, 3)]."""
    m = x1.size - (n - 1) * lag
    return np.stack([x1[k * lag : k * lag + m] for k in range(n)], axis=1)


def plot_series_analysis(
    path: str | os.PathLike[str],
    x: np.ndarray,
    est: EmbeddingEstimate,
    *,
    names: list[str],
    max_channels: int = 6,
    trajectory: np.ndarray | None = None,
) -> None:
    """MI curves, dimension curves and a 3-D delay projection of the first channel.

    Parameters
    ----------
    x : np.ndarray [shape=(T, C)]
    est : EmbeddingEstimate
        With curves (``keep_curves=True``).
    trajectory : np.ndarray [shape=(n, 3)], optional
        A predicted trajectory in the same delay coordinates, drawn on the attractor.
    """
    plt = _plt()
    fig = plt.figure(figsize=(15, 4.6))
    ax1 = fig.add_subplot(1, 3, 1)
    ax2 = fig.add_subplot(1, 3, 2)
    ax3 = fig.add_subplot(1, 3, 3, projection="3d")
    show = [i for i in range(x.shape[1]) if not est.constant[i]][:max_channels]
    for i in show:
        if est.mi is not None:
            (line,) = ax1.plot(np.arange(est.mi.shape[1]), est.mi[i], label=f"{names[i]} (lag {est.lags[i]})")
            ax1.plot([est.lags[i]], [est.mi[i, est.lags[i]]], "o", color=line.get_color())
        if est.dim_curve is not None:
            d = np.arange(1, est.dim_curve.shape[1] + 1)
            ax2.plot(d, est.dim_curve[i], marker=".", label=f"{names[i]} (dim {est.dims[i]})")
    ax1.set(title="Time-delayed mutual information", xlabel="lag (samples)", ylabel="mutual information (nats)")
    if est.dim_method == "fnn":
        ax2.set(
            title="False nearest neighbours (Kennel)",
            xlabel="embedding dimension d",
            ylabel="fraction of false neighbours",
        )
    else:
        ax2.set(title="Cao's E1(d)", xlabel="embedding dimension d", ylabel="E1(d)")
    for ax in (ax1, ax2):
        if ax.lines:
            ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    if show:
        i = show[0]
        pts = delay_points(x[:, i], int(est.lags[i]))
        ax3.plot(pts[:, 0], pts[:, 1], pts[:, 2], lw=0.6, color="tab:blue", label="attractor (training)")
        if trajectory is not None:
            ax3.plot(
                trajectory[:, 0],
                trajectory[:, 1],
                trajectory[:, 2],
                lw=1.2,
                color="tab:red",
                label="predicted trajectory",
            )
        lag = int(est.lags[i])
        ax3.set(
            title=f"Delay projection of {names[i]}",
            xlabel=f"{names[i]}(t)",
            ylabel=f"{names[i]}(t+{lag})",
            zlabel=f"{names[i]}(t+{2 * lag})",
        )
        ax3.legend(fontsize=8)
    _save(fig, path)
