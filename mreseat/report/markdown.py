"""The report's Markdown summary (``report.md``): the same tables, figures as PNG files.

Markdown viewers do not show base64 images reliably, so the figures are written beside the
file (``report_figures/<id>.png``) and linked.
"""

from __future__ import annotations

from mreseat.report.analysis import ReportContent
from mreseat.report.extras import Extras, ExtraTable
from mreseat.report.tables import report_tables

__all__ = ["render_markdown"]


def _escape(cell: str) -> str:
    return cell.replace("|", "\\|").replace("\n", " ")


def _table(table: ExtraTable) -> list[str]:
    lines = [f"## {table.title}", "",
             "| " + " | ".join(_escape(h) for h in table.headers) + " |",
             "|" + "---|" * len(table.headers)]
    lines += ["| " + " | ".join(_escape(c) for c in row) + " |" for row in table.rows]
    if table.note:
        lines += ["", f"_{table.note}_"]
    return [*lines, ""]


def render_markdown(content: ReportContent, figure_links: list[tuple[str, str]],
                    extras: Extras | None = None, *, title: str = "mreseat report") -> str:
    """The summary as Markdown; ``figure_links``: ``(title, relative path)`` per figure."""
    lines = [f"# {title}", ""]
    if content.runs:
        bad = [f for f in content.flags if f.level != "NOTE"]
        lines.append(f"**{len(bad)} abnormal finding(s).**" if bad
                     else "**No abnormal findings.**")
        lines += [f"- {f.level} {f.run}: {f.text}" for f in content.flags]
        lines.append("")
    if extras and extras.summary:
        lines += [f"- {s}" for s in extras.summary] + [""]
    for _, table in report_tables(content):
        lines += _table(table)
    if figure_links:
        lines += ["## Figures", ""]
        lines += [f"![{t}]({path})" for t, path in figure_links] + [""]
    if extras:
        for table in extras.tables:
            lines += _table(table)
        lines += [f"![{fig.title}]({fig.path.as_posix()})" for fig in extras.figures]
    return "\n".join(lines).rstrip() + "\n"
