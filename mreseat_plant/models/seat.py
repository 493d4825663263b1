"""Human + seat models built from the 4-DOF human: 5-DOF passive (ch. 3), 6-DOF MRE (ch. 4).

Both are the :func:`~mreseat_plant.models.human.human_model` with the lower-torso
element ``k1`` moved from the base onto a seat mass, plus the suspension elements.
The moving base is then the cab floor ``x0``.

DOF order follows the thesis: ``[x4, x3, x2, x1, xs]`` (Eq. 3-17) and
``[x4, x3, x2, x1, xs, xc]`` (Eq. 5-4).
"""

from __future__ import annotations

from dataclasses import dataclass

from mreseat_core.validation import require_non_negative, require_positive
from mreseat_plant.models.human import LOWER_TORSO, HumanParameters, human_model
from mreseat_plant.models.lumped import BASE, Element, LumpedModel

__all__ = [
    "CONNECTOR",
    "MRE_ELEMENT",
    "SEAT",
    "MreSeatParameters",
    "mre_seat_model",
    "passive_seat_model",
]

SEAT = "seat"
CONNECTOR = "connector"
MRE_ELEMENT = "mre"
"""Name of the MRE isolator element (floor to connector) in the 6-DOF model."""


def passive_seat_model(
    seat_mass_kg: float,
    seat_stiffness_n_per_m: float,
    seat_damping_n_s_per_m: float,
    human: HumanParameters | None = None,
) -> LumpedModel:
    """The 5-DOF human + passive seat of thesis Eqs 3-10..3-14 (Figure 3.6).

    The seat mass ``ms`` rests on the floor through ``ks``/``cs``; the human's
    ``k1``/``c1`` joins the lower torso to the seat mass.
    """
    require_positive("seat_mass_kg", seat_mass_kg, "kg")
    # Build the human on the base, add the seat, then move k1/c1 onto the seat: a
    # LumpedModel is validated on construction, so "seat" must exist before k1 refers to it.
    return (
        human_model(human)
        .extended(
            (SEAT,),
            (seat_mass_kg,),
            (Element("ks", BASE, SEAT, seat_stiffness_n_per_m, seat_damping_n_s_per_m),),
        )
        .rewired("k1", SEAT, LOWER_TORSO)
    )


@dataclass(frozen=True, slots=True)
class MreSeatParameters:
    """Passive parts of the 6-DOF parallel-series MRE seat (thesis Eqs 4-24..4-29, Table 4.4).

    The MRE element's stiffness and damping depend on coil current and frequency and
    are supplied separately (see :mod:`mreseat_plant.mre`).
    """

    seat_mass_kg: float = 15.0
    """``ms`` [kg], thesis section 4.4.1."""
    connector_mass_kg: float = 0.1
    """``mc`` [kg]: "nearly 100 g", which the thesis neglects in Eqs 4-31..4-34 but keeps in
    Eq. 5-1; kept here so the 6-DOF model stays a proper second-order system."""
    parallel_stiffness_n_per_m: float = 1006.0
    """``k_s1`` [N/m], Table 4.4."""
    series_stiffness_n_per_m: float = 50000.0
    """``k_s2`` [N/m], Table 4.4."""

    def __post_init__(self) -> None:
        require_positive("seat_mass_kg", self.seat_mass_kg, "kg")
        require_positive("connector_mass_kg", self.connector_mass_kg, "kg")
        require_non_negative("parallel_stiffness_n_per_m", self.parallel_stiffness_n_per_m, "N/m")
        require_positive("series_stiffness_n_per_m", self.series_stiffness_n_per_m, "N/m")


def mre_seat_model(
    mre_stiffness_n_per_m: float,
    mre_damping_n_s_per_m: float,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
) -> LumpedModel:
    """The 6-DOF human + seat + MRE isolator of thesis Eqs 4-24..4-29 (Figure 4.12).

    Elements: ``ks1`` floor-seat (parallel spring), ``ks2`` seat-connector (series
    spring), ``mre`` floor-connector (the isolator: ``k_MRE``, ``c_MRE``). As in Eq. 4-28
    and Eq. 5-3, the seat has no damper of its own.
    """
    s = seat or MreSeatParameters()
    return human_model(human).extended(
        (SEAT, CONNECTOR),
        (s.seat_mass_kg, s.connector_mass_kg),
        (
            Element("ks1", BASE, SEAT, s.parallel_stiffness_n_per_m, 0.0),
            Element("ks2", SEAT, CONNECTOR, s.series_stiffness_n_per_m, 0.0),
            Element(MRE_ELEMENT, BASE, CONNECTOR, mre_stiffness_n_per_m, mre_damping_n_s_per_m),
        ),
    ).rewired("k1", SEAT, LOWER_TORSO)
