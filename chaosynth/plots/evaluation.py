"""The figures of the ``evaluate --report`` folder (:mod:`chaosynth.report`).

Held-out error curves, held-out contact sheets and long-run statistics for
videos, motion capture and series; each function writes one PNG into the
report's (temporary) folder and returns its file name, or None when the
evaluation has nothing to draw.  Titled axes with units, legends.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from chaosynth.plots.backend import _plt


def _save(fig, path: Path) -> str:
    fig.savefig(path, format="png", dpi=100, bbox_inches="tight")
    _plt().close(fig)
    return path.name


def _horizon_lines(ax, n: int, scale: float = 1.0) -> None:
    for h in (1, 5, 10, 25):
        if h <= n:
            ax.axvline(h * scale, color="0.8", lw=0.8, ls=":", zorder=0)


def _video_heldout_plot(folder: Path, ev) -> str | None:
    if not ev.curves:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    n = len(ev.heldout_truth)
    x = np.arange(1, n + 1)
    for name, cur in ev.curves.items():
        axes[0].plot(x, cur["mse"], label=name)
        axes[1].plot(x, np.minimum(cur["psnr"], 60.0), label=name)
        axes[2].plot(x, cur["ssim"], label=name)
    axes[0].set(
        title="Held-out error per frame",
        xlabel="frames after the last training frame",
        ylabel="MSE (grey levels², 0-255 scale)",
    )
    axes[1].set(
        title="Held-out PSNR per frame (capped at 60 dB)",
        xlabel="frames after the last training frame",
        ylabel="PSNR (dB)",
    )
    axes[2].set(
        title="Held-out SSIM per frame", xlabel="frames after the last training frame", ylabel="SSIM (1 = identical)"
    )
    for ax in axes:
        _horizon_lines(ax, n)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return _save(fig, folder / "heldout_errors.png")


def _video_contact_sheet(folder: Path, ev) -> str | None:
    if not ev.heldout:
        return None
    plt = _plt()
    n = len(ev.heldout_truth)
    hs = [h for h in (1, 5, 10, 25) if h <= n] + ([n] if n not in (1, 5, 10, 25) else [])
    rows = [("truth", ev.heldout_truth)] + list(ev.heldout.items())
    fig, axes = plt.subplots(len(rows), len(hs), figsize=(1.6 * len(hs) + 1, 1.6 * len(rows) + 0.6), squeeze=False)
    grey = ev.heldout_truth.shape[-1] == 1
    for r, (name, frames) in enumerate(rows):
        for c, h in enumerate(hs):
            ax = axes[r, c]
            img = frames[h - 1]
            ax.imshow(img[..., 0] if grey else img, cmap="gray" if grey else None, vmin=0, vmax=255)
            ax.set_xticks([])
            ax.set_yticks([])
            if r == 0:
                ax.set_title(f"+{h} frame{'s' if h > 1 else ''}", fontsize=9)
            if c == 0:
                ax.set_ylabel(name, fontsize=9)
    fig.suptitle("Held-out continuation: true frames (top) and each method, by frames after the training end")
    return _save(fig, folder / "heldout_frames.png")


def _video_long_plot(folder: Path, ev, summary: dict) -> str | None:
    if not ev.long:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(14, 4.2))
    t = len(ev.source)
    src_means = ev.source.reshape(t, -1).mean(axis=1)
    for name, new in ev.long.items():
        m = np.concatenate([src_means, new.reshape(len(new), -1).mean(axis=1)])
        axes[0].plot(np.arange(len(m)), m, lw=0.9, label=name)
    axes[0].plot(np.arange(t), src_means, color="k", lw=1.4, label="source")
    axes[0].axvline(t - 0.5, color="k", ls="--", lw=0.8)
    axes[0].set(
        title="Long synthesis: mean intensity of each frame (dashed: end of the source)",
        xlabel="frame",
        ylabel="mean grey level (0-255)",
    )
    for name, entry in summary["long"].items():
        if entry and entry.get("std_ratios"):
            r = entry["std_ratios"]
            axes[1].plot(np.arange(1, len(r) + 1), r, marker="o", label=name)
    axes[1].axhspan(0.7, 1.3, color="tab:green", alpha=0.1, label="acceptance band 0.7-1.3")
    axes[1].axhline(1.0, color="k", lw=0.8)
    w = next((e.get("window") for e in summary["long"].values() if e), None)
    axes[1].set(
        title="Temporal std of each synthesized window / the source's",
        xlabel=f"window of {w} synthesized frames" if w else "window",
        ylabel="std ratio (1 = as lively as the source)",
    )
    from matplotlib.ticker import MaxNLocator

    axes[1].xaxis.set_major_locator(MaxNLocator(integer=True))
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return _save(fig, folder / "long_stats.png")


def _video_long_sheet(folder: Path, ev) -> str | None:
    if not ev.long:
        return None
    from chaosynth.contact_sheet import write_contact_sheet

    write_contact_sheet(folder / "long_contact_sheet.png", ev.source, ev.long)
    return "long_contact_sheet.png"


def _mocap_heldout_plot(folder: Path, ev) -> str | None:
    if not ev.curves:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.2))
    n = len(ev.heldout_truth)
    x = np.arange(1, n + 1) / ev.fps
    for name, cur in ev.curves.items():
        axes[0].plot(x, cur["angle_deg"], label=name)
        axes[1].plot(x, cur["position_cm"], label=name)
    axes[0].set(
        title="Held-out joint-angle error",
        xlabel="seconds after the last training frame",
        ylabel="mean |angle error| (degrees)",
    )
    axes[1].set(
        title="Held-out joint-position error (root-relative)",
        xlabel="seconds after the last training frame",
        ylabel="mean joint distance (cm)",
    )
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return _save(fig, folder / "heldout_errors.png")


def _mocap_channels_plot(folder: Path, ev) -> str | None:
    if not ev.long:
        return None
    plt = _plt()
    sk = ev.skeleton
    names = sk.channel_names()
    ang = sk.angle_channels().copy()
    ang[: len(sk.root_order)] = False
    idx = np.flatnonzero(ang)
    sd = ev.source[:, idx].std(axis=0)
    pick = idx[np.argsort(-sd)[:3]]
    t = len(ev.source)
    fig, axes = plt.subplots(len(pick), 1, figsize=(13, 2.9 * len(pick)), squeeze=False, layout="constrained")
    for ax, ch in zip(axes[:, 0], pick):
        for name, new in ev.long.items():
            y = np.concatenate([ev.source[:, ch], new[:, ch]])
            ax.plot(np.arange(len(y)) / ev.fps, y, lw=0.9, label=name)
        ax.plot(np.arange(t) / ev.fps, ev.source[:, ch], color="k", lw=1.4, label="source")
        ax.axvline((t - 0.5) / ev.fps, color="k", ls="--", lw=0.8)
        ax.set(
            title=f"Long synthesis: joint angle {names[ch]} (dashed: end of the source)",
            xlabel="time (s)",
            ylabel="angle (degrees)",
        )
        ax.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", fontsize=8, title="method")
    return _save(fig, folder / "long_channels.png")


def _series_plots(folder: Path, ev) -> list[tuple[str, str]]:
    plt = _plt()
    pics = []
    t = len(ev.source)
    n = len(ev.heldout_truth)
    names = ev.names or [f"x{j}" for j in range(ev.source.shape[1])]
    chans = list(range(min(3, ev.source.shape[1])))
    if ev.heldout:
        fig, axes = plt.subplots(len(chans), 1, figsize=(13, 2.8 * len(chans)), squeeze=False, layout="constrained")
        for ax, j in zip(axes[:, 0], chans):
            ax.plot(np.arange(1, n + 1), ev.heldout_truth[:, j], color="k", lw=1.6, label="truth")
            for name, pred in ev.heldout.items():
                ax.plot(np.arange(1, n + 1), pred[:, j], lw=0.9, label=name)
            ax.set(
                title=f"Held-out continuation of {names[j]}",
                xlabel="steps after the last training sample",
                ylabel=f"{names[j]} (input units)",
            )
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, ncol=4)
        pics.append(("Held-out continuation", _save(fig, folder / "heldout.png")))
    if ev.curves:
        fig, ax = plt.subplots(figsize=(10, 4))
        for name, cur in ev.curves.items():
            ax.semilogy(np.arange(1, n + 1), np.maximum(cur["nrmse"], 1e-6), lw=0.9, label=name)
        ax.axhline(0.5, color="k", ls=":", lw=0.8, label="valid-time threshold 0.5")
        ax.set(
            title="Held-out error per step",
            xlabel="steps after the last training sample",
            ylabel="NRMSE (RMSE / truth std, log scale)",
        )
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        pics.append(("Held-out error per step", _save(fig, folder / "heldout_errors.png")))
    if ev.long:
        fig, ax = plt.subplots(figsize=(13, 3.6))
        for name, new in ev.long.items():
            y = np.concatenate([ev.source[:, 0], new[:, 0]])
            ax.plot(np.arange(len(y)), y, lw=0.7, label=name)
        ax.plot(np.arange(t), ev.source[:, 0], color="k", lw=1.0, label="source")
        ax.axvline(t - 0.5, color="k", ls="--", lw=0.8)
        ax.set(
            title=f"Long synthesis of {names[0]} (dashed: end of the source)",
            xlabel="step",
            ylabel=f"{names[0]} (input units)",
        )
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=5)
        pics.append(("Long synthesis", _save(fig, folder / "long.png")))
    return pics
