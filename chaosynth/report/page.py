"""``report.html`` of the ``evaluate --report`` folder: the summary table, the notes, the pictures, the clips.

Everything is linked relatively, so the page opens from the file system with no server.
"""

from __future__ import annotations

import html
import math

__all__: list[str] = []  # private helpers of chaosynth.report.folder

_BETTER = {"MSE": min, "ang": min, "pos": min, "NRMSE": min, "PSNR": max, "SSIM": max, "valid": max}


def _best_cells(cols, rows) -> set[tuple[int, int]]:
    """(row, col) of the best held-out and in-sample value per column."""
    best: set[tuple[int, int]] = set()
    for j, (group, header) in enumerate(cols):
        if group not in ("held-out", "in-sample"):
            continue
        rule = _BETTER.get(header.split("@")[0])
        if rule is None:
            continue
        vals = []
        for i, r in enumerate(rows):
            try:
                v = float(r[j])
            except ValueError:
                continue
            if math.isfinite(v):
                vals.append((v, i))
        if vals:
            target = rule(v for v, _ in vals)
            best.update((i, j) for v, i in vals if v == target)
    return best


def _table_html(summary: dict) -> str:
    from chaosynth.evaluate import table

    cols, rows = table(summary)
    best = _best_cells(cols, rows)
    head1, i = [], 0
    while i < len(cols):
        g = cols[i][0]
        j = i
        while j < len(cols) and cols[j][0] == g:
            j += 1
        head1.append(f'<th colspan="{j - i}" class="group">{html.escape(g)}</th>')
        i = j
    head2 = "".join(f"<th>{html.escape(h)}</th>" for _, h in cols)
    body = []
    for r, row in enumerate(rows):
        cells = []
        for c, v in enumerate(row):
            txt = html.escape(v)
            cells.append(f"<td><b>{txt}</b></td>" if (r, c) in best else f"<td>{txt}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f'<table><thead><tr>{"".join(head1)}</tr><tr>{head2}</tr></thead>'
            f'<tbody>{"".join(body)}</tbody></table>')  # fmt: skip


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:2em;max-width:1400px;color:#222}
table{border-collapse:collapse;font-size:13px;margin:1em 0}
th,td{border:1px solid #ccc;padding:3px 7px;text-align:right}
td:first-child,th:first-child{text-align:left}
th.group{background:#eef}
tbody tr:nth-child(even){background:#f7f7f7}
figure{margin:1.5em 0}
figcaption{font-size:13px;color:#555}
img{max-width:100%}
code{background:#f3f3f3;padding:1px 4px}
.notes li{font-size:13px;margin:.3em 0}
"""


def _page(title: str, summary: dict, pictures: list[tuple[str, str]], clips: dict) -> str:
    from chaosynth.evaluate import COLUMN_NOTES

    kind = summary["kind"]
    esc = html.escape
    facts = [
        f"input <code>{esc(str(summary.get('input', title)))}</code> ({kind})",
        f"{summary['frames']} frames; held-out: trained on the first {summary['train_frames']} "
        f"(fraction {summary['train_fraction']:g}), {summary['test_frames']} predicted",
        f"long synthesis: {summary['long_frames']} frames",
        f"in-sample: synthesized from frame {summary['in_sample_start']}, {summary['in_sample_frames']} frames "
        "compared with the source",
    ]
    if summary.get("size"):
        h, w, c = summary["size"]
        facts.insert(1, f"evaluated frames {w}x{h}, {c} channel(s)")
    for p in summary.get("preprocessing") or []:
        facts.append(f"preprocessing: {esc(p)}")
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>chaosynth evaluate: {esc(title)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>chaosynth evaluate: {esc(title)}</h1>",
        "<ul>" + "".join(f"<li>{f}</li>" for f in facts) + "</ul>",
        "<h2>Summary</h2>",
        _table_html(summary),
        "<p>Bold: best held-out / in-sample value in its column.  In-sample figures reward copying: "
        "a copy of the input scores 0.</p>",
        '<ul class="notes">' + "".join(f"<li>{esc(n)}</li>" for n in COLUMN_NOTES[kind]) + "</ul>",
    ]
    errors = summary.get("errors") or {}
    if errors:
        parts.append(
            "<h3>Failures</h3><ul>"
            + "".join(f"<li>{esc(m)} {esc(s)}: {esc(msg)}</li>" for m, d in errors.items() for s, msg in d.items())
            + "</ul>"
        )
    if pictures:
        parts.append("<h2>Pictures</h2>")
        for caption, name in pictures:
            parts.append(
                f'<figure><a href="{esc(name)}"><img src="{esc(name)}" alt="{esc(caption)}"></a>'
                f"<figcaption>{esc(caption)}</figcaption></figure>"
            )
    what = {
        "heldout": "Held-out continuation: the true frames (first tile) and each method",
        "long": "Long synthesis: the source looped (first tile) and each method's output, source first "
        "(orange label: synthesized frames)",
    }
    if clips:
        parts.append("<h2>Clips</h2>")
        for key, c in clips.items():
            note = f" (GIF: every {c['gif_step']}th frame)" if c["gif_step"] > 1 else ""
            parts.append(
                f'<figure><img src="{c["gif"]}" alt="{esc(what[key])}">'
                f'<figcaption>{esc(what[key])}{note}. Full clip: <a href="{c["mp4"]}">{c["mp4"]}</a>'
                f"</figcaption></figure>"
            )
    parts.append('<p>All figures: <a href="summary.json">summary.json</a>.</p></body></html>')
    return "\n".join(parts)
