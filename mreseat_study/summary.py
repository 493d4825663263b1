"""``summary.md``: per controller the mean and worst head aw and how often it is worse than passive.

The passive reference of a row is the row of controller ``passive`` at 0 A (no options, or
``current_a: 0``) with every other parameter equal. ``reduction`` is
``1 - aw / aw_passive`` (positive = better than passive). A row counts as *worse than passive*
when its reduction is below ``-WORSE_TOLERANCE`` (1e-9): the engines ``simulate`` picks agree to
that (``mreseat_plant.simulation.run``), so a controller that commands 0 A all the time (the
frequency-scheduled map under Bell-412) is not counted worse for a 1e-12 rounding difference.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path

from mreseat_study.schema import PARAMETERS, Study

__all__ = ["WORSE_TOLERANCE", "passive_key", "reductions", "write_summary"]

WORSE_TOLERANCE = 1e-9
"""Relative head-aw difference below which a row is not counted worse than passive."""


def passive_key(row: dict[str, object]) -> tuple[object, ...]:
    """The parameters that identify a row's passive reference (all but the controller)."""
    return tuple(repr(row.get(name)) for name in PARAMETERS if name != "controller")


def _is_passive_0a(row: dict[str, object]) -> bool:
    if row.get("controller") != "passive" or row.get("status") != "ok":
        return False
    options = json.loads(str(row.get("controller_options") or "{}"))
    return float(options.get("current_a", 0.0)) == 0.0


def reductions(rows: Sequence[dict[str, object]]) -> list[tuple[dict[str, object], float]]:
    """``(row, 1 - aw / aw_passive)`` for every ok row that has a passive 0 A reference."""
    passive = {passive_key(r): float(r["head_aw_m_s2"])  # type: ignore[arg-type]
               for r in rows if _is_passive_0a(r)}
    out = []
    for row in rows:
        ref = passive.get(passive_key(row))
        if row.get("status") == "ok" and ref is not None and ref > 0.0:
            out.append((row, 1.0 - float(row["head_aw_m_s2"]) / ref))  # type: ignore[arg-type]
    return out


def _label(row: dict[str, object]) -> str:
    options = str(row.get("controller_options") or "{}")
    return str(row["controller"]) + ("" if options == "{}" else f" {options}")


def write_summary(path: Path, study: Study, rows: Sequence[dict[str, object]], *,
                  n_cases: int, wall_time_s: float, executor: str, workers: int,
                  code_version: str) -> Path:
    """Write the summary of a study's rows and return its path."""
    ok = [r for r in rows if r.get("status") == "ok"]
    failed = [r for r in rows if r.get("status") != "ok"]
    red = reductions(rows)
    lines = [f"# Study `{study.name}`", "",
             f"{len(rows)} of {n_cases} cases in the table ({len(ok)} ok, {len(failed)} "
             f"failed); {wall_time_s:.1f} s wall time this run ({executor}, {workers} "
             f"worker(s)); code {code_version}; study sha256 {study.source_sha256[:16]}.", "",
             "| controller | runs | mean head aw [m/s²] | worst head aw [m/s²] | worst case "
             "| mean reduction vs passive 0 A | worse than passive 0 A |",
             "|---|---|---|---|---|---|---|"]
    labels: dict[str, list[dict[str, object]]] = {}
    for row in ok:
        labels.setdefault(_label(row), []).append(row)
    for label, group in labels.items():
        aws = [float(r["head_aw_m_s2"]) for r in group]  # type: ignore[arg-type]
        worst = max(group, key=lambda r: float(r["head_aw_m_s2"]))  # type: ignore[arg-type]
        mine = [x for r, x in red if _label(r) == label]
        worse = sum(1 for x in mine if x < -WORSE_TOLERANCE)
        share = f"{100.0 * worse / len(mine):.1f} % ({worse}/{len(mine)})" if mine else "-"
        mean_red = f"{100.0 * sum(mine) / len(mine):+.2f} %" if mine else "-"
        lines.append(f"| {label} | {len(group)} | {sum(aws) / len(aws):.4f} | "
                     f"{max(aws):.4f} | {worst['case_id']} | {mean_red} | {share} |")
    if failed:
        lines += ["", "## Failed cases", ""]
        lines += [f"- {r['case_id']} ({r['controller']}): {r.get('error')}" for r in failed[:50]]
    if not any(math.isfinite(x) for _, x in red):
        lines += ["", "No passive 0 A reference rows: the reductions are not computed."]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
