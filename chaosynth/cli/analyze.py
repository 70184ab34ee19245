"""``chaosynth analyze``: lag and dimension of every channel, with the rule that chose them."""

from __future__ import annotations

from pathlib import Path

import click

from chaosynth.analysis import analyze_series
from chaosynth.cli.common import (
    is_video,
    load_for_model,
    resolve_select,
    select_option,
    selection_line,
    tune_kh_option,
)
from chaosynth.cli.options import emit_json, info, json_option, quiet_option
from chaosynth.errors import InputError


@click.command("analyze")
@click.argument("input", type=click.Path())
@click.option("--max-lag", type=click.IntRange(min=2), default=None, help="Largest lag tried (default min(100, T/4)).")
@click.option("--max-dim", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--dim-method", type=click.Choice(["fnn", "cao"]), default="fnn", show_default=True)
@click.option(
    "--plot",
    type=click.Path(dir_okay=False),
    default=None,
    help="PNG of the MI and dimension curves and the attractor.",
)
@click.option(
    "--pixel", default=None, help="Video: pixel 'ROW,COL' whose curves are plotted (default: the most active)."
)
@click.option("--gray", is_flag=True, help="Video: analyse the grey-level clip.")
@click.option("--force", is_flag=True, help="Overwrite an existing --plot file.")
@select_option
@tune_kh_option
@quiet_option
@json_option
def command(
    input: str,
    max_lag: int | None,
    max_dim: int,
    dim_method: str,
    plot: str | None,
    pixel: str | None,
    gray: bool,
    force: bool,
    select: str | None,
    tune_kh: bool,
    quiet: bool,
    as_json: bool,
) -> None:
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

        analyze_video(
            p,
            max_lag=max_lag,
            max_dim=max_dim,
            dim_method=dim_method,
            plot=plot,
            pixel=pixel,
            gray=gray,
            quiet=quiet,
            as_json=as_json,
        )
        return
    s, _ = load_for_model(input)
    t = s.values.shape[0]
    res = analyze_series(
        s.values,
        names=s.names,
        source=input,
        max_lag=max_lag,
        max_dim=max_dim,
        dim_method=dim_method,
        select=resolve_select(select, fixed=False, n_samples=t),
        tune_kh=tune_kh,
        on_stage=lambda m: info(m, quiet),
    )
    out, est, sel = res.summary, res.estimate, res.selection
    chans = out["channels"]
    if plot is not None:
        from chaosynth.plots import plot_series_analysis

        plot_series_analysis(plot, s.values, est, names=s.names)
    if as_json:
        out["plot"] = plot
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
