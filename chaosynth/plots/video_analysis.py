"""Diagnostic pictures of a video's phase-space analysis (``chaosynth analyze VIDEO --plot``).

One PNG, six panels, readable without the code (titled axes with units,
colour bars, legends):

* maps of the chosen delay tau and dimension d per pixel (paper section 2.1),
  with the chosen pixel and its patch marked;
* the histograms of both over all pixels;
* the mutual-information and false-nearest-neighbour curves of the chosen
  pixel with the chosen values marked (paper Fig. 3);
* a 3-D projection of one patch's attractor with a predicted trajectory on it
  (paper Fig. 4): the first three principal components of the patch's delay
  rows, and the kernel model's forecast projected on the same axes.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from chaosynth.plots.backend import _plt, _save

__all__ = ["AttractorView", "PixelCurves", "attractor_projection", "plot_video_analysis"]


@dataclass(frozen=True)
class PixelCurves:
    """Curves of one pixel (one entry per colour channel).

    Attributes
    ----------
    row, col : int
        Pixel position in the input frame.
    labels : list of str
        ``"grey"`` or ``"R"``, ``"G"``, ``"B"``.
    mi : list of np.ndarray
        Mutual information by lag (index = lag in frames).
    dim_curve : list of np.ndarray
        FNN fraction (or Cao's E1) by dimension, starting at d = 1.
    lags, dims : list of int
    constant : list of bool
    """

    row: int
    col: int
    labels: list
    mi: list
    dim_curve: list
    lags: list
    dims: list
    constant: list


@dataclass(frozen=True)
class AttractorView:
    """A patch's attractor and a forecast, projected on their first 3 principal components.

    Attributes
    ----------
    rows : np.ndarray [shape=(R, 3)]
        The training delay rows, projected.
    trajectory : np.ndarray [shape=(S, 3)]
        The forecast states, projected.
    start : np.ndarray [shape=(3,)]
        The state the forecast starts from.
    box : (y0, y1, x0, x1)
        Patch position in the frame.
    explained : np.ndarray [shape=(3,)]
        Share of the rows' variance on each component.
    width : int
        Dimension of the delay embedding.
    """

    rows: np.ndarray
    trajectory: np.ndarray
    start: np.ndarray
    box: tuple
    explained: np.ndarray
    width: int


def attractor_projection(
    rows: np.ndarray,
    trajectory: np.ndarray,
    start: np.ndarray,
    box: tuple[int, int, int, int],
    *,
    width: int | None = None,
) -> AttractorView:
    """Project delay rows and a forecast trajectory on the rows' first three principal components.

    Parameters
    ----------
    rows : np.ndarray [shape=(R, P)]
        Delay rows of the training series (the first of ``KernelPredictor.attractor()``).
    trajectory : np.ndarray [shape=(S, P)]
        Forecast states in the same coordinates (the second of ``KernelPredictor.attractor()``).
    start : np.ndarray [shape=(P,)]
        The state the forecast starts from.
    box : tuple
        Patch position, kept for the title.
    """
    rows = np.asarray(rows, dtype=np.float64)
    mean = rows.mean(axis=0)
    centred = rows - mean
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    k = min(3, vt.shape[0])
    comp = vt[:k]
    total = float((sv**2).sum())
    explained = (sv[:k] ** 2) / total if total > 0 else np.zeros(k)

    def proj(a):
        p = (np.asarray(a, dtype=np.float64) - mean) @ comp.T
        if k < 3:
            p = np.hstack([p, np.zeros((p.shape[0], 3 - k))])
        return p

    ex = np.zeros(3)
    ex[:k] = explained
    return AttractorView(
        proj(rows),
        proj(trajectory),
        proj(np.atleast_2d(start))[0],
        tuple(box),
        ex,
        int(width if width is not None else rows.shape[1]),
    )


def _map(ax, fig, data, const, frame_hw, title, label, marker=None, box=None):
    plt = _plt()
    h, w = frame_hw
    m = np.ma.masked_array(data.astype(float), mask=const)
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.75")
    vals = data[~const]
    lo, hi = (int(vals.min()), int(vals.max())) if vals.size else (0, 1)
    if lo == hi:
        hi = lo + 1
    im = ax.imshow(m, cmap=cmap, vmin=lo - 0.5, vmax=hi + 0.5, extent=(0, w, h, 0), interpolation="nearest")
    cb = fig.colorbar(im, ax=ax, shrink=0.85)
    cb.set_label(label)
    if hi - lo <= 12:
        cb.set_ticks(range(lo, hi + 1))
    if box is not None:
        y0, y1, x0, x1 = box
        ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="red", lw=1.2, label="attractor patch"))
    if marker is not None:
        ax.plot([marker[1] + 0.5], [marker[0] + 0.5], "x", color="red", ms=9, mew=2, label="chosen pixel")
    ax.set(title=title, xlabel="column (pixels)", ylabel="row (pixels)")
    if marker is not None or box is not None:
        ax.legend(fontsize=7, loc="lower right")


def plot_video_analysis(
    path: str | os.PathLike[str],
    *,
    lag_map: np.ndarray,
    dim_map: np.ndarray,
    constant_map: np.ndarray,
    frame_hw: tuple[int, int],
    lag_values: np.ndarray,
    dim_values: np.ndarray,
    pixel: PixelCurves,
    dim_method: str = "fnn",
    fnn_threshold: float = 0.05,
    attractor: AttractorView | None = None,
    title: str = "",
    subsample_note: str | None = None,
) -> None:
    """Write the six-panel analysis PNG.

    Parameters
    ----------
    lag_map, dim_map : np.ndarray [shape=(h, w)] int
        Per analysed pixel (colour clips: median over the channels).
    constant_map : np.ndarray [shape=(h, w)] bool
        Pixels with no variation (drawn grey).
    frame_hw : (int, int)
        Input frame size; the maps are stretched over it (pixel axes in input units).
    lag_values, dim_values : np.ndarray
        Every non-constant channel's lag and dimension (histograms).
    pixel : PixelCurves
    attractor : AttractorView, optional
        Without it the last panel says why.
    subsample_note : str, optional
        Shown under the title when the maps cover a subset of the pixels.
    """
    plt = _plt()
    fig = plt.figure(figsize=(19, 11), layout="constrained")
    ax_l = fig.add_subplot(2, 3, 1)
    ax_d = fig.add_subplot(2, 3, 2)
    ax_h = fig.add_subplot(2, 3, 3)
    ax_mi = fig.add_subplot(2, 3, 4)
    ax_fnn = fig.add_subplot(2, 3, 5)
    ax_3d = fig.add_subplot(2, 3, 6, projection="3d")
    marker = (pixel.row, pixel.col)
    box = attractor.box if attractor is not None else None
    _map(
        ax_l,
        fig,
        lag_map,
        constant_map,
        frame_hw,
        "Delay τ per pixel\n(first minimum of mutual information)",
        "τ (frames)",
        marker,
        box,
    )
    _map(
        ax_d,
        fig,
        dim_map,
        constant_map,
        frame_hw,
        f"Embedding dimension d per pixel\n({'false nearest neighbours' if dim_method == 'fnn' else 'Cao'})",
        "d (delay coordinates)",
        marker,
        box,
    )

    # histograms
    lv = np.asarray(lag_values, dtype=int)
    dv = np.asarray(dim_values, dtype=int)
    if lv.size:
        bins_l = np.arange(lv.min(), lv.max() + 2) - 0.5
        ax_h.hist(lv, bins=bins_l, alpha=0.6, label=f"τ (median {int(np.median(lv))})", color="tab:blue")
    if dv.size:
        bins_d = np.arange(dv.min(), dv.max() + 2) - 0.5
        ax_h.hist(dv, bins=bins_d, alpha=0.6, label=f"d (median {int(np.median(dv))})", color="tab:orange")
    ax_h.set(
        title="Distribution over pixel channels\n(constant ones left out)",
        xlabel="value (τ in frames, d in coordinates)",
        ylabel="number of pixel channels",
    )
    ax_h.grid(alpha=0.3)
    ax_h.legend(fontsize=8)

    # curves of the chosen pixel
    colours = {"R": "tab:red", "G": "tab:green", "B": "tab:blue", "grey": "k"}
    for lab, mi, dc, lag, dim, const in zip(pixel.labels, pixel.mi, pixel.dim_curve, pixel.lags, pixel.dims,
                                            pixel.constant):  # fmt: skip
        col = colours.get(lab, None)
        if const:
            continue
        if mi is not None:
            ax_mi.plot(np.arange(len(mi)), mi, color=col, label=f"{lab}: τ = {lag}")
            ax_mi.plot([lag], [mi[lag]], "o", color=col, ms=8)
        if dc is not None:
            ax_fnn.plot(np.arange(1, len(dc) + 1), dc, marker=".", color=col, label=f"{lab}: d = {dim}")
            if 1 <= dim <= len(dc):
                ax_fnn.plot([dim], [dc[dim - 1]], "o", color=col, ms=8)
    ax_mi.set(
        title=f"Mutual information of pixel\n(row {pixel.row}, col {pixel.col})",
        xlabel="lag (frames)",
        ylabel="mutual information (nats)",
    )
    if dim_method == "fnn":
        ax_fnn.axhline(fnn_threshold, color="0.5", ls=":", label=f"threshold {fnn_threshold:g}")
        ax_fnn.set(
            title=f"False nearest neighbours of pixel\n(row {pixel.row}, col {pixel.col})",
            xlabel="embedding dimension d",
            ylabel="fraction of false neighbours",
        )
    else:
        ax_fnn.set(
            title=f"Cao's E1(d) of pixel (row {pixel.row}, col {pixel.col})",
            xlabel="embedding dimension d",
            ylabel="E1(d)",
        )
    for ax in (ax_mi, ax_fnn):
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=8)

    if attractor is not None:
        r, tr = attractor.rows, attractor.trajectory
        ax_3d.plot(r[:, 0], r[:, 1], r[:, 2], lw=0.6, color="tab:blue", label="attractor (training delay rows)")
        ax_3d.scatter(r[:, 0], r[:, 1], r[:, 2], s=3, color="tab:blue")
        ax_3d.plot(
            tr[:, 0], tr[:, 1], tr[:, 2], lw=1.3, color="tab:red", label=f"predicted trajectory ({len(tr)} steps)"
        )
        ax_3d.scatter(*attractor.start, s=40, color="k", marker="o", label="start (state of the last frame)")
        ex = attractor.explained * 100
        ax_3d.set_xlabel(f"PC1 ({ex[0]:.0f}% var., grey levels)", fontsize=8)
        ax_3d.set_ylabel(f"PC2 ({ex[1]:.0f}%)", fontsize=8)
        ax_3d.set_zlabel(f"PC3 ({ex[2]:.0f}%)", fontsize=8)
        y0, y1, x0, x1 = attractor.box
        ax_3d.set_title(
            f"Attractor of patch rows {y0}-{y1 - 1}, cols {x0}-{x1 - 1}\n"
            f"({attractor.width}-D delay embedding, first 3 principal components)",
            fontsize=10,
        )
        ax_3d.legend(fontsize=7, loc="upper left")
    else:
        ax_3d.set_axis_off()
        ax_3d.text2D(0.1, 0.5, "no attractor: the patch could not be modelled", transform=ax_3d.transAxes)
    sup = title
    if subsample_note:
        sup = f"{title}\n{subsample_note}" if title else subsample_note
    if sup:
        fig.suptitle(sup, fontsize=12)
    _save(fig, path)
