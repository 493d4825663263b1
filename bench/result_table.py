"""The result table of the graph benchmarks: one row per figure, printed or as JSON.

A row is ``{"benchmark", "value", "unit", "target", "pass"}``; ``pass`` is None for a
figure without a target. The exit status is 1 when any target is missed.
"""

from __future__ import annotations

import json
from typing import Any

__all__ = ["ResultTable"]


class ResultTable:
    """Rows collected by :meth:`row`, written by :meth:`report`."""

    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []

    def row(self, name: str, value: float, unit: str, target: str, ok: bool | None) -> None:
        """One figure; ``ok`` is None when it has no target."""
        self.rows.append({"benchmark": name, "value": value, "unit": unit, "target": target,
                          "pass": ok})

    def passed(self) -> bool:
        """True when no row missed its target."""
        return all(r["pass"] is not False for r in self.rows)

    def report(self, *, as_json: bool) -> int:
        """Print the rows (a table, or one JSON document); 1 if a target was missed, else 0."""
        rows = self.rows
        if as_json:
            print(json.dumps(rows))
        else:
            width = max(len(r["benchmark"]) for r in rows)
            print(f"{'benchmark':<{width}}  {'value':>10}  unit     target    pass")
            for r in rows:
                ok = "-" if r["pass"] is None else ("yes" if r["pass"] else "NO")
                print(f"{r['benchmark']:<{width}}  {r['value']:>10.4g}  {r['unit']:<7}  "
                      f"{r['target']:<8}  {ok}")
        return 0 if all(r["pass"] is not False for r in rows) else 1
