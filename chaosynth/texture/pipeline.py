"""Dynamic texture synthesis: patches -> multivariate embedding -> kernel prediction -> stitch.

Pure computation on uint8 frame arrays; no files, no click.  Progress leaves
through ``on_progress(done, total)``, and the per-patch work goes to any
``concurrent.futures`` executor, so the same code serves the CLI, a notebook
and a dask cluster.
"""

from __future__ import annotations

import concurrent.futures as cf
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from chaosynth.embedding.estimate import EmbeddingEstimate
from chaosynth.errors import ChaosynthError, ParameterError
from chaosynth.executors import (
    IN_FLIGHT_PER_WORKER,  # noqa: F401 - re-exported; its home is executors
    TaskError,
    bounded_map,
    task_failure,
)
from chaosynth.params import PredictParams
from chaosynth.pixels import to_uint8  # re-exported: the round-and-clip rule
from chaosynth.presets import KERNEL_OVERLAP, KERNEL_PATCH
from chaosynth.texture.estimate import CHUNK_PIXELS, PixelMaps, estimate_pixel_maps
from chaosynth.texture.patches import PatchGrid, StreamingStitcher


@dataclass(frozen=True)
class PatchTask:
    """Everything one worker needs for one patch, and nothing more.

    Attributes
    ----------
    index : int
        Position in the grid's row-major order.
    data : np.ndarray [shape=(T, h, w, C)] uint8
        The patch's pixels over the training frames.
    n_new : int
        Frames to synthesize after ``start``.
    start : int
        Frame the continuation follows.
    params : PredictParams
    estimate : EmbeddingEstimate, optional
        The patch's per-pixel lags and dimensions, sliced from the clip's
        maps (:mod:`chaosynth.texture.estimate`); estimated in the patch
        when absent.
    """

    index: int
    data: np.ndarray
    n_new: int
    start: int
    params: PredictParams
    estimate: EmbeddingEstimate | None = None


def synthesize_patch(task: PatchTask) -> tuple[int, np.ndarray, dict]:
    """Fit the model on one patch and continue it.

    Returns
    -------
    index : int
    frames : np.ndarray [shape=(n_new, h, w, C)] float32
    stats : dict
        ``lags``/``dims`` histograms, ``capped`` channel count, ``seconds``.
    """
    t0 = time.perf_counter()
    t, h, w, c = task.data.shape
    x = task.data.reshape(t, h * w * c).astype(np.float64)
    model = task.params.build() if task.estimate is None else task.params.build(estimate=task.estimate)
    model.fit(x)
    new = model.forecast(task.n_new, start=task.start)
    stats = {"seconds": time.perf_counter() - t0}
    fitted = model.summary()
    est = fitted.estimate
    if est is not None:
        stats["lags"] = np.bincount(est.lags[~est.constant], minlength=1).tolist() if (~est.constant).any() else []
        stats["dims"] = np.bincount(est.dims[~est.constant], minlength=1).tolist() if (~est.constant).any() else []
        stats["constant"] = int(est.constant.sum())
        cap = fitted.cap
        stats["capped"] = int(cap.n_capped) if cap is not None else 0
    return task.index, new.reshape(task.n_new, h, w, c).astype(np.float32), stats


#: A patch (or a chunk of the per-pixel estimate) failed for good; the ground
#: floor's :class:`chaosynth.executors.TaskError`, under its texture name.
PatchError = TaskError


def patch_failure(index: int, box: tuple[int, int, int, int], exc: BaseException) -> ChaosynthError:
    """One-line error naming the patch (index and pixel box) and why it failed.

    A :class:`ChaosynthError` from the model (e.g. a clip too short to embed)
    keeps its class, so callers that catch ``InputError`` still do
    (:func:`chaosynth.executors.task_failure`).
    """
    y0, y1, x0, x1 = box
    return task_failure(f"patch {index} (rows {y0}:{y1}, columns {x0}:{x1})", exc)


def run_patches(
    tasks: Iterable[PatchTask],
    boxes: Sequence[tuple[int, int, int, int]],
    executor: cf.Executor | None = None,
    *,
    in_flight: int | None = None,
) -> Iterator[tuple[int, np.ndarray, dict]]:
    """Results of :func:`synthesize_patch` over ``tasks``, in task order.

    At most ``in_flight`` tasks (default :data:`~chaosynth.executors.IN_FLIGHT_PER_WORKER`
    per worker) are submitted ahead of the one being consumed, so the tasks are
    built lazily and memory stays bounded however many patches there are
    (:func:`chaosynth.executors.bounded_map`).  A task that fails raises
    :func:`patch_failure` (the patch of ``boxes[task.index]``) after
    cancelling the rest.
    """
    return bounded_map(
        synthesize_patch,
        tasks,
        executor,
        in_flight=in_flight,
        label=lambda pos, task: task.index,
        fail=lambda index, exc: patch_failure(index, boxes[index], exc),
    )


def pixel_maps_streamed(
    frames: np.ndarray,
    *,
    options: dict,
    executor: cf.Executor | None = None,
    chunk_pixels: int | None = None,
    in_flight: int | None = None,
) -> PixelMaps:
    """:func:`chaosynth.texture.estimate.estimate_pixel_maps` (the one pixel-map pass), kept under this name.

    ``chunk_pixels=None`` is :data:`chaosynth.texture.estimate.CHUNK_PIXELS`.
    """
    return estimate_pixel_maps(
        frames,
        options=options,
        executor=executor,
        chunk_pixels=CHUNK_PIXELS if chunk_pixels is None else chunk_pixels,
        in_flight=in_flight,
    )


def _merge_hist(acc: list[int], h: list[int]) -> list[int]:
    if len(h) > len(acc):
        acc = acc + [0] * (len(h) - len(acc))
    return [a + (h[i] if i < len(h) else 0) for i, a in enumerate(acc)]


def _hist_summary(hist: list[int]) -> dict:
    vals = np.arange(len(hist))
    cnt = np.asarray(hist, dtype=np.float64)
    if cnt.sum() == 0:
        return {"min": None, "median": None, "max": None, "mean": None}
    nz = vals[cnt > 0]
    cum = np.cumsum(cnt) / cnt.sum()
    return {
        "min": int(nz.min()),
        "median": int(vals[np.searchsorted(cum, 0.5)]),
        "max": int(nz.max()),
        "mean": float((vals * cnt).sum() / cnt.sum()),
    }


def uses_workers(params: PredictParams) -> bool:
    """Whether :func:`synthesize_texture` hands work to its ``executor`` with these ``params``.

    Only the per-patch kernel method does; the coherent renderer and the
    baselines run in the calling process, so a caller need not start a pool
    for them (on a 64x64 clip the pool's start and shut-down were 0.1 of the
    command's 3 s).
    """
    return params.method == "kernel"


def synthesize_texture(
    frames: np.ndarray,
    n_new: int,
    *,
    params: PredictParams | None = None,
    patch: int | None = None,
    overlap: int | None = None,
    start: int | None = None,
    executor: cf.Executor | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    on_stage: Callable[[str], None] | None = None,
) -> tuple[np.ndarray, dict]:
    """Continue a dynamic texture by ``n_new`` frames.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)] uint8
        The source clip (C = 1 grey or 3 colour).
    n_new : int
        Frames to synthesize after frame ``start``.
    params : PredictParams, optional
        Default :data:`chaosynth.presets.TEXTURE_PARAMS` (what ``chaosynth
        texture`` uses).  ``method="coherent"``: every patch shows a source moment chosen by
        the chaotic model (:func:`chaosynth.texture.coherent.synthesize_coherent`,
        the command's default); ``method="kernel"`` forecasts every patch's
        pixels (the paper); a baseline method is fitted on whole frames.
    patch, overlap : int, optional
        Patch size and overlap (``overlap=0``: tiling).  Default: from the
        content for ``coherent``; :data:`~chaosynth.presets.KERNEL_PATCH` and
        :data:`~chaosynth.presets.KERNEL_OVERLAP` (25 and 10) for ``kernel``.
    start : int, optional
        Frame the continuation follows (default the last one).
    executor : concurrent.futures.Executor, optional
        Runs the patch tasks (default: in this process) through ``submit``;
        a bounded number are in flight at once (:func:`run_patches`).  Results
        are stitched in patch order, so the output does not depend on the
        executor.  Each task carries only its patch's pixels.
    on_progress : callable, optional
        Called as ``on_progress(done, total)`` after each patch (each frame
        for ``coherent``).
    on_stage : callable, optional
        Called as ``on_stage(description)`` when a phase starts.

    Returns
    -------
    new : np.ndarray [shape=(n_new, H, W, C)] uint8
    stats : dict
        Lag/dimension statistics, patch count and timings.

    Raises
    ------
    ChaosynthError
        A patch failed (for good, after the executor's own retries): one line
        naming the patch's index and pixel box (:func:`patch_failure`).

    Notes
    -----
    Memory beyond the input: the uint8 result, a float32 band of about
    ``patch + stride`` rows of the new frames (:class:`StreamingStitcher`),
    and the tasks and results in flight.

    Examples
    --------
    >>> import numpy as np
    >>> from chaosynth.params import PredictParams
    >>> from chaosynth.texture.pipeline import synthesize_texture
    >>> t = np.arange(40)[:, None, None, None]
    >>> x = np.arange(32)[None, None, :, None]
    >>> clip = (127 + 100 * np.sin(2 * np.pi * (x - 2 * t) / 16)).astype(np.uint8).repeat(32, axis=1)
    >>> new, stats = synthesize_texture(clip, 10)  # the coherent renderer, as ``chaosynth texture``
    >>> new.shape, new.dtype
    ((10, 32, 32, 1), dtype('uint8'))
    >>> new, stats = synthesize_texture(clip[:, :16, :16], 10, params=PredictParams(method="kernel"))
    >>> new.shape
    (10, 16, 16, 1)
    """
    if params is None:
        from chaosynth import presets

        params = presets.TEXTURE_PARAMS
    if frames.ndim != 4 or frames.dtype != np.uint8:
        raise ParameterError(f"frames: expected uint8 (T, H, W, C), got {frames.dtype} {frames.shape}")
    t, hgt, wid, ch = frames.shape
    if n_new < 0:
        raise ParameterError(f"n_new: must be >= 0, got {n_new}")
    start = t - 1 if start is None else int(start)
    if not 0 <= start < t:
        raise ParameterError(f"start: frame {start} is outside the clip of {t} frames")
    t0 = time.perf_counter()
    if params.method == "coherent":
        from chaosynth.texture.coherent import CoherentParams, synthesize_coherent

        cp = CoherentParams(
            patch=patch,
            overlap=overlap,
            neighbours=params.neighbours,
            lag=params.lags[0] if params.lags and len(params.lags) == 1 else None,
            dim=params.dims[0] if params.dims and len(params.dims) == 1 else None,
        )
        return synthesize_coherent(frames, n_new, params=cp, start=start, on_progress=on_progress, on_stage=on_stage)
    patch = KERNEL_PATCH if patch is None else int(patch)
    overlap = KERNEL_OVERLAP if overlap is None else int(overlap)
    if params.method != "kernel":
        model = params.build().fit(frames.reshape(t, -1).astype(np.float64))
        new = model.forecast(n_new, start=start).reshape(n_new, hgt, wid, ch)
        if on_progress:
            on_progress(1, 1)
        return to_uint8(new), {"patches": 1, "method": params.method, "seconds": time.perf_counter() - t0}
    grid = PatchGrid(hgt, wid, patch=patch, overlap=overlap)
    boxes = grid.boxes()
    maps = None
    if overlap > 0 and (params.lags is None or params.dims is None):
        # Pixels are shared by overlapping patches: estimate every pixel once.
        if on_stage:
            on_stage(f"estimating the lag and dimension of {hgt * wid * ch} pixel series")
        maps = pixel_maps_streamed(
            frames,
            executor=executor,
            options=dict(
                lags=params.lags,
                dims=params.dims,
                max_lag=params.max_lag,
                max_dim=params.max_dim,
                dim_method=params.dim_method,
                fnn_threshold=params.fnn_threshold,
            ),
        )
    t_est = time.perf_counter() - t0
    tasks = (
        PatchTask(
            i,
            np.ascontiguousarray(frames[:, y0:y1, x0:x1]),
            n_new,
            start,
            params,
            None if maps is None else maps.for_box((y0, y1, x0, x1)),
        )
        for i, (y0, y1, x0, x1) in enumerate(boxes)
    )
    if on_stage:
        on_stage(f"forecasting {len(boxes)} patches")
    # Finished rows go straight to uint8: the float accumulator covers only the
    # band of rows the current patch row still touches.
    stitcher = StreamingStitcher(grid, n_new, ch)
    lags_h: list[int] = []
    dims_h: list[int] = []
    capped = const = 0
    worker_s = 0.0
    for done, (index, patch_new, st) in enumerate(run_patches(tasks, boxes, executor), start=1):
        stitcher.add(index, patch_new)
        del patch_new
        lags_h = _merge_hist(lags_h, st.get("lags", []))
        dims_h = _merge_hist(dims_h, st.get("dims", []))
        capped += st.get("capped", 0)
        const += st.get("constant", 0)
        worker_s += st["seconds"]
        if on_progress:
            on_progress(done, len(boxes))
    new = stitcher.result()
    if maps is not None:  # per pixel, not per patch
        moving = ~maps.constant
        lags_h = np.bincount(maps.lags[moving]).tolist() if moving.any() else []
        dims_h = np.bincount(maps.dims[moving]).tolist() if moving.any() else []
        const = int(maps.constant.sum())
    stats = {
        "method": "kernel",
        "patches": len(boxes),
        "patch": patch,
        "overlap": overlap,
        "lag": _hist_summary(lags_h),
        "dim": _hist_summary(dims_h),
        "channels_span_capped": capped,
        "constant_channels": const,
        "patch_seconds_total": round(worker_s, 3),
        "estimate_seconds": round(t_est, 3),
        "seconds": round(time.perf_counter() - t0, 3),
    }
    stats["border_lines"] = grid.border_lines()
    return new, stats
