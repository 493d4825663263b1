"""What ``mreseat demo`` prints on the terminal: the headline numbers and the deviations.

Every number comes from the comparison rows the demo's stages return (and from the
controller comparison on the Table 5.3 excitation); the text around them states the
readings documented in docs/ (passive_design.md, mre_isolator.md, controllers.md). A line
whose rows are missing (a stage not run) is left out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from mreseat_core.comparison import ComparisonRow

__all__ = ["BestLaw", "deviation_lines", "headline_lines"]

_CASES_5 = (("Passive", "passive"), ("ON-OFF", "skyhook"), ("PSO-FNN", "PSO-FNN"))


@dataclass(frozen=True, slots=True)
class BestLaw:
    """The controller comparison on one excitation: head a_w [m/s^2] by controller."""

    excitation: str
    aw_m_s2: dict[str, float]
    passive: str = "passive-0A"

    def change_pct(self, name: str) -> float:
        """Change of ``name``'s a_w against passive 0 A [%] (negative = better)."""
        return 100.0 * (self.aw_m_s2[name] / self.aw_m_s2[self.passive] - 1.0)

    @property
    def best(self) -> str:
        """The causal law with the lowest a_w (picked by value; passive baselines excluded)."""
        laws = {n: v for n, v in self.aw_m_s2.items() if not n.startswith("passive")}
        return min(laws, key=laws.__getitem__)


def _rows(rows: Sequence[ComparisonRow], table: str, quantity: str) -> list[ComparisonRow]:
    return [r for r in rows if r.table == table and r.quantity == quantity]


def _one(rows: Sequence[ComparisonRow], table: str, quantity: str,
         case_contains: str = "") -> ComparisonRow | None:
    return next((r for r in _rows(rows, table, quantity) if case_contains in r.case), None)


def _max_abs_pct(rows: list[ComparisonRow]) -> float:
    return max(abs(100 * (r.rel_diff or 0.0)) for r in rows)


def _t(value: float | None, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def headline_lines(rows: Sequence[ComparisonRow], best: BestLaw | None) -> list[str]:
    """The headline numbers, thesis vs ours, one line per table (at most 7 lines)."""
    lines: list[str] = []
    damping = _rows(rows, "3.5", "damping_n_s_per_m")
    if damping:
        ratio = _rows(rows, "3.5", "damping_ratio")
        fn = _rows(rows, "3.5", "natural_frequency_hz")
        lines.append(f"Table 3.5  optimal passive seat, {len(damping)} cases: c_s within "
                     f"{_max_abs_pct(damping):.2f} %, zeta within {_max_abs_pct(ratio):.1f} %, "
                     f"f_n within {_max_abs_pct(fn):.1f} % of the thesis")
    k0, k2 = _one(rows, "4.5", "k_eq_0a_n_per_m"), _one(rows, "4.5", "k_eq_2a_n_per_m")
    f0 = _one(rows, "4.5", "f_n_0a_hz", "coupled")
    f2 = _one(rows, "4.5", "f_n_2a_hz", "coupled")
    if k0 and k2 and f0 and f2:
        lines.append(f"Table 4.5  k_eq 0 -> 2 A: thesis {_t(k0.thesis, '.0f')} -> "
                     f"{_t(k2.thesis, '.0f')}, ours {k0.ours:.0f} -> {k2.ours:.0f} N/m; f_n "
                     f"(6-DOF): thesis {_t(f0.thesis, '.2f')} -> {_t(f2.thesis, '.2f')}, ours "
                     f"{f0.ours:.2f} -> {f2.ours:.2f} Hz")
    for table, what in (("5.3", "harmonics + noise"), ("5.4", "bump")):
        cells = []
        for case, name in _CASES_5:
            row = _one(rows, table, "head_aw_m_s2", case)
            if row is not None and row.case == case:
                cells.append(f"{name} {_t(row.thesis, '.4f')} | {row.ours:.4f}")
        if cells:
            lines.append(f"Table {table}  {what}, head a_w [m/s^2] thesis | ours: "
                         + ", ".join(cells))
    graph = [r for r in _rows(rows, "5.3", "head_aw_m_s2") if r.case.startswith("graph")]
    if graph:
        deviation = max(r.ours for r in rows
                        if r.quantity == "graph_vs_offline_head_max_abs_m_s2")
        cells = [f"{r.case.split(', ')[1]} {r.ours:.4f}" for r in graph]
        lines.append(f"graph      recorded head a_w [m/s^2]: {', '.join(cells)} (graph = "
                     f"offline simulation within {deviation:.1g} m/s^2)")
    if best is not None:
        cells = [f"{name} {best.change_pct(name):+.1f} %" for name in ("skyhook", "psofnn")
                 if name in best.aw_m_s2]
        lines.append(f"controllers {best.excitation}, head a_w vs passive 0 A: "
                     f"{', '.join(cells)}; best causal law: {best.best} "
                     f"{best.change_pct(best.best):+.1f} % ({best.aw_m_s2[best.best]:.4f} m/s^2)")
    return lines


def deviation_lines(rows: Sequence[ComparisonRow]) -> list[str]:
    """The deviations from the thesis, one line each, with the reading that explains them."""
    lines: list[str] = []
    objective = [r for r in _rows(rows, "3.5", "objective_m_s2") if r.thesis]
    if objective:
        factors = [r.thesis / r.ours for r in objective if r.thesis and r.ours]
        lines.append(f"Table 3.5 objective F: the thesis's is {min(factors):.1f}-"
                     f"{max(factors):.1f}x ours (Eq. 3-25 evaluated as written; "
                     "docs/passive_design.md)")
    x4 = _one(rows, "4.3", "x4_mm")
    x5 = _one(rows, "4.3", "x5_mm")
    if x4 and x5:
        lines.append(f"Table 4.3 x4/x5 not reproduced: {x4.ours:.1f} / {x5.ours:.1f} mm vs "
                     f"{_t(x4.thesis, 'g')} / {_t(x5.thesis, 'g')} mm (Eq. 4-17 alone grows the "
                     "coil to the mass limit)")
    turns = _one(rows, "4.3", "turns", "Eq 4-7")
    if turns:
        lines.append(f"Eq. 4-7 with the Table 4.3 geometry gives {turns.ours:.0f} turns per coil,"
                     f" not {_t(turns.thesis, '.0f')} ({100 * (turns.rel_diff or 0):+.1f} %); "
                     "the thesis's B = 0.2705 T/A is used")
    f2 = _one(rows, "4.5", "f_n_2a_hz", "Eq 4-31")
    if f2:
        lines.append(f"Table 4.5 f_n at 2 A: Eq. 4-31 gives {f2.ours:.2f} Hz, not "
                     f"{_t(f2.thesis, '.2f')} Hz: the thesis's f_n follow from its k_eq with no "
                     "single mass (docs/mre_isolator.md)")
    passive = [_one(rows, t, "head_aw_m_s2", "Passive") for t in ("5.3", "5.4")]
    if all(p is not None and p.case == "Passive" and p.thesis for p in passive):
        ratios = " / ".join(f"{p.thesis / p.ours:.1f}x" for p in passive if p and p.thesis)
        lines.append(f"Tables 5.3/5.4 passive 0 A: the thesis's a_w is {ratios} ours (its Euler "
                     "step, Eq. 5-14, is unstable at 1 kHz below 0.86 A: one candidate cause)")
    cells = []
    for table in ("5.3", "5.4"):
        for case, name in _CASES_5[1:]:
            row = _one(rows, table, "reduction_pct", case)
            if row is not None and row.case == case:
                cells.append(f"{table} {name} {row.ours:.1f} ({_t(row.thesis, '.1f')})")
    if cells:
        lines.append(f"Reduction of a_w vs passive [%], ours (thesis): {', '.join(cells)}: the "
                     "Table 5.1 harmonics lie above the seat's first mode, where a stiffer MRE "
                     "transmits more (docs/controllers.md)")
    return lines
