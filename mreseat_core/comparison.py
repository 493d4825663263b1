"""Side-by-side comparison rows with the thesis: one machine-readable form for every table.

Every command that compares with the thesis prints these rows as a text table, or
with ``--json`` as a list of objects::

    {"table": "3.5", "case": "1997 case 1", "quantity": "damping_n_s_per_m",
     "unit": "N s/m", "thesis": 326.18, "ours": 326.0, "rel_diff": -0.00055}

``thesis`` and ``rel_diff`` are ``null`` where the thesis gives no value.
``rel_diff = (ours - thesis) / |thesis|``. Quantity names are stable and listed in
``docs/quantities.md``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from typing import TextIO

__all__ = ["ComparisonRow", "format_rows", "rows_to_json", "write_rows"]


@dataclass(frozen=True, slots=True)
class ComparisonRow:
    """One reproduced number beside the thesis's."""

    table: str
    case: str
    quantity: str
    unit: str
    thesis: float | None
    ours: float

    @property
    def rel_diff(self) -> float | None:
        """``(ours - thesis) / |thesis|``, or None without a thesis value (or thesis = 0)."""
        if self.thesis is None or self.thesis == 0 or not math.isfinite(self.ours):
            return None
        return (self.ours - self.thesis) / abs(self.thesis)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready mapping including ``rel_diff``."""
        data = asdict(self)
        data["rel_diff"] = self.rel_diff
        return data


def rows_to_json(rows: Iterable[ComparisonRow]) -> str:
    """The rows as one JSON document (a list of objects)."""
    return json.dumps([row.to_dict() for row in rows], indent=2)


def _fmt(value: float | None) -> str:
    if value is None:
        return "-"
    if value != 0 and (abs(value) >= 1e5 or abs(value) < 1e-3):
        return f"{value:.4g}"
    return f"{value:.4f}".rstrip("0").rstrip(".") if abs(value) < 100 else f"{value:.2f}"


def format_rows(rows: Sequence[ComparisonRow]) -> str:
    """A text table ``table | case | quantity | unit | thesis | ours | difference``."""
    header = ("table", "case", "quantity", "unit", "thesis", "ours", "difference")
    body = [
        (
            row.table,
            row.case,
            row.quantity,
            row.unit,
            _fmt(row.thesis),
            _fmt(row.ours),
            "-" if row.rel_diff is None else f"{100 * row.rel_diff:+.2f} %",
        )
        for row in rows
    ]
    widths = [max(len(line[i]) for line in [header, *body]) for i in range(len(header))]
    lines = [" | ".join(cell.ljust(w) for cell, w in zip(line, widths, strict=True))
             for line in [header, *body]]
    lines.insert(1, "-+-".join("-" * w for w in widths))
    return "\n".join(lines)


def write_rows(rows: Sequence[ComparisonRow], *, as_json: bool, stream: TextIO) -> None:
    """Print ``rows`` to ``stream`` as JSON or as a text table."""
    stream.write((rows_to_json(rows) if as_json else format_rows(rows)) + "\n")
