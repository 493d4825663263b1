"""The thesis's Table 3.5: its eight passive-seat cases, its values and our rows beside them.

Two weightings (ISO 2631-1:1985 & 2631-3:1985 as read by Wan & Schimmels, and
ISO 2631-1:1997 Wk), each summed over its own band set, times four stiffness lower bounds
``k_s1`` of Eq. 3-31. :func:`reproduce_table_3_5` optimises every case
(:func:`~mreseat_design.passive_optimiser.optimise_passive_seat`) and returns
:class:`~mreseat_core.comparison.ComparisonRow` rows against the thesis's numbers.

References
----------
.. [1] Thesis ``000_4100525da173c66a``, section 3.3.2 and Table 3.5; band sets from
   sections 3.2.1 (1985 curve: 0.1-80 Hz) and 3.2.2 (1997 revision: 0.1-100 Hz).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mreseat_core.comparison import ComparisonRow
from mreseat_design.passive_objective import SeatObjective, seat_objective
from mreseat_design.passive_optimiser import (
    SEAT_MASS_KG,
    PassiveSeatDesign,
    optimise_passive_seat,
)
from mreseat_plant.models.human import HumanParameters

__all__ = [
    "STIFFNESS_LOWER_BOUNDS_N_PER_M",
    "TABLE_3_5",
    "WEIGHTING_CASES",
    "Table35Case",
    "WeightingCase",
    "optimise_table_3_5",
    "reproduce_table_3_5",
    "table_3_5_rows",
]

STIFFNESS_LOWER_BOUNDS_N_PER_M = (2500.0, 5000.0, 10000.0, 20000.0)
"""``k_s1`` of Eq. 3-31 for Table 3.5 cases 1-4 [N/m]."""


@dataclass(frozen=True, slots=True)
class WeightingCase:
    """One half of Table 3.5: a weighting and the band set it is summed over."""

    label: str
    """``"1997"`` or ``"1985"``, used in the row's case name (``"1997 case 1"``)."""
    weighting: str
    """Weighting name for :func:`~mreseat_iso2631.weighting.weighting_magnitude`."""
    low_hz: float
    high_hz: float
    description: str

    def objective(self, *, human: HumanParameters | None = None) -> SeatObjective:
        """The Eq. 3-25 objective of this half of the table."""
        return seat_objective(self.weighting, low_hz=self.low_hz, high_hz=self.high_hz,
                              human=human)


WEIGHTING_CASES: tuple[WeightingCase, ...] = (
    WeightingCase("1985", "Wan1985", 0.1, 80.0,
                  "ISO 2631-1:1985 & ISO 2631-3:1985 (Wan & Schimmels), 0.1-80 Hz"),
    WeightingCase("1997", "Wk", 0.1, 100.0, "ISO 2631-1:1997 Wk, 0.1-100 Hz"),
)


@dataclass(frozen=True, slots=True)
class Table35Case:
    """The thesis's values of one Table 3.5 row (stiffness converted from kN/m to N/m)."""

    label: str
    case: int
    stiffness_lower_bound_n_per_m: float
    damping_n_s_per_m: float
    damping_ratio: float
    stiffness_n_per_m: float
    natural_frequency_hz: float
    objective_m_s2: float


def _t35(label: str, case: int, k_kn: float, c: float, zeta: float, fn: float,
         obj: float) -> Table35Case:
    return Table35Case(label, case, 1000.0 * k_kn, c, zeta, 1000.0 * k_kn, fn, obj)


# Thesis Table 3.5 (upper bound 500 kN/m in every row; optimised k_s = lower bound).
TABLE_3_5: tuple[Table35Case, ...] = (
    _t35("1985", 1, 2.50, 334.83, 0.61, 1.45, 3.00),
    _t35("1985", 2, 5.00, 483.78, 0.62, 2.05, 3.80),
    _t35("1985", 3, 10.00, 722.57, 0.66, 2.91, 4.96),
    _t35("1985", 4, 20.00, 1081.62, 0.70, 4.11, 6.38),
    _t35("1997", 1, 2.50, 326.18, 0.60, 1.45, 2.79),
    _t35("1997", 2, 5.00, 433.13, 0.56, 2.05, 3.54),
    _t35("1997", 3, 10.00, 560.67, 0.51, 2.90, 4.47),
    _t35("1997", 4, 20.00, 774.68, 0.50, 4.11, 5.82),
)


def optimise_table_3_5(
    *,
    n_starts: int = 12,
    seed: int = 0,
    seat_mass_kg: float = SEAT_MASS_KG,
    human: HumanParameters | None = None,
    progress: Callable[[str], None] | None = None,
    weighting_cases: Sequence[WeightingCase] = WEIGHTING_CASES,
) -> dict[tuple[str, int], PassiveSeatDesign]:
    """Optimal designs of all Table 3.5 cases, keyed by ``(label, case number)``.

    Parameters
    ----------
    n_starts : int
        Local searches per case.
    seed : int
        Seed of the ``numpy.random.Generator`` that draws the starts (one generator, used
        case after case in table order, so a run repeats exactly).
    seat_mass_kg : float
        Fixed seat mass [kg].
    human : HumanParameters, optional
        Occupant; Table 2.1 when omitted.
    progress : callable, optional
        Called with a short label after each case (e.g. a tqdm update).
    weighting_cases : sequence of WeightingCase
        The halves of the table to run.
    """
    rng = np.random.default_rng(seed)
    designs: dict[tuple[str, int], PassiveSeatDesign] = {}
    for half in weighting_cases:
        objective = half.objective(human=human)
        for number, k_lower in enumerate(STIFFNESS_LOWER_BOUNDS_N_PER_M, start=1):
            designs[(half.label, number)] = optimise_passive_seat(
                objective, k_lower, seat_mass_kg=seat_mass_kg, n_starts=n_starts, rng=rng)
            if progress is not None:
                progress(f"{half.label} case {number}")
    return designs


def table_3_5_rows(designs: dict[tuple[str, int], PassiveSeatDesign]) -> list[ComparisonRow]:
    """Side-by-side rows (table ``"3.5"``) of ``designs`` against the thesis's Table 3.5."""
    rows: list[ComparisonRow] = []
    for ref in TABLE_3_5:
        design = designs.get((ref.label, ref.case))
        if design is None:
            continue
        case = f"{ref.label} case {ref.case}"
        rows.extend([
            ComparisonRow("3.5", case, "damping_n_s_per_m", "N s/m", ref.damping_n_s_per_m,
                          design.damping_n_s_per_m),
            ComparisonRow("3.5", case, "damping_ratio", "-", ref.damping_ratio,
                          design.damping_ratio),
            ComparisonRow("3.5", case, "stiffness_n_per_m", "N/m", ref.stiffness_n_per_m,
                          design.stiffness_n_per_m),
            ComparisonRow("3.5", case, "natural_frequency_hz", "Hz", ref.natural_frequency_hz,
                          design.natural_frequency_hz),
            ComparisonRow("3.5", case, "objective_m_s2", "m/s^2", ref.objective_m_s2,
                          design.objective_m_s2),
            ComparisonRow("3.5", case, "objective_ratio_thesis_to_ours", "-", None,
                          ref.objective_m_s2 / design.objective_m_s2),
        ])
    return rows


def reproduce_table_3_5(
    *,
    n_starts: int = 12,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> list[ComparisonRow]:
    """Run the Table 3.5 optimisation and return the side-by-side rows.

    Parameters
    ----------
    n_starts : int
        Local searches per case.
    seed : int
        Seed of the start points.
    progress : callable, optional
        Called with a label after each of the eight cases.

    Returns
    -------
    list of ComparisonRow
        Per case (``"1985 case 1"`` .. ``"1997 case 4"``): ``damping_n_s_per_m``,
        ``damping_ratio``, ``stiffness_n_per_m``, ``natural_frequency_hz``,
        ``objective_m_s2`` and ``objective_ratio_thesis_to_ours`` (no thesis value).
    """
    return table_3_5_rows(optimise_table_3_5(n_starts=n_starts, seed=seed, progress=progress))
