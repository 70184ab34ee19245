"""``chaosynth analyze``: lag and dimension of every channel, with the rule that chose them."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from chaosynth.cli.options import emit_json, info, json_option, quiet_option
from chaosynth.embedding import estimate_embedding
from chaosynth.embedding.estimate import default_max_lag
from chaosynth.errors import InputError

VIDEO_SUFFIXES = (".avi", ".mp4", ".mkv", ".mov", ".gif", ".webm")


@click.command("analyze")
@click.argument("input", type=click.Path())
@click.option("--max-lag", type=click.IntRange(min=2), default=None, help="Largest lag tried (default min(100, T/4)).")
@click.option("--max-dim", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--dim-method", type=click.Choice(["fnn", "cao"]), default="fnn", show_default=True)
@click.option("--plot", type=click.Path(dir_okay=False), default=None, help="PNG of the MI and dimension curves and the attractor.")
@click.option("--pixel", default=None, help="Video: pixel 'ROW,COL' whose curves are plotted (default: the most active).")
@click.option("--gray", is_flag=True, help="Video: analyse the grey-level clip.")
@click.option("--force", is_flag=True, help="Overwrite an existing --plot file.")
@quiet_option
@json_option
def command(input, max_lag, max_dim, dim_method, plot, pixel, gray, force, quiet, as_json):
    """Estimate the delay and embedding dimension of every channel of INPUT.

    INPUT is a series (CSV, NPY, text) or a video; for a video every pixel is a
    channel and --plot draws maps of the chosen lag and dimension per pixel.
    """
    from chaosynth.io.atomic import check_output

    if plot is not None:
        check_output(plot, force=force, inputs=[input])
        if Path(plot).suffix.lower() != ".png":
            raise InputError(f"--plot {plot}: must be a .png file")
    p = Path(input)
    if p.suffix.lower() in VIDEO_SUFFIXES or p.is_dir():
        from chaosynth.cli.analyze_video import analyze_video

        analyze_video(p, max_lag=max_lag, max_dim=max_dim, dim_method=dim_method, plot=plot, pixel=pixel,
                      gray=gray, quiet=quiet, as_json=as_json)
        return
    from chaosynth.cli.series import load_for_model

    s, _ = load_for_model(input)
    x = s.values
    t = x.shape[0]
    ml = default_max_lag(t) if max_lag is None else max_lag
    if ml > t - 3:
        raise InputError(f"{p.name}: --max-lag {ml} is too large for {t} samples (at most {t - 3})")
    est = estimate_embedding(x, max_lag=ml, max_dim=max_dim, dim_method=dim_method)
    chans = [
        {"name": n, "lag": int(l), "dim": int(d), "lag_rule": lr, "dim_rule": dr, "constant": bool(c)}
        for n, l, d, lr, dr, c in zip(s.names, est.lags, est.dims, est.lag_rules, est.dim_rules, est.constant)
    ]
    if plot is not None:
        from chaosynth.plots import plot_series_analysis

        plot_series_analysis(plot, x, est, names=s.names)
    if as_json:
        emit_json({"input": str(input), "n_samples": t, "max_lag": ml, "max_dim": max_dim,
                   "dim_method": dim_method, "channels": chans, "plot": plot})
        return
    w = max(8, max(len(c["name"]) for c in chans))
    click.echo(f"{'channel':<{w}}  {'lag':>4}  {'lag rule':<14} {'dim':>4}  dim rule")
    for c in chans:
        click.echo(f"{c['name']:<{w}}  {c['lag']:>4}  {c['lag_rule']:<14} {c['dim']:>4}  {c['dim_rule']}")
    if plot is not None:
        info(f"wrote {plot}", quiet)
