"""Seat suspension design: the optimal passive seat of thesis ch. 3 (Eq. 3-25, Table 3.5).

The objective is in :mod:`mreseat_design.passive_objective`, the optimiser in
:mod:`mreseat_design.passive_optimiser`, the thesis's cases and rows in
:mod:`mreseat_design.passive_table_3_5`; the 1/3-octave bands come from
:mod:`mreseat_iso2631.bands`. Figures live in :mod:`mreseat_design.passive_figures`
(imports matplotlib; not re-exported).
"""

from mreseat_design.passive_objective import SeatObjective, seat_objective
from mreseat_design.passive_optimiser import PassiveSeatDesign, optimise_passive_seat
from mreseat_design.passive_table_3_5 import (
    TABLE_3_5,
    WEIGHTING_CASES,
    optimise_table_3_5,
    reproduce_table_3_5,
    table_3_5_rows,
)

__all__ = [
    "TABLE_3_5",
    "WEIGHTING_CASES",
    "PassiveSeatDesign",
    "SeatObjective",
    "optimise_passive_seat",
    "optimise_table_3_5",
    "reproduce_table_3_5",
    "seat_objective",
    "table_3_5_rows",
]
