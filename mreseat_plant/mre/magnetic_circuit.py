"""C-core magnetic circuit of the MRE isolator (thesis Eqs 4-5..4-16, Table 4.3).

Design variables (Figure 4.11, all in mm at the public surface of this module)::

    x1  width of the core bar (the MRE pads have the same x1 x x3 face, A_core = A_MRE)
    x2  thickness of one MRE pad (flux and shear gap)
    x3  depth of the core (and of the pads)
    x4  winding depth of each coil
    x5  winding length of each coil
    x6  bare diameter of the copper wire
    xc  thickness of the steel connector plate between the pads (fixed, 20 mm)

Hopkinson's law around the loop (Eqs 4-5, 4-6, 4-9)::

    N I = phi (2 R_MRE + R_core),  B = mu0 N I / (2 l_MRE / mu_r,MRE + l_core / mu_r,core)

with the mean core length of Eq. 4-16, ``l_core = 5 x1 + 2 x2 + 4 x4 + 2 x5 + 2 xc``.

Reading of the thesis (docs/mre_isolator.md): ``l_MRE`` in Eq. 4-9 is the thickness of
ONE pad (``x2``); the factor 2 counts the two pads in series in the flux path (the
flux crosses pad - connector - pad). Eq. 4-15 (``l_MRE = 2 x2``) is the total MRE path
length and would count the pads twice if substituted into Eq. 4-9. ``N`` is the total
of the two coils, ``N = 2 N_coil`` with ``N_coil = f x4 x5 / A_wire`` (Eq. 4-7); the
"Number of turns 1838" of Table 4.3 is per coil. With these, Table 4.3 gives
``B = 0.2705 I`` (Eq. 4-23).

Mass and envelope are not given in the thesis (Figure 4.11 is not reproduced in the
text); the formulas below are our reading of a C-core whose two vertical legs carry
the coils and whose top bar holds the pad-connector-pad sandwich (consistent with
Eqs 4-10..4-14). They are documented, not tuned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_positive

__all__ = [
    "AWG_DIAMETERS_MM",
    "MU0_H_PER_M",
    "TABLE_4_3_GEOMETRY",
    "TABLE_4_3_TURNS_PER_COIL",
    "CircuitConstants",
    "CircuitReport",
    "IsolatorGeometry",
    "analyse_circuit",
    "awg_at_least",
]

MU0_H_PER_M = 4.0e-7 * math.pi
"""Vacuum permeability [H/m] (thesis: 4 pi 1e-7)."""

AWG_DIAMETERS_MM: tuple[float, ...] = (
    2.588, 2.305, 2.053, 1.828, 1.628, 1.450, 1.291, 1.150, 1.024, 0.912,
    0.812, 0.723, 0.644, 0.573, 0.511,
)
"""Bare diameters [mm] of AWG 10..24. The bounds of x6 in Table 4.3 (0.511..2.588 mm)
are exactly AWG 24 and AWG 10, and the optimum 0.723 mm is AWG 21."""

TABLE_4_3_TURNS_PER_COIL = 1838
"""Thesis Table 4.3 "Number of turns" (read as turns of each of the two coils)."""


@dataclass(frozen=True, slots=True)
class IsolatorGeometry:
    """Design variables x1..x6 and xc of Figure 4.11 [mm]."""

    x1_mm: float
    x2_mm: float
    x3_mm: float
    x4_mm: float
    x5_mm: float
    x6_mm: float
    xc_mm: float = 20.0

    def __post_init__(self) -> None:
        for name in self.__slots__:
            require_positive(name, getattr(self, name), "mm")

    def as_vector(self) -> tuple[float, ...]:
        """``(x1, .., x6)`` [mm] (Eq. 4-18)."""
        return (self.x1_mm, self.x2_mm, self.x3_mm, self.x4_mm, self.x5_mm, self.x6_mm)

    def as_dict(self) -> dict[str, float]:
        """``{"x1": .., "xc": ..}`` [mm] for YAML."""
        return {name.removesuffix("_mm"): float(getattr(self, name))
                for name in self.__slots__}


TABLE_4_3_GEOMETRY = IsolatorGeometry(30.0, 25.0, 100.0, 20.0, 45.0, 0.723, 20.0)
"""The optimum of thesis Table 4.3 (xc = 20 mm from section 4.3.1)."""


@dataclass(frozen=True, slots=True)
class CircuitConstants:
    """Material and winding constants of the circuit (thesis section 4.3.1/4.3.2)."""

    filling_factor: float = 0.8
    """``f`` of Eq. 4-7 (Kazimierczuk 2009)."""
    mu_r_mre: float = 3.0
    """Relative permeability of the MRE (thesis: about 3)."""
    mu_r_core: float = 1000.0
    """Relative permeability of the steel core (thesis: about 1000)."""
    n_coils: int = 2
    """Two coil windings (section 4.3.1); the factor 2 of Eq. 4-7."""
    steel_density_kg_per_m3: float = 7850.0
    copper_density_kg_per_m3: float = 8960.0
    mre_density_kg_per_m3: float = 2770.0
    """25 % iron (7870 kg/m^3) in silicone (1070 kg/m^3), section 4.2.1."""

    def __post_init__(self) -> None:
        if not 0.0 < self.filling_factor <= 1.0:
            msg = f"filling_factor={self.filling_factor!r} is out of range; expected 0 < f <= 1"
            raise ParameterError(msg)
        for name in ("mu_r_mre", "mu_r_core", "steel_density_kg_per_m3",
                     "copper_density_kg_per_m3", "mre_density_kg_per_m3"):
            require_positive(name, getattr(self, name))
        if self.n_coils < 1:
            msg = f"n_coils={self.n_coils!r} is out of range; expected >= 1"
            raise ParameterError(msg)


@dataclass(frozen=True, slots=True)
class CircuitReport:
    """Derived quantities of one geometry (SI units unless the name says mm)."""

    turns_per_coil: float
    turns_total: float
    core_length_mm: float
    """``l_core`` of Eq. 4-16."""
    b_per_current_t_per_a: float
    """Eq. 4-9 divided by I."""
    wire_area_mm2: float
    current_density_a_per_mm2_per_a: float
    """Current density per ampere of coil current [A/mm^2 per A] (``1/A_wire``)."""
    height_mm: float
    width_mm: float
    depth_mm: float
    mass_kg: float
    copper_mass_kg: float
    core_mass_kg: float
    mre_mass_kg: float
    pad_area_m2: float
    """Face area ``x1 x3`` of ONE pad [m^2] (Eq. 4-8)."""
    pad_thickness_m: float
    """``x2`` [m]."""


def core_length_mm(g: IsolatorGeometry) -> float:
    """``l_core = 5 x1 + 2 x2 + 4 x4 + 2 x5 + 2 xc`` [mm] (Eq. 4-16, from Eqs 4-10..4-14)."""
    l1 = 0.5 * g.x1_mm + g.x4_mm                     # Eq. 4-11
    l2 = g.x5_mm + 2 * 0.5 * g.x1_mm + 0.5 * g.x1_mm  # Eq. 4-12
    l3 = g.xc_mm                                     # Eq. 4-13
    l4 = g.xc_mm + 2 * l1 + 2 * g.x2_mm              # Eq. 4-14
    return 2 * l1 + 2 * l2 + l3 + l4                 # Eq. 4-10


def analyse_circuit(
    g: IsolatorGeometry,
    constants: CircuitConstants | None = None,
    turns_per_coil: float | None = None,
) -> CircuitReport:
    """Turns, B per ampere, current density, envelope and mass of a geometry.

    Parameters
    ----------
    g : IsolatorGeometry
        Design variables [mm].
    constants : CircuitConstants, optional
        Filling factor, permeabilities, densities.
    turns_per_coil : float, optional
        Override the Eq. 4-7 turn count (e.g. with Table 4.3's 1838).

    Notes
    -----
    Turns (Eq. 4-7): ``N_coil = f x4 x5 / (pi x6^2 / 4)``, ``N = n_coils N_coil``.
    B (Eq. 4-9): ``B/I = mu0 N / (2 x2 / mu_r,MRE + l_core / mu_r,core)``.
    Envelope (our reading of Figure 4.11): height ``x5 + 2.5 x1`` (leg of Eq. 4-12 plus
    one bar), width ``xc + 2 x2 + 2 x1 + 4 x4`` (Eq. 4-14 plus the bars and the coils
    outside the legs), depth ``x3 + 2 x4`` (coils wrap the legs).
    Mass: core ``l_core x1 x3``, copper ``n_coils f x4 x5 MTL`` with mean turn length
    ``MTL = 2 (x1 + x3) + 4 x4``, two pads ``x1 x3 x2``, connector ``xc x1 x3``.
    """
    c = constants or CircuitConstants()
    wire_area_mm2 = math.pi * g.x6_mm**2 / 4.0
    n_coil = (c.filling_factor * g.x4_mm * g.x5_mm / wire_area_mm2
              if turns_per_coil is None else float(turns_per_coil))
    n_total = c.n_coils * n_coil
    l_core = core_length_mm(g)
    reluctance_length_m = (2.0 * g.x2_mm / c.mu_r_mre + l_core / c.mu_r_core) * 1e-3
    b_per_a = MU0_H_PER_M * n_total / reluctance_length_m
    mtl_mm = 2.0 * (g.x1_mm + g.x3_mm) + 4.0 * g.x4_mm
    mm3 = 1e-9
    copper = c.n_coils * c.filling_factor * g.x4_mm * g.x5_mm * mtl_mm * mm3 \
        * c.copper_density_kg_per_m3
    core = (l_core * g.x1_mm * g.x3_mm + g.xc_mm * g.x1_mm * g.x3_mm) * mm3 \
        * c.steel_density_kg_per_m3
    mre = 2.0 * g.x1_mm * g.x3_mm * g.x2_mm * mm3 * c.mre_density_kg_per_m3
    return CircuitReport(
        turns_per_coil=n_coil,
        turns_total=n_total,
        core_length_mm=l_core,
        b_per_current_t_per_a=b_per_a,
        wire_area_mm2=wire_area_mm2,
        current_density_a_per_mm2_per_a=1.0 / wire_area_mm2,
        height_mm=g.x5_mm + 2.5 * g.x1_mm,
        width_mm=g.xc_mm + 2.0 * g.x2_mm + 2.0 * g.x1_mm + 4.0 * g.x4_mm,
        depth_mm=g.x3_mm + 2.0 * g.x4_mm,
        mass_kg=copper + core + mre,
        copper_mass_kg=copper,
        core_mass_kg=core,
        mre_mass_kg=mre,
        pad_area_m2=g.x1_mm * g.x3_mm * 1e-6,
        pad_thickness_m=g.x2_mm * 1e-3,
    )


def awg_at_least(diameter_mm: float) -> float:
    """The smallest AWG 10..24 bare diameter [mm] >= ``diameter_mm``."""
    candidates = [d for d in AWG_DIAMETERS_MM if d >= diameter_mm - 1e-9]
    if not candidates:
        msg = (f"diameter_mm={diameter_mm!r} is out of range; expected <= "
               f"{max(AWG_DIAMETERS_MM)} mm (AWG 10)")
        raise ParameterError(msg)
    return min(candidates)
