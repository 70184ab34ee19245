"""``chaosynth analyze``: lag and dimension of every channel, with the rule that chose them."""

from __future__ import annotations

from pathlib import Path

import click

from chaosynth import presets
from chaosynth.cli.common import (
    is_video,
    load_for_model,
    resolve_select,
    select_option,
    selection_line,
    tune_kh_option,
)
from chaosynth.cli.options import emit_json, info, json_option, quiet_option
from chaosynth.embedding import estimate_embedding
from chaosynth.embedding.estimate import default_max_lag
from chaosynth.errors import InputError


@click.command("analyze")
@click.argument("input", type=click.Path())
@click.option("--max-lag", type=click.IntRange(min=2), default=None, help="Largest lag tried (default min(100, T/4)).")
@click.option("--max-dim", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--dim-method", type=click.Choice(["fnn", "cao"]), default="fnn", show_default=True)
@click.option("--plot", type=click.Path(dir_okay=False), default=None, help="PNG of the MI and dimension curves and the attractor.")
@click.option("--pixel", default=None, help="Video: pixel 'ROW,COL' whose curves are plotted (default: the most active).")
@click.option("--gray", is_flag=True, help="Video: analyse the grey-level clip.")
@click.option("--force", is_flag=True, help="Overwrite an existing --plot file.")
@select_option
@tune_kh_option
@quiet_option
@json_option
def command(input, max_lag, max_dim, dim_method, plot, pixel, gray, force, select, tune_kh, quiet, as_json):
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
    if is_video(p):
        if select == "skill":
            raise InputError("--select skill is for series; a video's pixels use mutual information and FNN")
        from chaosynth.cli.analyze_video import analyze_video

        analyze_video(p, max_lag=max_lag, max_dim=max_dim, dim_method=dim_method, plot=plot, pixel=pixel,
                      gray=gray, quiet=quiet, as_json=as_json)
        return
    s, _ = load_for_model(input)
    x = s.values
    t = x.shape[0]
    ml = default_max_lag(t) if max_lag is None else max_lag
    if ml > t - 3:
        raise InputError(f"{p.name}: --max-lag {ml} is too large for {t} samples (at most {t - 3})")
    est = estimate_embedding(x, max_lag=ml, max_dim=max_dim, dim_method=dim_method)
    select = resolve_select(select, fixed=False, n_samples=t)
    sel = None
    if select == "skill":
        from chaosynth.embedding.skill import select_by_skill

        info("choosing lag and dimension by held-out forecast skill...", quiet)
        opts = presets.SERIES_PARAMS.build().model_options()
        sel = select_by_skill(x, estimate=est, tune_kh=tune_kh, max_dim=max_dim, model_options=opts)
    chans = [
        {"name": n, "lag": int(l), "dim": int(d), "lag_rule": lr, "dim_rule": dr, "constant": bool(c)}
        for n, l, d, lr, dr, c in zip(s.names, est.lags, est.dims, est.lag_rules, est.dim_rules, est.constant)
    ]
    if sel is not None:
        for ch, l, d in zip(chans, sel.estimate.lags, sel.estimate.dims):
            ch["skill_lag"], ch["skill_dim"] = int(l), int(d)
    if plot is not None:
        from chaosynth.plots import plot_series_analysis

        plot_series_analysis(plot, x, est, names=s.names)
    if as_json:
        out = {"input": str(input), "n_samples": t, "max_lag": ml, "max_dim": max_dim,
               "dim_method": dim_method, "select": select, "channels": chans, "plot": plot}
        if sel is not None:
            out["selection"] = sel.summary()
        emit_json(out)
        return
    w = max(8, max(len(c["name"]) for c in chans))
    extra = "  skill lag  skill dim" if sel is not None else ""
    click.echo(f"{'channel':<{w}}  {'lag':>4}  {'lag rule':<14} {'dim':>4}  {'dim rule':<14}{extra}".rstrip())
    for c in chans:
        line = f"{c['name']:<{w}}  {c['lag']:>4}  {c['lag_rule']:<14} {c['dim']:>4}  {c['dim_rule']:<14}"
        if sel is not None:
            line += f"  {c['skill_lag']:>9}  {c['skill_dim']:>9}"
        click.echo(line.rstrip())
    if sel is not None:
        click.echo(selection_line(sel))
    if plot is not None:
        info(f"wrote {plot}", quiet)
