"""The one-table summary of an evaluation: columns per kind of input, plain-text layout, footnotes."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["COLUMN_NOTES", "format_table", "table"]


#: One method's entry of a summary: its ``heldout``, ``long`` and ``in_sample`` sections (each a dict, or
#: None when the method has none).
Entry = Mapping[str, Any]
#: A column's cell: the text shown for one method's entry.
Getter = Callable[[Entry], str]
#: A column: (group, header, getter).
Column = tuple[str, str, Getter]


def _fmt(x: float | None, spec: str = ".1f") -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "inf" if x > 0 else "-inf"
    return format(x, spec)


def _ratio(a: float, b: float) -> float:
    from chaosynth.metrics._common import _ratio

    return _ratio(a, b)


def _g(entry: Any, *path: str) -> Any:
    for p in path:
        if entry is None:
            return None
        entry = entry.get(p) if isinstance(entry, dict) else None
    return entry


def _cell(section: str, *path: str, spec: str = ".1f", percent: bool = False) -> Getter:
    """The getter of a column showing ``entry[section][path...]`` formatted with ``spec`` ("-" if absent).

    ``percent`` shows 100 times the value.
    """

    def get(e: Entry) -> str:
        v = _g(e[section], *path)
        return _fmt(None if v is None else 100 * v if percent else v, spec)

    return get


def _columns(kind: str) -> list[Column]:
    """(group, header, getter) of each table column, per kind of input."""
    H, L, S = "held-out", "long", "in-sample"
    cols: list[Column]
    if kind == "video":
        cols = [(H, f"MSE@{h}", _cell("heldout", "mse", h)) for h in ("1", "5", "10", "25", "all")]
        cols += [
            (H, "PSNR@all", _cell("heldout", "psnr", "all", spec=".2f")),
            (H, "SSIM@10", _cell("heldout", "ssim", "10", spec=".3f")),
            (H, "SSIM@all", _cell("heldout", "ssim", "all", spec=".3f")),
            (H, "valid", _cell("heldout", "valid_time", spec="d")),
        ]
    elif kind == "mocap":
        cols = [(H, f"ang@{h}", _cell("heldout", "angle_deg", h, spec=".2f")) for h in ("1", "10", "60", "all")]
        cols += [(H, f"pos@{h}", _cell("heldout", "position_cm", h, spec=".2f")) for h in ("10", "60", "all")]
        cols += [(H, "valid", _cell("heldout", "valid_time", spec="d"))]
    else:
        cols = [
            (H, f"NRMSE@{h}", _cell("heldout", "nrmse", h, spec=".3f")) for h in ("1", "10", "25", "50", "100", "all")
        ]
        cols += [(H, "valid", _cell("heldout", "valid_time", spec="d"))]

    def std_range(e: Entry) -> str:
        lo, hi = _g(e["long"], "std_ratio_min"), _g(e["long"], "std_ratio_max")
        return "-" if lo is None else f"{lo:.2f}-{hi:.2f}"

    if kind == "mocap":

        def rel(key: str, src: str) -> Getter:
            def get(e: Entry) -> str:
                a, b = _g(e["long"], key), _g(e["long"], src)
                return "-" if a is None or b is None else _fmt(_ratio(a, b), ".2f")

            return get

        cols += [
            (L, "gait%", _cell("long", "gait_period_worst_rel", spec=".1f", percent=True)),
            (L, "std", std_range),
            (L, "speed%", _cell("long", "forward_speed_worst_rel", spec=".1f", percent=True)),
            (L, "jump×", rel("jump_synth_cm", "jump_source_cm")),
            (L, "skate×", rel("skating_synth", "skating_source")),
            (L, "copy%", _cell("long", "near_copy_fraction", spec=".0f", percent=True)),
            (L, "spec×", _cell("long", "spectrum_ratio", spec=".2f")),
            (S, "ang", _cell("in_sample", "angle_deg", spec=".2f")),
            (S, "pos", _cell("in_sample", "position_cm", spec=".2f")),
        ]
        return cols
    cols += [
        (L, "std", std_range),
        (L, "drift", _cell("long", "mean_drift_max", spec=".2f")),
        (L, "sat%", _cell("long", "saturation_excess", spec="+.1f", percent=True)),
    ]
    if kind == "video":

        def worst_first(e: Entry) -> str:
            g = _g(e["long"], "grain_first")
            g = [x for x in g if x is not None] if g else []
            return _fmt(max(g, key=lambda x: abs(x - 1.0)), ".2f") if g else "-"

        cols += [
            (L, "seam±", _cell("long", "seam_ratio_change", spec="+.2f")),
            (L, "jumps", _cell("long", "jump_count_above_max", spec="d")),
            (L, "grain", _cell("long", "grain", spec=".2f")),
            (L, "grain1-5", worst_first),
            (L, "seam×", _cell("long", "seam_score", spec=".2f")),
            (L, "edges×", _cell("long", "straight_edges", spec=".2f")),
            (L, "struct", _cell("long", "structure_ratio", spec=".2f")),
            (L, "colour%", _cell("long", "off_palette", spec=".2f", percent=True)),
        ]
    cols += [
        (L, "copy%", _cell("long", "near_copy_fraction", spec=".0f", percent=True)),
        (L, "spec×", _cell("long", "spectrum_ratio", spec=".2f")),
        (L, "hist×", _cell("long", "histogram_ratio", spec=".2f")),
    ]
    if kind == "video":
        cols += [(S, "MSE", _cell("in_sample", "mse"))]
    else:
        cols += [(S, "NRMSE", _cell("in_sample", "nrmse", spec=".3f"))]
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
        "stands out; wanted <= 1.2); edges× = straight, axis-aligned edge runs in single frames (the sides "
        "of rectangular pieces) over the source's, the worse of rows and columns (1 = as many as the source); "
        "struct = median SSIM of a synthesized frame to its most similar source "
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
