"""The ``evaluate --report DIR`` folder: report.html, PNG plots and side-by-side clips.

Everything is linked relatively, so ``report.html`` opens from the file system
with no server; the folder is written atomically (a failure leaves no partial
report and an existing one untouched).

Contents
--------
``report.html``
    The summary table (best held-out and in-sample figures in bold), the
    column notes, the pictures and the clips.
``summary.json``
    The same figures as ``evaluate --json``.
``heldout_errors.png``, ``heldout_frames.png``, ``long_stats.png``, ...
    Error curves over the forecast horizon, contact sheets, long-run
    statistics (titled axes with units, legends).
``long_contact_sheet.png``
    Videos: per method the last source frame, the first 3 synthesized frames
    and the frames at 1.5x and 3x the input length
    (:mod:`chaosynth.contact_sheet`).
``heldout.mp4`` / ``heldout.gif``, ``long.mp4`` / ``long.gif``
    Each method's output side by side with the source (videos: the frames;
    motion capture: stick figures); a tile's label strip turns orange while it
    shows synthesized frames.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path

import numpy as np

from chaosynth.io.atomic import atomic_path
from chaosynth.jsonsafe import jsonable
from chaosynth.plots import _plt

__all__ = ["write_report", "tile_clips"]

MAX_GIF_FRAMES = 150
LABEL_H = 18
SYNTH_COLOUR = (255, 200, 120)
SOURCE_COLOUR = (235, 235, 235)


# --------------------------------------------------------------------------- clips


def _to_rgb(frames: np.ndarray) -> np.ndarray:
    f = np.asarray(frames)
    if f.ndim == 3:
        f = f[..., None]
    if f.shape[-1] == 1:
        f = np.repeat(f, 3, axis=-1)
    return f


def _resize(frames: np.ndarray, target: int) -> np.ndarray:
    """Frames scaled so the longer side is about ``target`` px (integer upscaling for small ones)."""
    import cv2

    t, h, w, _ = frames.shape
    side = max(h, w)
    if side < target:
        f = max(1, target // side)
        return np.repeat(np.repeat(frames, f, axis=1), f, axis=2) if f > 1 else frames
    if side > target:
        s = target / side
        size = (max(1, round(w * s)), max(1, round(h * s)))
        return np.stack([cv2.resize(fr, size, interpolation=cv2.INTER_AREA) for fr in frames])
    return frames


def tile_clips(clips: list[tuple[str, np.ndarray, np.ndarray | None]], *, target: int = 144,
               max_columns: int = 5) -> np.ndarray:
    """Compose labelled clips side by side (a grid of at most ``max_columns``).

    Parameters
    ----------
    clips : list of (label, frames [shape=(T, H, W[, C])] uint8, synthesized [shape=(T,)] bool or None)
        All of the same length T and frame size.  Where ``synthesized`` is true
        the tile's label strip is orange, else light grey.
    target : int
        Longer side of a tile in pixels.

    Returns
    -------
    np.ndarray [shape=(T, H', W', 3)] uint8
    """
    import cv2

    n = len(clips)
    t = len(clips[0][1])
    tiles = [_resize(_to_rgb(fr), target) for _, fr, _ in clips]
    th, tw = tiles[0].shape[1:3]
    cols = min(n, max_columns)
    rows = math.ceil(n / cols)
    cell_h, cell_w = th + LABEL_H, tw
    out = np.full((t, rows * cell_h, cols * cell_w + (cols - 1) * 2, 3), 255, np.uint8)
    for k, ((label, _, synth), tile) in enumerate(zip(clips, tiles)):
        r, c = divmod(k, cols)
        y0, x0 = r * cell_h, c * (cell_w + 2)
        for i in range(t):
            colour = SYNTH_COLOUR if synth is not None and synth[i] else SOURCE_COLOUR
            out[i, y0 : y0 + LABEL_H, x0 : x0 + cell_w] = colour
            cv2.putText(out[i], label[:24], (x0 + 3, y0 + LABEL_H - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.4,
                        (0, 0, 0), 1, cv2.LINE_AA)
            out[i, y0 + LABEL_H : y0 + cell_h, x0 : x0 + cell_w] = tile[i]
    return out


def _write_clip(folder: Path, stem: str, frames: np.ndarray, fps: float) -> dict:
    """``stem.mp4`` (all frames) and ``stem.gif`` (at most MAX_GIF_FRAMES, subsampled)."""
    from chaosynth.io.video import VideoWriter, write_video

    with VideoWriter(folder / f"{stem}.mp4", fps, frames.shape[1:], preset="veryfast") as w:
        for f in frames:
            w.write(f)
    step = max(1, math.ceil(len(frames) / MAX_GIF_FRAMES))
    write_video(folder / f"{stem}.gif", frames[::step], fps / step)
    return {"mp4": f"{stem}.mp4", "gif": f"{stem}.gif", "gif_step": step}


# --------------------------------------------------------------------------- plots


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
    axes[0].set(title="Held-out error per frame", xlabel="frames after the last training frame",
                ylabel="MSE (grey levels², 0-255 scale)")
    axes[1].set(title="Held-out PSNR per frame (capped at 60 dB)", xlabel="frames after the last training frame",
                ylabel="PSNR (dB)")
    axes[2].set(title="Held-out SSIM per frame", xlabel="frames after the last training frame", ylabel="SSIM (1 = identical)")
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
    axes[0].set(title="Long synthesis: mean intensity of each frame (dashed: end of the source)",
                xlabel="frame", ylabel="mean grey level (0-255)")
    for name, entry in summary["long"].items():
        if entry and entry.get("std_ratios"):
            r = entry["std_ratios"]
            axes[1].plot(np.arange(1, len(r) + 1), r, marker="o", label=name)
    axes[1].axhspan(0.7, 1.3, color="tab:green", alpha=0.1, label="acceptance band 0.7-1.3")
    axes[1].axhline(1.0, color="k", lw=0.8)
    w = next((e.get("window") for e in summary["long"].values() if e), None)
    axes[1].set(title="Temporal std of each synthesized window / the source's",
                xlabel=f"window of {w} synthesized frames" if w else "window", ylabel="std ratio (1 = as lively as the source)")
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


def _video_clips(folder: Path, ev) -> dict:
    out = {}
    n = len(ev.heldout_truth)
    t = len(ev.source)
    if ev.heldout:
        clips = [("truth", ev.heldout_truth, np.zeros(n, bool))]
        clips += [(name, fr, np.ones(n, bool)) for name, fr in ev.heldout.items()]
        out["heldout"] = _write_clip(folder, "heldout", tile_clips(clips), ev.fps)
    if ev.long:
        n_long = t + len(next(iter(ev.long.values())))
        src = ev.source[np.arange(n_long) % t]
        flags = np.arange(n_long) >= t
        clips = [("source (looped)", src, np.zeros(n_long, bool))]
        clips += [(name, np.concatenate([ev.source, new]), flags) for name, new in ev.long.items()]
        out["long"] = _write_clip(folder, "long", tile_clips(clips), ev.fps)
    return out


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
    axes[0].set(title="Held-out joint-angle error", xlabel="seconds after the last training frame",
                ylabel="mean |angle error| (degrees)")
    axes[1].set(title="Held-out joint-position error (root-relative)", xlabel="seconds after the last training frame",
                ylabel="mean joint distance (cm)")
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
        ax.set(title=f"Long synthesis: joint angle {names[ch]} (dashed: end of the source)", xlabel="time (s)",
               ylabel="angle (degrees)")
        ax.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", fontsize=8, title="method")
    return _save(fig, folder / "long_channels.png")


def _mocap_clips(folder: Path, ev, render_fps: float = 30.0) -> dict:
    from chaosynth.mocap.render import render_stick_figure

    step = max(1, int(round(ev.fps / render_fps)))
    rate = ev.fps / step

    def figure(values):
        return render_stick_figure(ev.skeleton, values[::step], size=(176, 132), trail=15)

    out = {}
    n = len(ev.heldout_truth)
    t = len(ev.source)
    if ev.heldout:
        m = len(range(0, n, step))
        clips = [("truth", figure(ev.heldout_truth), np.zeros(m, bool))]
        clips += [(name, figure(v), np.ones(m, bool)) for name, v in ev.heldout.items()]
        out["heldout"] = _write_clip(folder, "heldout", tile_clips(clips, target=176, max_columns=4), rate)
    if ev.long:
        n_long = t + len(next(iter(ev.long.values())))
        src = ev.source[np.arange(n_long) % t]
        flags = (np.arange(n_long) >= t)[::step]
        clips = [("source (looped)", figure(src), np.zeros(len(flags), bool))]
        clips += [(name, figure(np.concatenate([ev.source, v])), flags) for name, v in ev.long.items()]
        out["long"] = _write_clip(folder, "long", tile_clips(clips, target=176, max_columns=4), rate)
    return out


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
            ax.set(title=f"Held-out continuation of {names[j]}", xlabel="steps after the last training sample",
                   ylabel=f"{names[j]} (input units)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, ncol=4)
        pics.append(("Held-out continuation", _save(fig, folder / "heldout.png")))
    if ev.curves:
        fig, ax = plt.subplots(figsize=(10, 4))
        for name, cur in ev.curves.items():
            ax.semilogy(np.arange(1, n + 1), np.maximum(cur["nrmse"], 1e-6), lw=0.9, label=name)
        ax.axhline(0.5, color="k", ls=":", lw=0.8, label="valid-time threshold 0.5")
        ax.set(title="Held-out error per step", xlabel="steps after the last training sample",
               ylabel="NRMSE (RMSE / truth std, log scale)")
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
        ax.set(title=f"Long synthesis of {names[0]} (dashed: end of the source)", xlabel="step",
               ylabel=f"{names[0]} (input units)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=5)
        pics.append(("Long synthesis", _save(fig, folder / "long.png")))
    return pics


# --------------------------------------------------------------------------- html


_BETTER = {"MSE": min, "ang": min, "pos": min, "NRMSE": min, "PSNR": max, "SSIM": max, "valid": max}


def _best_cells(cols, rows) -> set[tuple[int, int]]:
    """(row, col) of the best held-out and in-sample value per column."""
    best = set()
    for j, (group, header) in enumerate(cols):
        if group not in ("held-out", "in-sample"):
            continue
        rule = _BETTER.get(header.split("@")[0])
        if rule is None:
            continue
        vals = []
        for i, r in enumerate(rows):
            try:
                v = float(r[j])
            except ValueError:
                continue
            if math.isfinite(v):
                vals.append((v, i))
        if vals:
            target = rule(v for v, _ in vals)
            best.update((i, j) for v, i in vals if v == target)
    return best


def _table_html(summary: dict) -> str:
    from chaosynth.evaluate import table

    cols, rows = table(summary)
    best = _best_cells(cols, rows)
    head1, i = [], 0
    while i < len(cols):
        g = cols[i][0]
        j = i
        while j < len(cols) and cols[j][0] == g:
            j += 1
        head1.append(f'<th colspan="{j - i}" class="group">{html.escape(g)}</th>')
        i = j
    head2 = "".join(f"<th>{html.escape(h)}</th>" for _, h in cols)
    body = []
    for r, row in enumerate(rows):
        cells = []
        for c, v in enumerate(row):
            txt = html.escape(v)
            cells.append(f"<td><b>{txt}</b></td>" if (r, c) in best else f"<td>{txt}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f'<table><thead><tr>{"".join(head1)}</tr><tr>{head2}</tr></thead>'
            f'<tbody>{"".join(body)}</tbody></table>')  # fmt: skip


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:2em;max-width:1400px;color:#222}
table{border-collapse:collapse;font-size:13px;margin:1em 0}
th,td{border:1px solid #ccc;padding:3px 7px;text-align:right}
td:first-child,th:first-child{text-align:left}
th.group{background:#eef}
tbody tr:nth-child(even){background:#f7f7f7}
figure{margin:1.5em 0}
figcaption{font-size:13px;color:#555}
img{max-width:100%}
code{background:#f3f3f3;padding:1px 4px}
.notes li{font-size:13px;margin:.3em 0}
"""


def _page(title: str, summary: dict, pictures: list[tuple[str, str]], clips: dict) -> str:
    from chaosynth.evaluate import COLUMN_NOTES

    kind = summary["kind"]
    esc = html.escape
    facts = [f"input <code>{esc(str(summary.get('input', title)))}</code> ({kind})",
             f"{summary['frames']} frames; held-out: trained on the first {summary['train_frames']} "
             f"(fraction {summary['train_fraction']:g}), {summary['test_frames']} predicted",
             f"long synthesis: {summary['long_frames']} frames",
             f"in-sample: synthesized from frame {summary['in_sample_start']}, {summary['in_sample_frames']} frames "
             "compared with the source"]
    if summary.get("size"):
        h, w, c = summary["size"]
        facts.insert(1, f"evaluated frames {w}x{h}, {c} channel(s)")
    for p in summary.get("preprocessing") or []:
        facts.append(f"preprocessing: {esc(p)}")
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>chaosynth evaluate: {esc(title)}</title>",
             f"<style>{_CSS}</style></head><body>",
             f"<h1>chaosynth evaluate: {esc(title)}</h1>",
             "<ul>" + "".join(f"<li>{f}</li>" for f in facts) + "</ul>",
             "<h2>Summary</h2>", _table_html(summary),
             "<p>Bold: best held-out / in-sample value in its column.  In-sample figures reward copying: "
             "a copy of the input scores 0.</p>",
             '<ul class="notes">' + "".join(f"<li>{esc(n)}</li>" for n in COLUMN_NOTES[kind]) + "</ul>"]
    errors = summary.get("errors") or {}
    if errors:
        parts.append("<h3>Failures</h3><ul>" + "".join(
            f"<li>{esc(m)} {esc(s)}: {esc(msg)}</li>" for m, d in errors.items() for s, msg in d.items()) + "</ul>")
    if pictures:
        parts.append("<h2>Pictures</h2>")
        for caption, name in pictures:
            parts.append(f'<figure><a href="{esc(name)}"><img src="{esc(name)}" alt="{esc(caption)}"></a>'
                         f"<figcaption>{esc(caption)}</figcaption></figure>")
    what = {"heldout": "Held-out continuation: the true frames (first tile) and each method",
            "long": "Long synthesis: the source looped (first tile) and each method's output, source first "
                    "(orange label: synthesized frames)"}
    if clips:
        parts.append("<h2>Clips</h2>")
        for key, c in clips.items():
            note = f" (GIF: every {c['gif_step']}th frame)" if c["gif_step"] > 1 else ""
            parts.append(f'<figure><img src="{c["gif"]}" alt="{esc(what[key])}">'
                         f'<figcaption>{esc(what[key])}{note}. Full clip: <a href="{c["mp4"]}">{c["mp4"]}</a>'
                         f"</figcaption></figure>")
    parts.append('<p>All figures: <a href="summary.json">summary.json</a>.</p></body></html>')
    return "\n".join(parts)


def write_report(directory, ev, summary: dict, *, title: str) -> Path:
    """Write the report folder for an :class:`~chaosynth.evaluate.Evaluation`.

    Parameters
    ----------
    directory : path
        The folder to create (replaced atomically if it exists; callers check
        ``--force``).
    ev : Evaluation
        Built with ``keep_outputs=True``.
    summary : dict
        The JSON summary printed by ``evaluate --json``.
    title : str

    Returns
    -------
    Path
        ``directory / "report.html"``.
    """
    with atomic_path(directory, directory=True) as tmp:
        pictures: list[tuple[str, str]] = []
        clips: dict = {}
        if ev.kind == "video":
            for caption, fn in (("Held-out error per frame", lambda: _video_heldout_plot(tmp, ev)),
                                ("Held-out frames at horizons 1, 5, 10, 25 and the last", lambda: _video_contact_sheet(tmp, ev)),
                                ("Long synthesis statistics", lambda: _video_long_plot(tmp, ev, summary)),
                                ("Long synthesis contact sheet: the last source frame, the first 3 synthesized "
                                 "frames and the frames at 1.5x and 3x the input length",
                                 lambda: _video_long_sheet(tmp, ev))):  # fmt: skip
                name = fn()
                if name:
                    pictures.append((caption, name))
            clips = _video_clips(tmp, ev)
        elif ev.kind == "mocap":
            for caption, fn in (("Held-out error over time", lambda: _mocap_heldout_plot(tmp, ev)),
                                ("Long synthesis: the three most active joint angles", lambda: _mocap_channels_plot(tmp, ev))):  # fmt: skip
                name = fn()
                if name:
                    pictures.append((caption, name))
            clips = _mocap_clips(tmp, ev)
        else:
            pictures = _series_plots(tmp, ev)
        (tmp / "summary.json").write_text(json.dumps(jsonable(summary), allow_nan=False, default=str), encoding="utf-8")
        (tmp / "report.html").write_text(_page(title, summary, pictures, clips), encoding="utf-8")
    return Path(directory) / "report.html"


