"""Per-pixel lag and dimension maps, estimated once per clip.

Overlapping patches share pixels (with the default 25x25 patches and 10 pixels
of overlap, every pixel lies in 2.8 patches on average), so estimating tau_i
and d_i inside every patch repeats the work.  The estimate of a pixel depends
only on its own series, so the maps computed here in chunks of pixels are
exactly what each patch would compute for itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chaosynth.embedding.estimate import EmbeddingEstimate, estimate_embedding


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


def estimate_pixel_maps(frames: np.ndarray, *, options: dict | None = None, executor=None,
                        chunk_pixels: int = 2048) -> PixelMaps:
    """Estimate tau and d of every pixel (and colour channel) of ``frames [shape=(T, H, W, C)]``.

    Parameters
    ----------
    options : dict, optional
        Keyword options of :func:`chaosynth.embedding.estimate_embedding`
        (``max_lag``, ``max_dim``, ``dim_method``, ``fnn_threshold``, ``lags``,
        ``dims``...).
    executor : concurrent.futures.Executor, optional
        Runs the chunks (default: in this process); results are placed by index.
    chunk_pixels : int
        Series per task.
    """
    t, h, w, c = frames.shape
    flat = frames.reshape(t, h * w * c)
    n = flat.shape[1]
    opts = dict(options or {})
    tasks = [
        PixelEstimateTask(i, flat[:, s : s + chunk_pixels].astype(np.float64), opts)
        for i, s in enumerate(range(0, n, chunk_pixels))
    ]
    lags = np.empty(n, dtype=np.int64)
    dims = np.empty(n, dtype=np.int64)
    const = np.empty(n, dtype=bool)
    results = map(estimate_chunk, tasks) if executor is None else executor.map(estimate_chunk, tasks)
    for i, lg, dm, cs in results:
        s = i * chunk_pixels
        lags[s : s + lg.size], dims[s : s + lg.size], const[s : s + lg.size] = lg, dm, cs
    shape = (h, w, c)
    return PixelMaps(lags.reshape(shape), dims.reshape(shape), const.reshape(shape))
