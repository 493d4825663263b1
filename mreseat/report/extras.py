"""What a caller adds to a report besides its runs: tables and pictures made elsewhere.

``mreseat demo`` adds the thesis's side-by-side tables (chapters 3-5, from
:class:`mreseat_core.comparison.ComparisonRow` lists) and the figures it writes to
``out/figures/``; ``mreseat report`` adds none.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from mreseat_core.comparison import ComparisonRow

__all__ = ["ExtraFigure", "ExtraTable", "Extras", "rows_table"]


@dataclass(frozen=True, slots=True)
class ExtraTable:
    """A titled table of text cells (the first row of ``rows`` is not a header)."""

    title: str
    headers: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""


@dataclass(frozen=True, slots=True)
class ExtraFigure:
    """A PNG picture from a file."""

    title: str
    path: Path


@dataclass(frozen=True, slots=True)
class Extras:
    """Sections appended to a report: a summary list, tables and figures."""

    heading: str = ""
    summary: tuple[str, ...] = ()
    tables: tuple[ExtraTable, ...] = ()
    figures: tuple[ExtraFigure, ...] = field(default_factory=tuple)


def _cell(value: object) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def rows_table(title: str, rows: Sequence[ComparisonRow], note: str = "") -> ExtraTable:
    """Comparison rows (thesis | ours | difference) as a table."""
    cells = []
    for row in rows:
        diff = "-" if row.rel_diff is None else f"{100 * row.rel_diff:+.2f} %"
        cells.append((row.case, row.quantity, row.unit, _cell(row.thesis), _cell(row.ours), diff))
    return ExtraTable(title, ("case", "quantity", "unit", "thesis", "ours", "difference"),
                      tuple(cells), note)
