"""The demo's report (``out/report.html``) and its best causal law.

:func:`best_causal_law` runs the controller comparison of
:func:`mreseat_control.thesis_tables.run_controller_comparison` on the Table 5.3 excitation
(Bell-412 harmonics + noise, 10 s) without its offline baselines: a controller whose
registry factory takes the ``excitation`` (``best-constant``, ``bound``: full knowledge of
the floor) is skipped, and the passive seats are baselines, not laws, so "best" is the
causal law with the lowest head a_w, whatever its name.

:func:`write_demo_report` writes the report of the graph's recorded bags (read once, by the
graph stage) with every chapter 2-5 table and figure of the run appended.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from mreseat.bags import Recording, bag_info
from mreseat.bags.diagnostics import read_diagnostics
from mreseat.cli.demo_story import BestLaw
from mreseat.report import (
    ExtraFigure,
    Extras,
    ExtraTable,
    WrittenReport,
    rows_table,
    run_from_recording,
    write_report,
)
from mreseat_core.comparison import ComparisonRow

__all__ = ["best_causal_law", "write_demo_report"]

BEST_LAW_EXCITATION = ("bell412-noise", 10.0)

_TABLE_TITLES = {
    "3.5": "Table 3.5: optimal passive seat (ch. 3)",
    "4.3": "Table 4.3: C-core isolator design (ch. 4)",
    "Eq 4-23": "Eq. 4-23: flux density per ampere",
    "4.4": "Table 4.4: parallel-series springs",
    "4.5": "Table 4.5: equivalent stiffness and natural frequency",
    "5.3": "Table 5.3: harmonics + noise (ch. 5; graph rows: the recorded runs)",
    "5.4": "Table 5.4: bump",
}


def best_causal_law(seed: int, *, quiet: bool) -> BestLaw:
    """Head a_w of passive 0 A and every causal law on the Table 5.3 excitation."""
    from tqdm import tqdm

    from mreseat_control.registry import controller_names, controller_options
    from mreseat_control.thesis_tables import run_controller_comparison

    offline = tuple(n for n in controller_names() if "excitation" in controller_options(n))
    excitation, duration_s = BEST_LAW_EXCITATION
    with tqdm(desc="controllers", unit="run", file=sys.stderr, leave=False,
              disable=quiet) as bar:

        def progress(label: str) -> None:
            bar.set_postfix_str(label)
            bar.update(1)

        runs = run_controller_comparison({excitation: duration_s}, seed=seed,
                                         progress=progress, skip=offline)
    return BestLaw(excitation, {name: run.metrics["head_aw_m_s2"]
                                for name, run in runs[excitation].items()})


def _extras(rows: Sequence[ComparisonRow], figures: Sequence[Path], best: BestLaw | None,
            ran: Sequence[str], seed: int) -> Extras:
    tables: list[ExtraTable] = []
    for table_id in dict.fromkeys(r.table for r in rows):
        title = _TABLE_TITLES.get(table_id, f"Table {table_id}")
        tables.append(rows_table(title, [r for r in rows if r.table == table_id],
                                 "difference = (ours - thesis) / |thesis|"))
    if best is not None:
        cells = tuple((name, f"{aw:.4f}", f"{best.change_pct(name):+.1f} %")
                      for name, aw in sorted(best.aw_m_s2.items(), key=lambda kv: kv[1]))
        tables.append(ExtraTable(
            f"Causal controllers on {best.excitation} (10 s, seed {seed})",
            ("controller", "head a_w [m/s²]", "vs passive 0 A"), cells,
            f"Best causal law: {best.best}. Offline baselines (best constant current, the "
            "bound) are in `mreseat compare-thesis --controllers`."))
    return Extras(heading="Thesis tables and figures (chapters 2-5)",
                  summary=tuple(f"ran: {title}" for title in ran), tables=tuple(tables),
                  figures=tuple(ExtraFigure(p.stem, p) for p in figures))


def write_demo_report(path: Path, rows: Sequence[ComparisonRow],
                      recordings: Sequence[tuple[Path, Recording]], figures: Sequence[Path],
                      best: BestLaw | None, *, ran: Sequence[str], seed: int) -> WrittenReport:
    """The report of the demo's graph runs with its tables and figures appended."""
    runs = []
    for bag, recording in recordings:
        info = bag_info(bag)
        runs.append(run_from_recording(
            recording, bag, label=bag.name.split("_")[1] if "_" in bag.name else bag.name,
            diagnostics=read_diagnostics(bag),
            topic_counts={name: topic["count"] for name, topic in info["topics"].items()},
            lost_states=info["lost_states"]))
    return write_report(runs, path.parent, extras=_extras(rows, figures, best, ran, seed),
                        title="mreseat demo report", html_name=path.name)
