"""Side-by-side clips of the ``evaluate --report`` folder.

Each method's output tiled beside the source (videos: the frames; motion
capture: stick figures), written as ``STEM.mp4`` (all frames) and ``STEM.gif``
(at most :data:`MAX_GIF_FRAMES`, subsampled); a tile's label strip turns orange
while it shows synthesized frames.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["tile_clips", "LABEL_H", "MAX_GIF_FRAMES"]

MAX_GIF_FRAMES = 150
LABEL_H = 18
SYNTH_COLOUR = (255, 200, 120)
SOURCE_COLOUR = (235, 235, 235)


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


def tile_clips(
    clips: Sequence[tuple[str, np.ndarray, np.ndarray | None]], *, target: int = 144, max_columns: int = 5
) -> np.ndarray:
    """Compose labelled clips side by side (a grid of at most ``max_columns``).

    Parameters
    ----------
    clips : sequence of (label, frames [shape=(T, H, W[, C])] uint8, synthesized [shape=(T,)] bool or None)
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
            cv2.putText(
                out[i], label[:24], (x0 + 3, y0 + LABEL_H - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA
            )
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
