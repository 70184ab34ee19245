"""What ``chaosynth analyze`` computes (pure: arrays in, figures and plot inputs out).

:func:`analyze_series`: lag and dimension of every channel of a series, with
the rule that chose them, and optionally the choice by held-out forecast skill.

:func:`analyze_video`: delay and dimension of every pixel, one pixel's curves,
a patch's attractor.

Frames larger than 128x128 pixels are analysed on a regular subset of pixels
(every s-th row and column, s chosen so that at most 16,384 pixels remain);
the summary says so.  Colour clips are analysed per channel; the maps show the
median of a pixel's three channels.  The attractor fits the texture command's
kernel model on one 25x25 patch around the chosen pixel (full resolution) and
forecasts one clip length from the last frame.

The command (:mod:`chaosynth.cli.analyze`, :mod:`chaosynth.cli.analyze_video`)
reads the input, calls one of them, prints the summary and draws the plot from
the result.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from chaosynth import presets
from chaosynth.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from chaosynth.embedding.estimate import EmbeddingEstimate
    from chaosynth.embedding.skill import SkillSelection
    from chaosynth.plots.video_analysis import AttractorView

__all__ = ["MAX_PIXELS", "MIN_FRAMES", "PATCH", "SeriesAnalysis", "VideoAnalysis", "analyze_series", "analyze_video",
           "attractor", "hist_stats"]  # fmt: skip

#: Most pixels analysed; larger frames are subsampled on a regular grid.
MAX_PIXELS = 128 * 128
#: Side of the attractor patch (the texture command's kernel patch).
PATCH = presets.KERNEL_PATCH
#: Fewest frames to estimate delays on.
MIN_FRAMES = presets.TEXTURE_MIN_FRAMES


@dataclass
class SeriesAnalysis:
    """What :func:`analyze_series` returns.

    Attributes
    ----------
    summary : dict
        JSON-ready: input, n_samples, max_lag, max_dim, dim_method, select,
        ``channels`` (name, lag, dim, the rules, constant; ``skill_lag`` /
        ``skill_dim`` with the skill selection), ``plot`` (None; the caller
        fills it in) and with the skill selection ``selection``.
    estimate : EmbeddingEstimate
    selection : SkillSelection or None
    """

    summary: dict
    estimate: EmbeddingEstimate
    selection: SkillSelection | None = None


def analyze_series(
    values: np.ndarray,
    *,
    names: Sequence[str] | None = None,
    source: str | os.PathLike[str] = "series",
    max_lag: int | None = None,
    max_dim: int = 10,
    dim_method: str = "fnn",
    select: str = "mi-fnn",
    tune_kh: bool = True,
    on_stage: Callable[[str], None] | None = None,
) -> SeriesAnalysis:
    """Lag and dimension of every channel of a series ``(T, C)``, and optionally their choice by skill.

    Parameters
    ----------
    values : np.ndarray [shape=(T, C)]
    names : list of str, optional
        Channel names (default ``c0``, ``c1``, ...).
    source : str or Path
        Named in the summary (``input``) and, by its file name, in errors.
    max_lag : int, optional
        Largest lag tried (default :func:`chaosynth.embedding.estimate.default_max_lag`).
    max_dim : int
    dim_method : {"fnn", "cao"}
    select : {"mi-fnn", "skill"}
        ``skill`` also runs :func:`chaosynth.embedding.skill.select_by_skill`
        near the MI + FNN choice, with the series command's model
        (:data:`chaosynth.presets.SERIES_PARAMS`).
    tune_kh : bool
        With ``skill``: also choose the neighbours and bandwidth.
    on_stage : callable, optional
        ``on_stage(text)`` before the skill selection.

    Returns
    -------
    SeriesAnalysis

    Raises
    ------
    InputError
        ``max_lag`` too large for the series.

    Examples
    --------
    >>> import numpy as np
    >>> from chaosynth.analysis import analyze_series
    >>> wave = np.sin(2 * np.pi * np.arange(300) / 25)
    >>> ch = analyze_series(wave, names=["s"]).summary["channels"][0]
    >>> ch["name"], ch["lag"], str(ch["lag_rule"])
    ('s', 5, 'first-minimum')
    """
    from chaosynth.embedding import estimate_embedding
    from chaosynth.embedding.estimate import default_max_lag
    from chaosynth.predict.kernel import KernelPredictor

    x = np.asarray(values, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    t = x.shape[0]
    names = [f"c{i}" for i in range(x.shape[1])] if names is None else list(names)
    ml = default_max_lag(t) if max_lag is None else max_lag
    if ml > t - 3:
        raise InputError(f"{Path(str(source)).name}: --max-lag {ml} is too large for {t} samples (at most {t - 3})")
    est = estimate_embedding(x, max_lag=ml, max_dim=max_dim, dim_method=dim_method)
    sel = None
    if select == "skill":
        from chaosynth.embedding.skill import select_by_skill

        if on_stage is not None:
            on_stage("choosing lag and dimension by held-out forecast skill...")
        opts = KernelPredictor(**presets.SERIES_PARAMS.kernel_options()).model_options()
        sel = select_by_skill(x, estimate=est, tune_kh=tune_kh, max_dim=max_dim, model_options=opts)
    chans = [
        {"name": n, "lag": int(l), "dim": int(d), "lag_rule": lr, "dim_rule": dr, "constant": bool(c)}
        for n, l, d, lr, dr, c in zip(names, est.lags, est.dims, est.lag_rules, est.dim_rules, est.constant)
    ]
    if sel is not None:
        for ch, l, d in zip(chans, sel.estimate.lags, sel.estimate.dims):
            ch["skill_lag"], ch["skill_dim"] = int(l), int(d)
    summary = {"input": str(source), "n_samples": t, "max_lag": ml, "max_dim": max_dim,
               "dim_method": dim_method, "select": select, "channels": chans, "plot": None}  # fmt: skip
    if sel is not None:
        summary["selection"] = sel.summary()
    return SeriesAnalysis(summary, est, sel)


def hist_stats(values: np.ndarray) -> dict:
    """Histogram (value -> count, nonzero counts only), min, median, max and mean of integer values."""
    v = np.asarray(values, dtype=np.int64)
    if v.size == 0:
        return {"histogram": {}, "min": None, "median": None, "max": None, "mean": None}
    counts = np.bincount(v)
    return {
        "histogram": {str(i): int(c) for i, c in enumerate(counts) if c},
        "min": int(v.min()),
        "median": float(np.median(v)),
        "max": int(v.max()),
        "mean": float(v.mean()),
    }


def attractor(
    frames: np.ndarray, row: int, col: int
) -> tuple[AttractorView | None, dict | tuple[int, int, int, int], str | None]:
    """Fit the texture kernel model on the 25x25 patch around (row, col); project rows and a forecast.

    Returns
    -------
    view : AttractorView or None
        The projection (:func:`chaosynth.plots_video.attractor_projection`), None if the model could not
        be fitted.
    meta : dict or tuple
        JSON-ready description of the fit; the patch box ``(y0, y1, x0, x1)`` when ``view`` is None.
    why : str or None
        Why there is no view.
    """
    from chaosynth.errors import ChaosynthError
    from chaosynth.plots_video import attractor_projection
    from chaosynth.predict.kernel import KernelPredictor

    t, h, w, c = frames.shape
    ph, pw = min(PATCH, h), min(PATCH, w)
    y0 = int(np.clip(row - ph // 2, 0, h - ph))
    x0 = int(np.clip(col - pw // 2, 0, w - pw))
    box = (y0, y0 + ph, x0, x0 + pw)
    x = frames[:, y0 : y0 + ph, x0 : x0 + pw].reshape(t, -1).astype(np.float64)
    params = replace(presets.TEXTURE_PARAMS, method="kernel")
    try:
        model = KernelPredictor(**params.kernel_options()).fit(x)  # what params.build() makes for "kernel"
        fitted = model.summary()
        layout = fitted.layout
        if layout is None:
            return None, box, "the patch is constant"
        steps = t
        model.forecast(steps)
        rows, traj = model.attractor()
        if traj is None:  # pragma: no cover - a forecast of t >= 1 steps always has states
            return None, box, "the forecast has no states"
        view = attractor_projection(rows, traj, rows[-1], box, width=layout.width)
    except ChaosynthError as exc:
        return None, box, str(exc)
    meta = {"box": list(box), "embedding_width": int(layout.width), "span": int(layout.span),
            "rows": int(rows.shape[0]), "forecast_steps": int(steps),
            "explained_variance": [float(e) for e in view.explained],
            "neighbours": fitted.neighbours, "bandwidth": fitted.bandwidth}  # fmt: skip
    return view, meta, None


@dataclass
class VideoAnalysis:
    """What :func:`analyze_video` returns.

    Attributes
    ----------
    summary : dict
        JSON-ready: input, frames, size, fps, what was analysed, lag and
        dimension statistics, the chosen pixel's rules and curves, the
        attractor fit (or None), ``plot`` (None; the caller fills it in).
    estimate : EmbeddingEstimate
        Per analysed channel (curves kept).
    lag_map, dim_map : np.ndarray [shape=(h, w)] int
        Median over colour channels of the analysed pixels' lag and dimension.
    constant_map : np.ndarray [shape=(h, w)] bool
        Pixels constant in every channel.
    pixel : dict
        ``row``, ``col`` (the analysed pixel), ``labels`` and ``channels``
        (indices into the estimate) of the chosen pixel.
    attractor : AttractorView or None
    attractor_note : str or None
        Why there is no attractor view when one was asked for.
    note : str or None
        The subsampling note.
    """

    summary: dict
    estimate: EmbeddingEstimate
    lag_map: np.ndarray
    dim_map: np.ndarray
    constant_map: np.ndarray
    pixel: dict
    attractor: AttractorView | None = None
    attractor_note: str | None = None
    note: str | None = None


def analyze_video(
    frames: np.ndarray,
    *,
    source: str | os.PathLike[str] = "clip",
    fps: float | None = None,
    max_lag: int | None = None,
    max_dim: int = 10,
    dim_method: str = "fnn",
    pixel: tuple[int, int] | None = None,
    with_attractor: bool = False,
    on_stage: Callable[[str], None] | None = None,
) -> VideoAnalysis:
    """Delay and dimension of every (analysed) pixel of a clip, one pixel's curves and a patch's attractor.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)] uint8
    source : str or Path
        Named in the summary (``input``) and, by its file name, in errors.
    fps : float, optional
        Recorded in the summary.
    max_lag : int, optional
        Largest lag tried (default :func:`chaosynth.embedding.estimate.default_max_lag`).
    max_dim : int
    dim_method : {"fnn", "cao"}
    pixel : (row, col), optional
        The pixel whose curves are reported (default: the largest temporal
        standard deviation); the nearest analysed pixel is used.
    with_attractor : bool
        Also fit the kernel model on the patch around the pixel (:func:`attractor`).
    on_stage : callable, optional
        ``on_stage(text)`` before the estimation.

    Returns
    -------
    VideoAnalysis

    Raises
    ------
    InputError
        Too few frames, ``max_lag`` too large, no motion, or ``pixel`` outside the frame.

    Examples
    --------
    A grey wave travelling two pixels a frame across 16x16 frames:

    >>> import numpy as np
    >>> from chaosynth.analysis import analyze_video
    >>> t = np.arange(40)[:, None, None, None]
    >>> x = np.arange(16)[None, None, :, None]
    >>> clip = (127 + 100 * np.sin(2 * np.pi * (x - 2 * t) / 16)).astype(np.uint8).repeat(16, axis=1)
    >>> result = analyze_video(clip)
    >>> result.summary["frames"], result.summary["size"], result.lag_map.shape
    (40, [16, 16, 1], (16, 16))
    >>> result.summary["lag"]["median"], result.summary["dim"]["median"]
    (2.0, 2.0)
    """
    from chaosynth.embedding import estimate_embedding
    from chaosynth.embedding.estimate import default_max_lag

    name = Path(str(source)).name
    t, h, w, c = frames.shape
    if t < MIN_FRAMES:
        raise InputError(f"{name}: {t} frame(s); at least {MIN_FRAMES} are needed to estimate delays")
    ml = default_max_lag(t) if max_lag is None else int(max_lag)
    if ml > t - 3:
        raise InputError(f"{name}: --max-lag {ml} is too large for {t} frames (at most {t - 3})")
    if not any(np.any(f != frames[0]) for f in frames[1:]):  # frame by frame: no clip-sized mask
        raise InputError(f"{name}: every pixel is constant over the {t} frames; there is no motion to analyse")
    stride = 1 if h * w <= MAX_PIXELS else int(math.ceil(math.sqrt(h * w / MAX_PIXELS)))
    sub = frames[:, ::stride, ::stride]
    hs, ws = sub.shape[1:3]
    note = None
    if stride > 1:
        note = (f"{w}x{h} frames: analysed one pixel in {stride} along rows and columns ({ws}x{hs} = {hs * ws} of "
                f"{h * w} pixels); "
                f"the attractor patch is at full resolution")  # fmt: skip
    if pixel is not None:
        r, cc = pixel
        if not (0 <= r < h and 0 <= cc < w):
            raise InputError(f"--pixel {r},{cc}: outside the {h}x{w} (rows x columns) frame")
    labels = ["grey"] if c == 1 else ["R", "G", "B"][:c]
    if on_stage is not None:
        on_stage(
            f"{name}: {t} frames {w}x{h}x{c}; estimating τ and d of {hs * ws * c} pixel series"
            + (f" ({note})" if note else "")
        )
    x = sub.reshape(t, -1).astype(np.float64)
    est = estimate_embedding(x, max_lag=ml, max_dim=max_dim, dim_method=dim_method, keep_curves=True)
    lags = est.lags.reshape(hs, ws, c)
    dims = est.dims.reshape(hs, ws, c)
    const = est.constant.reshape(hs, ws, c)
    active = ~est.constant

    if pixel is not None:
        row, col = int(pixel[0]), int(pixel[1])
        chosen_by = "--pixel"
    else:
        sd = sub.astype(np.float64).std(axis=0).sum(axis=-1)
        i, j = np.unravel_index(int(np.argmax(sd)), sd.shape)
        row, col = int(i * stride), int(j * stride)
        chosen_by = "largest temporal standard deviation"
    si, sj = min(hs - 1, int(round(row / stride))), min(ws - 1, int(round(col / stride)))
    arow, acol = si * stride, sj * stride  # the analysed pixel nearest to the one asked for
    chans = [(si * ws + sj) * c + k for k in range(c)]

    pix = {
        "row": arow, "col": acol, "chosen_by": chosen_by,
        **({"requested": [row, col]} if (row, col) != (arow, acol) else {}),
        "channels": [
            {"channel": lab, "lag": int(est.lags[k]), "dim": int(est.dims[k]), "lag_rule": str(est.lag_rules[k]),
             "dim_rule": str(est.dim_rules[k]), "constant": bool(est.constant[k]),
             "mi": None if est.mi is None else [float(v) for v in est.mi[k]],
             "dim_curve": None if est.dim_curve is None else [float(v) for v in est.dim_curve[k]]}
            for lab, k in zip(labels, chans)
        ],
    }  # fmt: skip

    view = meta = why = None
    if with_attractor:
        view, meta, why = attractor(frames, arow, acol)
        if view is None:
            meta = None

    summary = {
        "input": str(source), "frames": t, "size": [h, w, c], "fps": fps,
        "analysed": {"pixels": hs * ws, "channels": hs * ws * c, "stride": stride, "gray": c == 1, "note": note},
        "max_lag": ml, "max_dim": max_dim, "dim_method": dim_method,
        "lag": hist_stats(est.lags[active]), "dim": hist_stats(est.dims[active]),
        "constant_channels": int(est.constant.sum()),
        "lag_rules": {str(k): int(v) for k, v in zip(*np.unique(est.lag_rules[active].astype(str), return_counts=True))},
        "pixel": pix,
        "attractor": meta,
        "plot": None,
    }  # fmt: skip
    return VideoAnalysis(
        summary=summary,
        estimate=est,
        lag_map=np.median(lags, axis=-1).round().astype(int),
        dim_map=np.median(dims, axis=-1).round().astype(int),
        constant_map=np.asarray(const.all(axis=-1)),  # an array (numpy's stubs allow a scalar too)
        pixel={"row": arow, "col": acol, "labels": labels, "channels": chans},
        attractor=view,
        attractor_note=why,
        note=note,
    )
