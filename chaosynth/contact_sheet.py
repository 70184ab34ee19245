"""Contact sheet of a long synthesis: the frames to look at before calling a change done.

One row per method: the last source frame, the first 3 synthesized frames (the
junction), and the frames at 1.5x and 3x the input length (where a
continuation drifts or falls apart), each with a label strip (light grey for
the source, orange for synthesized frames) naming its 1-based frame number in
the output.  Small frames are enlarged by whole pixel repeats (so grain and
blocks stay visible), large ones shrunk to at most ``max_side`` pixels.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.pixels import to_uint8

__all__ = ["CONTACT_MULTIPLES", "contact_sheet", "contact_frames", "write_contact_sheet"]

#: Output lengths, as multiples of the input length, whose frame is shown.
CONTACT_MULTIPLES = (1.5, 3.0)
N_JUNCTION = 3  # synthesized frames shown right after the source
MIN_SIDE = 128
MAX_SIDE = 400


def _video(x, name: str) -> np.ndarray:
    arr = np.asarray(x)
    if arr.ndim == 3:
        arr = arr[..., None]
    if arr.ndim != 4 or arr.shape[0] < 1 or arr.shape[-1] not in (1, 3, 4):
        raise ParameterError(f"{name}: expected frames of shape (T, H, W[, C]) with C in 1, 3, 4, got {arr.shape}")
    if arr.dtype != np.uint8:
        arr = to_uint8(np.asarray(arr, dtype=np.float64))
    return arr[..., :3]


def contact_frames(n_source: int, n_synth: int) -> list[tuple[int, str]]:
    """Which output frames the sheet shows: ``[(0-based index in source + synth, label)]``.

    The last source frame, the first :data:`N_JUNCTION` synthesized ones, then
    the frame at each of :data:`CONTACT_MULTIPLES` times ``n_source`` (the
    1-based frame ``round(m * n_source)``; the last output frame, labelled
    "end", when the output is shorter).
    """
    total = n_source + n_synth
    picks = [(n_source - 1, f"frame {n_source} (src)")]
    picks += [(n_source + k, f"frame {n_source + k + 1}") for k in range(min(N_JUNCTION, n_synth))]
    for m in CONTACT_MULTIPLES:
        want = int(round(m * n_source))
        idx = min(want, total) - 1
        tag = f"{m:g}x" if want <= total else "end"
        picks.append((idx, f"frame {idx + 1} ({tag})"))
    return picks


def _tile_size(h: int, w: int, max_side: int) -> int:
    side = max(h, w)
    if side < MIN_SIDE:
        return side * max(1, MIN_SIDE // side)
    return min(side, max_side)


def contact_sheet(
    source: ArrayLike, synth: ArrayLike | Mapping[str, ArrayLike], *, max_side: int = MAX_SIDE
) -> np.ndarray:
    """Compose the contact sheet of one or several continuations of ``source``.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
        The input clip (0-255; floats are rounded and clipped).
    synth : np.ndarray [shape=(T2, H, W[, C])] or mapping of str to such arrays
        The synthesized continuation(s) only (frames after the source); with a
        mapping, one row per method headed by its name.
    max_side : int
        Largest tile side in pixels.

    Returns
    -------
    np.ndarray [shape=(H', W', 3)] uint8
    """
    import cv2

    from chaosynth.report import LABEL_H, tile_clips

    s = _video(source, "source")
    rows = dict(synth) if isinstance(synth, Mapping) else {"": synth}
    if not rows:
        raise ParameterError("synth: no continuation given")
    target = _tile_size(s.shape[1], s.shape[2], int(max_side))
    blocks = []
    for name, y in rows.items():
        what = f"synth {name}".strip()
        y = _video(y, what)
        if y.shape[1:] != s.shape[1:]:
            raise ParameterError(f"{what}: frame shape {y.shape[1:]} differs from the source's {s.shape[1:]}")
        full_at = lambda i, y=y: s[i] if i < len(s) else y[i - len(s)]  # noqa: E731
        tiles: list[tuple[str, np.ndarray, np.ndarray | None]] = [
            (label, full_at(i)[None], np.array([i >= len(s)])) for i, label in contact_frames(len(s), len(y))
        ]
        row = tile_clips(tiles, target=target, max_columns=len(tiles))[0]
        if name:
            head = np.full((LABEL_H, row.shape[1], 3), 255, np.uint8)
            cv2.putText(head, name, (3, LABEL_H - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
            row = np.concatenate([head, row])
        blocks.append(row)
        blocks.append(np.full((4, row.shape[1], 3), 255, np.uint8))
    return np.ascontiguousarray(np.concatenate(blocks[:-1]))


def write_contact_sheet(
    path: str | os.PathLike[str],
    source: ArrayLike,
    synth: ArrayLike | Mapping[str, ArrayLike],
    *,
    max_side: int = MAX_SIDE,
) -> Path:
    """Write :func:`contact_sheet` as a PNG (temporary file renamed into place).

    Parameters
    ----------
    path : path
        The ``.png`` to write (replaced if it exists; callers check ``--force``).
    source, synth, max_side
        See :func:`contact_sheet`.

    Returns
    -------
    Path
    """
    import imageio.v3 as iio

    from chaosynth.io.atomic import atomic_path

    out = Path(path)
    if out.suffix.lower() != ".png":
        raise ParameterError(f"{out}: a contact sheet is a .png file")
    img = contact_sheet(source, synth, max_side=max_side)
    with atomic_path(out) as tmp:
        iio.imwrite(tmp, img, extension=".png")
    return out
