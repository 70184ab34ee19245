"""The one-table summary of an evaluation: columns per kind of input, plain-text layout, footnotes."""

from __future__ import annotations

import math

__all__ = ["COLUMN_NOTES", "format_table", "table"]


def _fmt(x, spec: str = ".1f") -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "inf" if x > 0 else "-inf"
    return format(x, spec)


def _ratio(a, b):
    from chaosynth.metrics import _ratio

    return _ratio(a, b)


def _g(entry, *path):
    for p in path:
        if entry is None:
            return None
        entry = entry.get(p) if isinstance(entry, dict) else None
    return entry


def _columns(kind: str):
    """(group, header, getter) of each table column, per kind of input."""
    H, L, S = "held-out", "long", "in-sample"
    if kind == "video":
        cols = [(H, f"MSE@{h}", lambda e, h=h: _fmt(_g(e["heldout"], "mse", h))) for h in ("1", "5", "10", "25", "all")]
        cols += [
            (H, "PSNR@all", lambda e: _fmt(_g(e["heldout"], "psnr", "all"), ".2f")),
            (H, "SSIM@10", lambda e: _fmt(_g(e["heldout"], "ssim", "10"), ".3f")),
            (H, "SSIM@all", lambda e: _fmt(_g(e["heldout"], "ssim", "all"), ".3f")),
            (H, "valid", lambda e: _fmt(_g(e["heldout"], "valid_time"), "d")),
        ]
    elif kind == "mocap":
        cols = [(H, f"ang@{h}", lambda e, h=h: _fmt(_g(e["heldout"], "angle_deg", h), ".2f")) for h in ("1", "10", "60", "all")]
        cols += [(H, f"pos@{h}", lambda e, h=h: _fmt(_g(e["heldout"], "position_cm", h), ".2f")) for h in ("10", "60", "all")]
        cols += [(H, "valid", lambda e: _fmt(_g(e["heldout"], "valid_time"), "d"))]
    else:
        cols = [(H, f"NRMSE@{h}", lambda e, h=h: _fmt(_g(e["heldout"], "nrmse", h), ".3f"))
                for h in ("1", "10", "25", "50", "100", "all")]
        cols += [(H, "valid", lambda e: _fmt(_g(e["heldout"], "valid_time"), "d"))]

    def std_range(e):
        lo, hi = _g(e["long"], "std_ratio_min"), _g(e["long"], "std_ratio_max")
        return "-" if lo is None else f"{lo:.2f}-{hi:.2f}"

    if kind == "mocap":
        def rel(key, src):
            def get(e):
                a, b = _g(e["long"], key), _g(e["long"], src)
                return "-" if a is None or b is None else _fmt(_ratio(a, b), ".2f")
            return get

        cols += [
            (L, "gait%", lambda e: _fmt(None if _g(e["long"], "gait_period_worst_rel") is None
                                        else 100 * _g(e["long"], "gait_period_worst_rel"), ".1f")),
            (L, "std", std_range),
            (L, "speed%", lambda e: _fmt(None if _g(e["long"], "forward_speed_worst_rel") is None
                                         else 100 * _g(e["long"], "forward_speed_worst_rel"), ".1f")),
            (L, "jump×", rel("jump_synth_cm", "jump_source_cm")),
            (L, "skate×", rel("skating_synth", "skating_source")),
            (L, "copy%", lambda e: _fmt(None if _g(e["long"], "near_copy_fraction") is None
                                        else 100 * _g(e["long"], "near_copy_fraction"), ".0f")),
            (L, "spec×", lambda e: _fmt(_g(e["long"], "spectrum_ratio"), ".2f")),
            (S, "ang", lambda e: _fmt(_g(e["in_sample"], "angle_deg"), ".2f")),
            (S, "pos", lambda e: _fmt(_g(e["in_sample"], "position_cm"), ".2f")),
        ]
        return cols
    cols += [
        (L, "std", std_range),
        (L, "drift", lambda e: _fmt(_g(e["long"], "mean_drift_max"), ".2f")),
        (L, "sat%", lambda e: _fmt(None if _g(e["long"], "saturation_excess") is None
                                   else 100 * _g(e["long"], "saturation_excess"), "+.1f")),
    ]
    if kind == "video":
        def worst_first(e):
            g = _g(e["long"], "grain_first")
            g = [x for x in g if x is not None] if g else []
            return _fmt(max(g, key=lambda x: abs(x - 1.0)), ".2f") if g else "-"

        cols += [
            (L, "seam±", lambda e: _fmt(_g(e["long"], "seam_ratio_change"), "+.2f")),
            (L, "jumps", lambda e: _fmt(_g(e["long"], "jump_count_above_max"), "d")),
            (L, "grain", lambda e: _fmt(_g(e["long"], "grain"), ".2f")),
            (L, "grain1-5", worst_first),
            (L, "seam×", lambda e: _fmt(_g(e["long"], "seam_score"), ".2f")),
            (L, "struct", lambda e: _fmt(_g(e["long"], "structure_ratio"), ".2f")),
            (L, "colour%", lambda e: _fmt(None if _g(e["long"], "off_palette") is None
                                          else 100 * _g(e["long"], "off_palette"), ".2f")),
        ]
    cols += [
        (L, "copy%", lambda e: _fmt(None if _g(e["long"], "near_copy_fraction") is None
                                    else 100 * _g(e["long"], "near_copy_fraction"), ".0f")),
        (L, "spec×", lambda e: _fmt(_g(e["long"], "spectrum_ratio"), ".2f")),
        (L, "hist×", lambda e: _fmt(_g(e["long"], "histogram_ratio"), ".2f")),
    ]
    if kind == "video":
        cols += [(S, "MSE", lambda e: _fmt(_g(e["in_sample"], "mse")))]
    else:
        cols += [(S, "NRMSE", lambda e: _fmt(_g(e["in_sample"], "nrmse"), ".3f"))]
    return cols


#: What each column means, for table footnotes (CLI and HTML report).
COLUMN_NOTES = {
    "video": [
        "held-out MSE@h: mean squared error (0-255 scale) over the first h forecast frames; "
        "PSNR in dB; SSIM mean over frames; valid: leading frames with RMSE below 0.5 of the truth's temporal std",
        "long std: range over windows of the temporal std relative to the source (1 = as lively); "
        "drift: largest windowed mean shift in source temporal sigmas; sat%: extra share of pixels at 0/255; "
        "seam±: relative change of the gradient across patch borders (0 = no grid); jumps: frame-to-frame "
        "changes larger than any in the source; copy%: frames that are near-copies of a source frame; "
        "spec×/hist×: spectrum/histogram distance over the source-halves distance (1 = as close as the "
        "source is to itself)",
        "long appearance: grain = mean spatial gradient of the synthesized frames over the source's (1 = as "
        "sharp; wanted 0.9-1.1), grain1-5 = the one of the first 5 synthesized frames farthest from 1; seam× = "
        "worst column or row of the gradient profile over the median one, relative to the source (1 = no line "
        "stands out; wanted <= 1.2); struct = median SSIM of a synthesized frame to its most similar source "
        "frame over the same for source frames (|dt| > 2; wanted >= 0.9); colour% = synthesized pixels in "
        "CIELAB chroma bins the source never uses (wanted <= 0.5)",
        "in-sample MSE: synthesized from an early training frame against the source (the paper's Tables 1-2); "
        "copying the input scores 0",
    ],
    "mocap": [
        "held-out ang@h: mean absolute joint-angle error (degrees, moving bone channels) over the first h "
        "frames (120 fps: 60 = 0.5 s); pos@h: mean root-relative joint-position error (cm); valid: leading "
        "frames with joint-position RMSE below 0.5 of the truth's spread",
        "long gait%: worst relative error of the stride period (whole continuation and per window); std: range "
        "of per-channel windowed std over the source's; speed%: worst windowed forward-speed error; jump×/skate×: "
        "largest joint jump / foot skating over the source's; copy%: near-copies of source poses; spec×: "
        "spectrum distance over the source-halves distance",
        "in-sample ang/pos: from an early training frame against the source; copying the input scores 0",
    ],
    "series": [
        "held-out NRMSE@h: RMSE over the first h steps / the held-out truth's std (1 = no better than its mean); "
        "valid: leading steps with error below 0.5 of that std",
        "long: as for videos with each channel's source range mapped to 0..255 (sat% = values at or beyond the "
        "source's extremes)",
        "in-sample NRMSE: from an early training step against the source; copying the input scores 0",
    ],
}


def table(summary: dict) -> tuple[list[tuple[str, str]], list[list[str]]]:
    """Columns ``[(group, header)]`` and rows (method first) of the one-table summary."""
    kind = summary["kind"]
    cols = _columns(kind)
    rows = []
    for name in summary["methods"]:
        e = {sec: summary[sec].get(name) for sec in ("heldout", "long", "in_sample")}
        rows.append([name] + [get(e) for _, _, get in cols])
    return [("", "method")] + [(g, hd) for g, hd, _ in cols], rows


def format_table(summary: dict) -> str:
    """The table as aligned plain text (group names over their columns)."""
    cols, rows = table(summary)
    widths = [max(len(hd), *(len(r[i]) for r in rows)) for i, (_, hd) in enumerate(cols)]
    groups = []
    i = 0
    while i < len(cols):
        g = cols[i][0]
        j = i
        while j < len(cols) and cols[j][0] == g:
            j += 1
        span = sum(widths[i:j]) + 2 * (j - i - 1)
        groups.append(g.center(span, "-") if g else " " * span)
        i = j
    out = ["  ".join(groups).rstrip()]
    out.append("  ".join(hd.rjust(widths[k]) if k else hd.ljust(widths[k]) for k, (_, hd) in enumerate(cols)))
    for r in rows:
        out.append("  ".join(v.rjust(widths[k]) if k else v.ljust(widths[k]) for k, v in enumerate(r)))
    return "\n".join(out)
