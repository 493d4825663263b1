"""The evaluation as markdown tables: controllers x cases, tuning and held-out sets apart.

Each cell is the mean paired reduction of the Wk-weighted head aw against passive 0 A [%]
(positive = better), its 95 % interval in brackets (none for a deterministic case: one
record), and the share of the limit (``limit``, or the ``bound`` standing in for it) and of
the old bound over the limit seeds. ``*`` marks a law that helps (interval above zero),
``!`` one that harms (interval below zero).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["format_evaluation_tables"]


def _share(value: object) -> str:
    return "-" if not isinstance(value, float) else f"{value:.2f}"


def _cell(row: Mapping[str, Any], limit_is_bound: bool) -> str:
    mean = row["reduction_vs_passive_pct"]
    text = f"{mean:+.1f}"
    if row["n_seeds"] > 1:
        text += f" [{row['reduction_ci95_low_pct']:+.1f}, {row['reduction_ci95_high_pct']:+.1f}]"
    text += " *" if row["helps"] else (" !" if row["harms"] else "")
    shares = f"L {_share(row['share_of_limit'])}"
    if not limit_is_bound:
        shares += f", B {_share(row['share_of_bound'])}"
    return f"{text}; {shares}"


def format_evaluation_tables(rows: Sequence[Mapping[str, Any]]) -> str:
    """Markdown: one table per set (tuning, held-out), controllers as rows, cases as columns."""
    if not rows:
        return "(no rows)"
    limit = rows[0]["limit_reference"]
    limit_is_bound = limit == "bound"
    out: list[str] = []
    for held_out, title in ((False, "tuning set"), (True, "held-out set")):
        part = [r for r in rows if r["held_out"] == held_out]
        if not part:
            continue
        cases = list(dict.fromkeys(r["case"] for r in part))
        controllers = list(dict.fromkeys(r["controller"] for r in part))
        cells = {(r["case"], r["controller"]): r for r in part}
        seeds = {c: next(r for r in part if r["case"] == c) for c in cases}
        out.append(f"**{title}**: reduction of Wk head aw vs passive 0 A [%], mean [95 % "
                   f"interval]; L = share of the {limit}"
                   + ("" if limit_is_bound else ", B = share of the bound") + "\n")
        head = ["controller"] + [
            f"{c} ({len(seeds[c]['seeds'])} seeds)" if len(seeds[c]["seeds"]) > 1 else c
            for c in cases]
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "---|" * len(head))
        for ctrl in controllers:
            causal = next(r["causal"] for r in part if r["controller"] == ctrl)
            label = ctrl if causal else f"{ctrl} (offline)"
            line = [label] + [_cell(cells[(c, ctrl)], limit_is_bound)
                              if (c, ctrl) in cells else "-" for c in cases]
            out.append("| " + " | ".join(line) + " |")
        out.append("")
    note = ("* = helps (interval above 0), ! = harms (interval below 0). The bound and the "
            "limit ran on the limit seeds only.")
    if limit_is_bound:
        note += (" No controller named `limit` is registered: the 50-segment `bound` stands "
                 "in for the limit (L = share of the bound).")
    out.append(note)
    return "\n".join(out)
