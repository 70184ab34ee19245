"""``chaosynth analyze VIDEO``: delay and dimension of every pixel, curves of one, a patch's attractor.

Called by :mod:`chaosynth.cli.analyze` for video inputs.  Frames larger than
128x128 pixels are analysed on a regular subset of pixels (every s-th row and
column, s chosen so that at most 16,384 pixels remain); the output says so.
Colour clips are analysed per channel; the maps show the median of a pixel's
three channels.  The attractor panel fits the texture command's kernel model
on one 25x25 patch around the chosen pixel (full resolution) and forecasts one
clip length from the last frame.
"""

from __future__ import annotations

import math
from dataclasses import replace

import click
import numpy as np

from chaosynth import presets
from chaosynth.cli.options import emit_json, info
from chaosynth.errors import InputError

MAX_PIXELS = 128 * 128
PATCH = presets.KERNEL_PATCH
MIN_FRAMES = presets.TEXTURE_MIN_FRAMES


def _hist_stats(values: np.ndarray) -> dict:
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


def _parse_pixel(value: str, h: int, w: int) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in value.split(","))
    except ValueError:
        raise InputError(f"--pixel {value!r}: expected ROW,COL (integers), e.g. 10,20") from None
    if not (0 <= r < h and 0 <= c < w):
        raise InputError(f"--pixel {r},{c}: outside the {h}x{w} (rows x columns) frame")
    return r, c


def _attractor(frames: np.ndarray, row: int, col: int):
    """Fit the texture kernel model on the 25x25 patch around (row, col); project rows and a forecast."""
    from chaosynth.errors import ChaosynthError
    from chaosynth.plots_video import attractor_projection

    t, h, w, c = frames.shape
    ph, pw = min(PATCH, h), min(PATCH, w)
    y0 = int(np.clip(row - ph // 2, 0, h - ph))
    x0 = int(np.clip(col - pw // 2, 0, w - pw))
    box = (y0, y0 + ph, x0, x0 + pw)
    x = frames[:, y0 : y0 + ph, x0 : x0 + pw].reshape(t, -1).astype(np.float64)
    params = replace(presets.TEXTURE_PARAMS, method="kernel")
    try:
        model = params.build().fit(x)
        if model.summary().layout is None:
            return None, box, "the patch is constant"
        steps = t
        model.forecast(steps)
        traj = model.trajectory_
        start = model.rows_[-1]
        view = attractor_projection(model.rows_, traj, start, box, width=model.layout_.width)
    except ChaosynthError as exc:
        return None, box, str(exc)
    meta = {"box": list(box), "embedding_width": int(model.layout_.width), "span": int(model.layout_.span),
            "rows": int(model.rows_.shape[0]), "forecast_steps": int(steps),
            "explained_variance": [float(e) for e in view.explained],
            "neighbours": int(model.neighbours_), "bandwidth": float(model.bandwidth_)}  # fmt: skip
    return view, meta, None


def analyze_video(path, *, max_lag, max_dim, dim_method, plot, pixel, gray, quiet, as_json):
    """Analyse the clip at ``path``; print JSON or a short text summary, and write ``plot``."""
    from chaosynth.embedding import estimate_embedding
    from chaosynth.embedding.estimate import default_max_lag
    from chaosynth.io.paths import input_file
    from chaosynth.io.video import read_video

    p = input_file(path, folder_ok=True)
    clip = read_video(p, gray=gray)
    frames = clip.frames
    t, h, w, c = frames.shape
    if t < MIN_FRAMES:
        raise InputError(f"{p.name}: {t} frame(s); at least {MIN_FRAMES} are needed to estimate delays")
    ml = default_max_lag(t) if max_lag is None else int(max_lag)
    if ml > t - 3:
        raise InputError(f"{p.name}: --max-lag {ml} is too large for {t} frames (at most {t - 3})")
    if not any(np.any(f != frames[0]) for f in frames[1:]):  # frame by frame: no clip-sized mask
        raise InputError(f"{p.name}: every pixel is constant over the {t} frames; there is no motion to analyse")
    stride = 1 if h * w <= MAX_PIXELS else int(math.ceil(math.sqrt(h * w / MAX_PIXELS)))
    sub = frames[:, ::stride, ::stride]
    hs, ws = sub.shape[1:3]
    note = None
    if stride > 1:
        note = (f"{w}x{h} frames: analysed one pixel in {stride} along rows and columns ({ws}x{hs} = {hs * ws} of "
                f"{h * w} pixels); "
                f"the attractor patch is at full resolution")  # fmt: skip
    requested = _parse_pixel(pixel, h, w) if pixel is not None else None
    labels = ["grey"] if c == 1 else ["R", "G", "B"][:c]
    info(f"{p.name}: {t} frames {w}x{h}x{c}; estimating τ and d of {hs * ws * c} pixel series"
         + (f" ({note})" if note else ""), quiet)
    x = sub.reshape(t, -1).astype(np.float64)
    est = estimate_embedding(x, max_lag=ml, max_dim=max_dim, dim_method=dim_method, keep_curves=True)
    lags = est.lags.reshape(hs, ws, c)
    dims = est.dims.reshape(hs, ws, c)
    const = est.constant.reshape(hs, ws, c)
    active = ~est.constant

    if requested is not None:
        row, col = requested
        chosen_by = "--pixel"
    else:
        sd = sub.astype(np.float64).std(axis=0).sum(axis=-1)
        i, j = np.unravel_index(int(np.argmax(sd)), sd.shape)
        row, col = int(i * stride), int(j * stride)
        chosen_by = "largest temporal standard deviation"
    si, sj = min(hs - 1, int(round(row / stride))), min(ws - 1, int(round(col / stride)))
    arow, acol = si * stride, sj * stride  # the analysed pixel nearest to the one asked for
    chans = [(si * ws + sj) * c + k for k in range(c)]

    def curve(arr, k):
        return None if arr is None else arr[k]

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

    attractor_meta = None
    if plot is not None:
        from chaosynth.plots_video import PixelCurves, plot_video_analysis

        view, meta, why = _attractor(frames, arow, acol)
        if view is None:
            info(f"note: no attractor panel: {why}", quiet)
        else:
            attractor_meta = meta
        lag_map = np.median(lags, axis=-1).round().astype(int)
        dim_map = np.median(dims, axis=-1).round().astype(int)
        curves = PixelCurves(arow, acol, labels, [curve(est.mi, k) for k in chans],
                             [curve(est.dim_curve, k) for k in chans], [int(est.lags[k]) for k in chans],
                             [int(est.dims[k]) for k in chans], [bool(est.constant[k]) for k in chans])
        colour = "" if c == 1 else " (maps: median over R, G, B)"
        plot_video_analysis(plot, lag_map=lag_map, dim_map=dim_map, constant_map=const.all(axis=-1),
                            frame_hw=(h, w), lag_values=est.lags[active], dim_values=est.dims[active], pixel=curves,
                            dim_method=dim_method, attractor=view,
                            title=f"{p.name}: {t} frames {w}x{h}{' grey' if c == 1 else ' colour'}{colour}",
                            subsample_note=note)  # fmt: skip

    summary = {
        "input": str(p), "frames": t, "size": [h, w, c], "fps": clip.fps,
        "analysed": {"pixels": hs * ws, "channels": hs * ws * c, "stride": stride, "gray": c == 1, "note": note},
        "max_lag": ml, "max_dim": max_dim, "dim_method": dim_method,
        "lag": _hist_stats(est.lags[active]), "dim": _hist_stats(est.dims[active]),
        "constant_channels": int(est.constant.sum()),
        "lag_rules": {str(k): int(v) for k, v in zip(*np.unique(est.lag_rules[active].astype(str), return_counts=True))},
        "pixel": pix,
        "attractor": attractor_meta,
        "plot": None if plot is None else str(plot),
    }  # fmt: skip
    if as_json:
        emit_json(summary)
        return
    for key, name in (("lag", "delay τ (frames)"), ("dim", "dimension d")):
        s = summary[key]
        hist = ", ".join(f"{k}:{v}" for k, v in s["histogram"].items())
        if s["median"] is None:
            click.echo(f"{name:<17} none: every analysed channel is constant")
            continue
        click.echo(f"{name:<17} min {s['min']}  median {s['median']:g}  max {s['max']}   histogram {hist}")
    click.echo(f"constant channels {summary['constant_channels']} of {hs * ws * c}")
    for ch in pix["channels"]:
        click.echo(f"pixel ({arow},{acol}) {ch['channel']}: τ {ch['lag']} ({ch['lag_rule']}), "
                   f"d {ch['dim']} ({ch['dim_rule']})")
    if note:
        click.echo(f"note: {note}")
    if plot is not None:
        info(f"wrote {plot}", quiet)
