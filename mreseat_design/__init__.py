"""Seat suspension design: the optimal passive seat of thesis ch. 3 (Eq. 3-25, Table 3.5).

Figures live in :mod:`mreseat_design.passive_figures` (imports matplotlib; not re-exported).
"""

from mreseat_design.passive import (
    TABLE_3_5,
    WEIGHTING_CASES,
    PassiveSeatDesign,
    SeatObjective,
    ThirdOctaveBands,
    optimise_passive_seat,
    optimise_table_3_5,
    reproduce_table_3_5,
    seat_objective,
    table_3_5_rows,
    third_octave_bands,
)

__all__ = [
    "TABLE_3_5",
    "WEIGHTING_CASES",
    "PassiveSeatDesign",
    "SeatObjective",
    "ThirdOctaveBands",
    "optimise_passive_seat",
    "optimise_table_3_5",
    "reproduce_table_3_5",
    "seat_objective",
    "table_3_5_rows",
    "third_octave_bands",
]
