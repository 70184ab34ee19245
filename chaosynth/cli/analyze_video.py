"""``chaosynth analyze VIDEO``: read the clip, call :func:`chaosynth.analysis.analyze_video`, print, plot.

Called by :mod:`chaosynth.cli.analyze` for video inputs (what is computed, and how large frames are
subsampled: :mod:`chaosynth.analysis`).
"""

from __future__ import annotations

import os

import click

from chaosynth.analysis import MAX_PIXELS, MIN_FRAMES, PATCH  # noqa: F401 - importable here as before
from chaosynth.cli.options import emit_json, info, info_notes
from chaosynth.errors import InputError


def _parse_pixel(value: str) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in value.split(","))
    except ValueError:
        raise InputError(f"--pixel {value!r}: expected ROW,COL (integers), e.g. 10,20") from None
    return r, c


def analyze_video(
    path: str | os.PathLike[str],
    *,
    max_lag: int | None,
    max_dim: int,
    dim_method: str,
    plot: str | None,
    pixel: str | None,
    gray: bool,
    quiet: bool,
    as_json: bool,
) -> None:
    """Analyse the clip at ``path``; print JSON or a short text summary, and write ``plot``."""
    from chaosynth.analysis import analyze_video as analyse
    from chaosynth.io.paths import input_file
    from chaosynth.io.video import read_video

    p = input_file(path, folder_ok=True)
    clip = read_video(p, gray=gray)
    info_notes(clip.notes, quiet)
    res = analyse(
        clip.frames,
        source=p,
        fps=clip.fps,
        max_lag=max_lag,
        max_dim=max_dim,
        dim_method=dim_method,
        pixel=_parse_pixel(pixel) if pixel is not None else None,
        with_attractor=plot is not None,
        on_stage=lambda m: info(m, quiet),
    )
    summary, est = res.summary, res.estimate
    t, (h, w, c) = summary["frames"], summary["size"]
    pix, note = summary["pixel"], res.note
    arow, acol = pix["row"], pix["col"]
    if plot is not None:
        from chaosynth.plots_video import PixelCurves, plot_video_analysis

        if res.attractor is None:
            info(f"note: no attractor panel: {res.attractor_note}", quiet)
        chans, active = res.pixel["channels"], ~est.constant

        def curve(arr, k):
            return None if arr is None else arr[k]

        curves = PixelCurves(
            arow,
            acol,
            res.pixel["labels"],
            [curve(est.mi, k) for k in chans],
            [curve(est.dim_curve, k) for k in chans],
            [int(est.lags[k]) for k in chans],
            [int(est.dims[k]) for k in chans],
            [bool(est.constant[k]) for k in chans],
        )
        colour = "" if c == 1 else " (maps: median over R, G, B)"
        plot_video_analysis(plot, lag_map=res.lag_map, dim_map=res.dim_map, constant_map=res.constant_map,
                            frame_hw=(h, w), lag_values=est.lags[active], dim_values=est.dims[active], pixel=curves,
                            dim_method=dim_method, attractor=res.attractor,
                            title=f"{p.name}: {t} frames {w}x{h}{' grey' if c == 1 else ' colour'}{colour}",
                            subsample_note=note)  # fmt: skip
        summary["plot"] = str(plot)
    if as_json:
        emit_json(summary)
        return
    analysed = summary["analysed"]["channels"]
    for key, name in (("lag", "delay τ (frames)"), ("dim", "dimension d")):
        s = summary[key]
        hist = ", ".join(f"{k}:{v}" for k, v in s["histogram"].items())
        if s["median"] is None:
            click.echo(f"{name:<17} none: every analysed channel is constant")
            continue
        click.echo(f"{name:<17} min {s['min']}  median {s['median']:g}  max {s['max']}   histogram {hist}")
    click.echo(f"constant channels {summary['constant_channels']} of {analysed}")
    for ch in pix["channels"]:
        click.echo(
            f"pixel ({arow},{acol}) {ch['channel']}: τ {ch['lag']} ({ch['lag_rule']}), d {ch['dim']} ({ch['dim_rule']})"
        )
    if note:
        click.echo(f"note: {note}")
    if plot is not None:
        info(f"wrote {plot}", quiet)
