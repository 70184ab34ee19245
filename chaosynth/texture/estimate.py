"""Per-pixel lag and dimension maps, estimated once per clip.

Overlapping patches share pixels (with the default 25x25 patches and 10 pixels
of overlap, every pixel lies in 2.8 patches on average), so estimating tau_i
and d_i inside every patch repeats the work.  The estimate of a pixel depends
only on its own series, so the maps computed here in chunks of pixels are
exactly what each patch would compute for itself.
"""

from __future__ import annotations

import concurrent.futures as cf
from dataclasses import dataclass

import numpy as np

from chaosynth.embedding.estimate import EmbeddingEstimate, estimate_embedding
from chaosynth.errors import ParameterError
from chaosynth.executors import bounded_map, task_failure

#: Pixel series per estimate task.
CHUNK_PIXELS = 2048


@dataclass(frozen=True)
class PixelEstimateTask:
    """One chunk of pixel series: ``series [shape=(T, n)]`` float64 and estimation options."""

    index: int
    series: np.ndarray
    options: dict


def estimate_chunk(task: PixelEstimateTask) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Lags, dims and constant flags of one chunk (picklable, for executors)."""
    est = estimate_embedding(task.series, keep_curves=False, **task.options)
    return task.index, est.lags, est.dims, est.constant


@dataclass(frozen=True)
class PixelMaps:
    """Per-channel maps over the frame.

    Attributes
    ----------
    lags, dims : np.ndarray [shape=(H, W, C)] int
    constant : np.ndarray [shape=(H, W, C)] bool
    """

    lags: np.ndarray
    dims: np.ndarray
    constant: np.ndarray

    def for_box(self, box: tuple[int, int, int, int]) -> EmbeddingEstimate:
        """The estimate of one patch, channels in ``frames[:, y0:y1, x0:x1].reshape(T, -1)`` order."""
        y0, y1, x0, x1 = box
        lags = self.lags[y0:y1, x0:x1].reshape(-1)
        n = lags.size
        return EmbeddingEstimate(
            lags=lags.copy(),
            dims=self.dims[y0:y1, x0:x1].reshape(-1).copy(),
            lag_rules=np.full(n, "map"),
            dim_rules=np.full(n, "map"),
            constant=self.constant[y0:y1, x0:x1].reshape(-1).copy(),
        )


def _chunk_name(index: int, step: int, n: int, row: int) -> str:
    """Names chunk ``index`` of ``step`` series out of ``n``, ``row`` series per image row."""
    a, b = index * step, min(n, (index + 1) * step)
    return f"lag/dimension estimate {index} (series {a}:{b}, image rows {a // row}:{(b - 1) // row + 1})"


def estimate_pixel_maps(
    frames: np.ndarray,
    *,
    options: dict | None = None,
    executor: cf.Executor | None = None,
    chunk_pixels: int = CHUNK_PIXELS,
    in_flight: int | None = None,
) -> PixelMaps:
    """Estimate tau and d of every pixel (and colour channel) of ``frames [shape=(T, H, W, C)]``.

    The series are cut into chunks of ``chunk_pixels`` in ``frames[t].reshape(-1)``
    order; each chunk's float64 series is made only when its task is
    submitted, and at most ``in_flight`` are alive
    (:func:`chaosynth.executors.bounded_map`), instead of the whole clip in
    float64 (8 bytes a sample) at once.  Results are placed by chunk, so the
    maps do not depend on the executor.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)]
    options : dict, optional
        Keyword options of :func:`chaosynth.embedding.estimate_embedding`
        (``max_lag``, ``max_dim``, ``dim_method``, ``fnn_threshold``, ``lags``,
        ``dims``...).
    executor : concurrent.futures.Executor, optional
        Runs the chunks (default: in this process).
    chunk_pixels : int
        Series per task (default :data:`CHUNK_PIXELS`).
    in_flight : int, optional
        Chunks submitted ahead at most (default: :func:`~chaosynth.executors.bounded_map`'s).

    Returns
    -------
    PixelMaps

    Raises
    ------
    ChaosynthError
        A chunk failed: one line naming it, its series and image rows
        (:func:`chaosynth.executors.task_failure`).
    """
    t, h, w, c = frames.shape
    flat = frames.reshape(t, h * w * c)
    n = flat.shape[1]
    step = int(chunk_pixels)
    if step < 1:
        raise ParameterError(f"chunk_pixels: must be >= 1, got {chunk_pixels}")
    opts = dict(options or {})
    tasks = (
        PixelEstimateTask(i, flat[:, s : s + step].astype(np.float64), opts) for i, s in enumerate(range(0, n, step))
    )

    def fail(index: int, exc: BaseException) -> BaseException:
        return task_failure(_chunk_name(index, step, n, w * c), exc)

    lags = np.empty(n, dtype=np.int64)
    dims = np.empty(n, dtype=np.int64)
    const = np.empty(n, dtype=bool)
    for i, lg, dm, cs in bounded_map(estimate_chunk, tasks, executor, in_flight=in_flight, fail=fail):
        a = i * step
        lags[a : a + lg.size], dims[a : a + lg.size], const[a : a + lg.size] = lg, dm, cs
    shape = (h, w, c)
    return PixelMaps(lags.reshape(shape), dims.reshape(shape), const.reshape(shape))
