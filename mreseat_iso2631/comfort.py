"""Comfort reactions to weighted rms acceleration (thesis Table 3.1; ISO 2631-1:1997 C.2.3).

The table's ranges overlap (0.5-0.63, 0.8-1.0, 1.25-1.6 and 2.0-2.5 m/s^2 belong to two
reactions each). :func:`comfort_reactions` returns every reaction whose range contains the
value, mildest first; :func:`comfort_label` joins them with ``" / "`` so a value in an overlap
reports both labels (e.g. ``"a little uncomfortable / fairly uncomfortable"`` at 0.55 m/s^2)
instead of silently picking one. Range ends are inclusive except the open ends of the table
("less than 0.315", "greater than 2.0").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mreseat_core.errors import ParameterError

__all__ = ["COMFORT_TABLE", "ComfortBand", "comfort_label", "comfort_reactions"]


@dataclass(frozen=True, slots=True)
class ComfortBand:
    """One row of thesis Table 3.1: ``low_m_s2 <= a_w <= high_m_s2`` gives ``label``."""

    label: str
    low_m_s2: float
    high_m_s2: float
    low_inclusive: bool = True
    high_inclusive: bool = True

    def contains(self, aw_m_s2: float) -> bool:
        """Whether ``aw_m_s2`` [m/s^2] lies in this row's range."""
        above = aw_m_s2 >= self.low_m_s2 if self.low_inclusive else aw_m_s2 > self.low_m_s2
        below = aw_m_s2 <= self.high_m_s2 if self.high_inclusive else aw_m_s2 < self.high_m_s2
        return above and below


#: Thesis Table 3.1 (ISO 2631-1:1997, C.2.3), mildest first.
COMFORT_TABLE: tuple[ComfortBand, ...] = (
    ComfortBand("not uncomfortable", 0.0, 0.315, high_inclusive=False),
    ComfortBand("a little uncomfortable", 0.315, 0.63),
    ComfortBand("fairly uncomfortable", 0.5, 1.0),
    ComfortBand("uncomfortable", 0.8, 1.6),
    ComfortBand("very uncomfortable", 1.25, 2.5),
    ComfortBand("extremely uncomfortable", 2.0, math.inf, low_inclusive=False),
)


def comfort_reactions(aw_m_s2: float) -> tuple[str, ...]:
    """All Table 3.1 reactions whose range contains ``aw_m_s2`` [m/s^2], mildest first."""
    value = float(aw_m_s2)
    if not math.isfinite(value) or value < 0.0:
        msg = (f"aw_m_s2={aw_m_s2!r} is out of range; expected a finite weighted rms "
               "acceleration >= 0 m/s^2")
        raise ParameterError(msg)
    return tuple(band.label for band in COMFORT_TABLE if band.contains(value))


def comfort_label(aw_m_s2: float) -> str:
    """Table 3.1 reaction(s) for ``aw_m_s2`` [m/s^2]; both labels joined in an overlap."""
    return " / ".join(comfort_reactions(aw_m_s2))
