"""The report as one self-contained HTML page (inline CSS, PNGs as base64 data URIs).

The page loads nothing: no script, no font, no stylesheet from anywhere else, so it opens
from a file with no network and can be mailed as it is. Every table is a ``<table
class="data">`` and every picture an ``<img>`` inside a ``<figure>``; the browser test
(``tests/test_report_browser.py``) checks each is laid out and decoded.
"""

from __future__ import annotations

import base64
import datetime as _dt
from html import escape

from mreseat.report.analysis import ReportContent
from mreseat.report.extras import Extras, ExtraTable
from mreseat.report.figures import Figure
from mreseat.report.tables import report_tables

__all__ = ["render_html"]

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;color:#1d2733;
background:#f6f7f9;line-height:1.4}
main{max-width:1180px;margin:0 auto;padding:1.2em 1.6em 3em}
h1{font-size:1.6em;margin:.2em 0}h2{font-size:1.25em;margin:1.6em 0 .5em;border-bottom:1px solid
#d5dae1;padding-bottom:.2em}
.sub{color:#5b6775;font-size:.9em}
nav{font-size:.9em;margin:.6em 0 1em}nav a{margin-right:1em;color:#2457a6}
.flags{border-radius:6px;padding:.6em 1em;margin:1em 0;border:1px solid}
.flags.bad{background:#fdecea;border-color:#e0a09a}.flags.ok{background:#eaf6ec;
border-color:#9fcca8}.flags ul{margin:.3em 0;padding-left:1.2em}
.lvl-ERROR{color:#a4161a;font-weight:600}.lvl-WARN{color:#9a5b00;font-weight:600}
.lvl-NOTE{color:#35506e}
.summary li{margin:.15em 0}
.tablewrap{overflow-x:auto}
table.data{border-collapse:collapse;font-size:.85em;background:#fff;margin:.3em 0}
table.data th,table.data td{border:1px solid #d5dae1;padding:.25em .5em;text-align:left;
vertical-align:top}
table.data th{background:#eef1f5}table.data td.num{text-align:right;
font-variant-numeric:tabular-nums}
.note{color:#5b6775;font-size:.82em;margin:.2em 0 .8em}
figure{background:#fff;border:1px solid #d5dae1;border-radius:6px;margin:1em 0;padding:.6em}
figure img{max-width:100%;height:auto;display:block;margin:0 auto}
figcaption{font-size:.85em;color:#3b4654;margin-top:.4em}
"""


def _is_number(text: str) -> bool:
    stripped = text.replace("%", "").replace("+", "").strip()
    try:
        float(stripped)
    except ValueError:
        return False
    return True


def _table(anchor: str, table: ExtraTable) -> str:
    head = "".join(f"<th>{escape(h)}</th>" for h in table.headers)
    body = "".join(
        "<tr>" + "".join(
            f'<td class="num">{escape(c)}</td>' if _is_number(c) else f"<td>{escape(c)}</td>"
            for c in row) + "</tr>"
        for row in table.rows)
    note = f'<p class="note">{escape(table.note)}</p>' if table.note else ""
    return (f'<h2 id="{escape(anchor)}">{escape(table.title)}</h2><div class="tablewrap">'
            f'<table class="data"><thead><tr>{head}</tr></thead><tbody>{body}</tbody>'
            f"</table></div>{note}")


def _figure(anchor: str, title: str, caption: str, png: bytes) -> str:
    data = base64.b64encode(png).decode("ascii")
    return (f'<figure id="{escape(anchor)}"><img alt="{escape(title)}" '
            f'src="data:image/png;base64,{data}"><figcaption><b>{escape(title)}.</b> '
            f"{escape(caption)}</figcaption></figure>")


def _flags(content: ReportContent) -> str:
    bad = [f for f in content.flags if f.level != "NOTE"]
    items = "".join(f'<li><span class="lvl-{f.level}">{f.level}</span> '
                    f"<b>{escape(f.run)}</b>: {escape(f.text)}</li>" for f in content.flags)
    if bad:
        title = f"{len(bad)} abnormal finding{'s' if len(bad) != 1 else ''}"
        return f'<section class="flags bad" id="flags"><b>{title}</b><ul>{items}</ul></section>'
    tail = f"<ul>{items}</ul>" if items else ""
    return (f'<section class="flags ok" id="flags"><b>No abnormal findings</b> (no WARN or '
            f"ERROR in /diagnostics, no lost or bad messages, MRE strain within its tested "
            f"range).{tail}</section>")


def render_html(content: ReportContent, figures: list[Figure], extras: Extras | None = None,
                *, title: str = "mreseat report") -> str:
    """The whole page as a string."""
    tables = report_tables(content)
    nav = [("flags", "Findings")] if content.runs else []
    nav += [(a, t.title.split(" (")[0]) for a, t in tables[:3]]
    nav += [("figures", "Figures")] if figures else []
    if any(a.startswith("diagnostics") for a, _ in tables):
        nav.append(("diagnostics", "Diagnostics"))
    if extras and (extras.tables or extras.figures or extras.summary):
        nav.append(("extras", extras.heading or "More"))
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{escape(title)}</title><style>{_CSS}</style></head><body><main>",
        f"<h1>{escape(title)}</h1>",
        f'<p class="sub">{len(content.runs)} run(s)'
        f"{': ' if content.runs else ''}{escape(', '.join(r.label for r in content.runs))}. "
        "Generated "
        f"{_dt.datetime.now(_dt.UTC).strftime('%Y-%m-%d %H:%M UTC')} by mreseat report.</p>",
        "<nav>" + "".join(f'<a href="#{a}">{escape(t)}</a>' for a, t in nav) + "</nav>",
        _flags(content) if content.runs else "",
    ]
    if extras and extras.summary:
        parts.append('<ul class="summary">' + "".join(f"<li>{escape(s)}</li>"
                                                      for s in extras.summary) + "</ul>")
    diag_open = False
    for anchor, table in tables:
        if anchor.startswith("diagnostics") and not diag_open:
            parts.append('<h2 id="figures">Figures</h2>')
            parts += [_figure(f.figure_id, f.title, f.caption, f.png) for f in figures]
            parts.append('<div id="diagnostics"></div>')
            diag_open = True
        parts.append(_table(anchor, table))
    if not diag_open and figures:
        parts.append('<h2 id="figures">Figures</h2>')
        parts += [_figure(f.figure_id, f.title, f.caption, f.png) for f in figures]
    if extras and (extras.tables or extras.figures):
        parts.append(f'<h2 id="extras">{escape(extras.heading or "More")}</h2>')
        parts += [_table(f"extra-table-{i}", t) for i, t in enumerate(extras.tables)]
        for i, fig in enumerate(extras.figures):
            parts.append(_figure(f"extra-figure-{i}", fig.title, fig.path.name,
                                 fig.path.read_bytes()))
    parts.append("</main></body></html>")
    return "\n".join(parts)
