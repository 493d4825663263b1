"""The report's tables as header + text rows, shared by the HTML and Markdown writers."""

from __future__ import annotations

import math

from mreseat.report.analysis import ReportContent
from mreseat.report.extras import ExtraTable

__all__ = ["fmt", "report_tables", "runs_table"]


def fmt(value: float, digits: int = 4, *, signed: bool = False) -> str:
    """``value`` with ``digits`` significant digits; "-" for NaN/inf."""
    if not math.isfinite(value):
        return "-"
    return f"{value:+.{digits}g}" if signed else f"{value:.{digits}g}"


def _pct(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:+.1f} %"


def runs_table(content: ReportContent) -> ExtraTable:
    """What was run: one row per run."""
    rows = []
    for run in content.runs:
        inputs = ", ".join(f"{k}={v}" for k, v in run.inputs.items()
                           if k not in ("controller", "controller_name", "excitation_name"))
        rows.append((run.label, run.kind, run.controller or "-", f"{run.duration_s:.3g}",
                     f"{run.fs_hz:.6g}", f"{run.mean_current_a:.3f}", run.source,
                     inputs or "-"))
    return ExtraTable("Runs", ("run", "kind", "controller", "duration [s]", "rate [Hz]",
                               "mean current [A]", "source", "inputs"), tuple(rows))


def report_tables(content: ReportContent) -> list[tuple[str, ExtraTable]]:
    """``(anchor, table)`` of the runs, the ISO 2631-1 values, the comparison, and the
    diagnostics of each run that has them, in page order (none without runs)."""
    if not content.runs:
        return []
    iso_rows = tuple(
        (row.run, row.channel, fmt(row.iso.aw_m_s2), fmt(row.iso.mtvv_m_s2),
         fmt(row.iso.vdv_m_s175), f"{row.iso.crest_factor:.2f}", f"{row.iso.mtvv_ratio:.2f}",
         f"{row.iso.vdv_ratio:.2f}", row.method, row.iso.comfort)
        for row in content.channels)
    iso = ExtraTable(
        "ISO 2631-1 evaluation per channel (Wk)",
        ("run", "channel", "a_w [m/s²]", "MTVV [m/s²]", "VDV [m/s^1.75]", "crest factor",
         "MTVV/a_w", "VDV/(a_w T^¼)", "method (ISO 2631-1 6.2, 6.3)",
         "comfort (Table 3.1)"), iso_rows,
        "Whole record from t = 0 (no settling discarded), Wk weighting for every channel, "
        "1 s linear running rms for MTVV.")
    cmp_rows = tuple(
        (c.run, fmt(c.head_aw_m_s2), _pct(c.head_aw_change_pct), _pct(c.seat_aw_change_pct),
         _pct(c.head_mtvv_change_pct), _pct(c.head_vdv_change_pct), f"{c.mean_current_a:.3f}",
         f"{100 * c.strain_peak:.1f} %")
        for c in content.comparison)
    comparison = ExtraTable(
        f"Comparison against {content.reference}",
        ("run", "head a_w [m/s²]", "head a_w change", "seat a_w change", "head MTVV change",
         "head VDV change", "mean current [A]", "MRE strain peak"), cmp_rows,
        "Change = 100 (value - reference) / reference; negative = less vibration than the "
        "reference run.")
    tables = [("runs", runs_table(content)), ("iso", iso), ("comparison", comparison)]
    for i, run in enumerate(content.runs):
        rows = content.diagnostics.get(run.label, [])
        if not rows:
            continue
        keys = ("node", "level", "message", "latency_p50_ms", "latency_p99_ms",
                "latency_max_ms", "deadline_misses", "late", "bad_messages", "faults")
        tables.append((f"diagnostics-{i}", ExtraTable(
            f"/diagnostics of {run.label}",
            ("node", "worst level", "message", "latency p50 [ms]", "latency p99 [ms]",
             "latency max [ms]", "deadline misses", "late messages", "bad messages",
             "fault counters"),
            tuple(tuple(row[k] for k in keys) for row in rows),
            "Worst level each node reported during the run; counters of its last status. "
            "Latency: the plant's sensor-to-command round trip.")))
    return tables
