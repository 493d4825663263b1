"""Optimal passive seat suspension: the 1/3-octave objective of thesis Eq. 3-25 (ch. 3).

The 5-DOF human + seat model (thesis Eqs 3-10..3-22,
:func:`~mreseat_plant.models.seat.passive_seat_model`) is driven at the cab floor by
white-noise acceleration of constant one-sided PSD ``S`` = 0.2 (m/s^2)^2/Hz. The objective
is the frequency-weighted rms acceleration of the seat mass, i.e. of the input to the
occupant (thesis Eq. 3-25)::

    F = sqrt( sum_i |H_s(f_c,i)|^2 * BW_i * S * w(f_c,i)^2 )            [m/s^2]
    BW_i = f_u,i - f_l,i,  f_u,i = f_c,i 2^(1/6),  f_l,i = f_c,i / 2^(1/6)   (Eqs 3-26..3-28)

and the design problem is ``min F`` over seat damping ``c_s`` and stiffness ``k_s`` within
Eqs 3-29..3-31 with the seat mass fixed at 30 kg (thesis section 3.3.2).

Readings (each justified and tested; see ``docs/passive_design.md``)
--------------------------------------------------------------------
* ``H_s`` is the floor-to-seat-mass acceleration transmissibility ``x_s/x_0`` of the
  coupled 5-DOF model ("acceleration out from seat mass", "transmissibility from cab-floor
  to seat"); the seat mass is where ISO 2631-1 measures (the seat surface under the occupant).
* Band centres are the nominal ISO 1/3-octave frequencies (0.1, 0.125, 0.16, ... 80, 100 Hz),
  the frequencies at which ISO 2631-1 tabulates its weighting factors (thesis Figure 3.7);
  band widths in Hz (Eq. 3-26 uses ``f_u - f_l`` in Hz).
* Band sets: 0.1-100 Hz for ISO 2631-1:1997 (the revision's range, thesis 3.2.2) and
  0.1-80 Hz for the 1985 curve of Wan & Schimmels (its range, thesis 3.2.1).
* The weighting is an input: a name known to
  :func:`~mreseat_iso2631.weighting.weighting_magnitude` (``"Wk"``, ``"Wan1985"``), a
  callable ``w(freq_hz)``, or the factors at the band centres.

References
----------
.. [1] Thesis ``000_4100525da173c66a``, section 3.3, Eqs 3-10..3-31 and Table 3.5.
.. [2] ISO 2631-1:1997, Table 3 (Wk at the 1/3-octave centre frequencies) and Annex A.
.. [3] IEC 61260-1:2014, nominal mid-band frequencies of 1/3-octave filters.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize

from mreseat_core.comparison import ComparisonRow
from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.validation import require_finite_array, require_positive
from mreseat_plant.models.human import HEAD, HumanParameters
from mreseat_plant.models.seat import SEAT, passive_seat_model

__all__ = [
    "DAMPING_BOUNDS_N_S_PER_M",
    "INPUT_PSD_M2_S4_PER_HZ",
    "SEAT_MASS_BOUNDS_KG",
    "SEAT_MASS_KG",
    "STIFFNESS_LOWER_BOUNDS_N_PER_M",
    "STIFFNESS_UPPER_BOUND_N_PER_M",
    "TABLE_3_5",
    "WEIGHTING_CASES",
    "PassiveSeatDesign",
    "SeatObjective",
    "Table35Case",
    "ThirdOctaveBands",
    "WeightingCase",
    "damping_ratio",
    "natural_frequency_hz",
    "optimise_passive_seat",
    "optimise_table_3_5",
    "reproduce_table_3_5",
    "seat_objective",
    "table_3_5_rows",
    "third_octave_bands",
]

INPUT_PSD_M2_S4_PER_HZ = 0.2
"""``S`` of Eq. 3-24/3-25: constant one-sided PSD of the floor acceleration [(m/s^2)^2/Hz]."""
SEAT_MASS_KG = 30.0
"""Seat mass ``m_s`` held fixed in Table 3.5 [kg] (thesis section 3.3.2)."""
SEAT_MASS_BOUNDS_KG = (3.0, 30.0)
"""Eq. 3-29 [kg]; not optimised (the thesis fixes ``m_s`` = 30 kg), kept for validation."""
DAMPING_BOUNDS_N_S_PER_M = (10.0, 10000.0)
"""Eq. 3-30 [N s/m]."""
STIFFNESS_UPPER_BOUND_N_PER_M = 500000.0
"""Upper bound of Eq. 3-31 [N/m]."""
STIFFNESS_LOWER_BOUNDS_N_PER_M = (2500.0, 5000.0, 10000.0, 20000.0)
"""``k_s1`` of Eq. 3-31 for Table 3.5 cases 1-4 [N/m]."""

# Nominal 1/3-octave mid-band frequencies of one decade (IEC 61260-1, ISO 2631-1 Table 3).
_NOMINAL_DECADE = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)
_HALF_BAND = 2.0 ** (1.0 / 6.0)


# --------------------------------------------------------------------------------- bands
@dataclass(frozen=True, slots=True, eq=False)
class ThirdOctaveBands:
    """1/3-octave bands of thesis Eqs 3-26..3-28.

    Attributes
    ----------
    centre_hz : ndarray
        Centre frequencies ``f_c`` [Hz].
    lower_hz, upper_hz : ndarray
        ``f_l = f_c / 2^(1/6)`` and ``f_u = f_c 2^(1/6)`` [Hz] (Eqs 3-27, 3-28).
    """

    centre_hz: NDArray[np.float64]
    lower_hz: NDArray[np.float64] = field(init=False)
    upper_hz: NDArray[np.float64] = field(init=False)

    def __post_init__(self) -> None:
        centre = require_finite_array("centre_hz", self.centre_hz)
        if (centre <= 0).any() or (np.diff(centre) <= 0).any():
            msg = f"centre_hz={centre.tolist()!r}; expected increasing frequencies > 0 Hz"
            raise ParameterError(msg)
        object.__setattr__(self, "centre_hz", centre)
        object.__setattr__(self, "lower_hz", centre / _HALF_BAND)
        object.__setattr__(self, "upper_hz", centre * _HALF_BAND)

    @property
    def width_hz(self) -> NDArray[np.float64]:
        """Band widths ``f_u - f_l`` [Hz] (Eq. 3-26)."""
        return self.upper_hz - self.lower_hz

    def __len__(self) -> int:
        return int(self.centre_hz.size)


def third_octave_bands(low_hz: float, high_hz: float, *, nominal: bool = True) -> ThirdOctaveBands:
    """The 1/3-octave bands with centres from ``low_hz`` to ``high_hz`` inclusive.

    Parameters
    ----------
    low_hz, high_hz : float
        First and last centre frequency [Hz]; each is snapped to the nearest band
        ``10^(n/10)`` Hz.
    nominal : bool
        Use the nominal (rounded) centres 0.1, 0.125, 0.16, ... 80, 100 Hz of ISO 2631-1
        Table 3 (default) instead of the exact base-10 centres ``10^(n/10)``.

    Returns
    -------
    ThirdOctaveBands
    """
    require_positive("low_hz", low_hz, "Hz")
    require_positive("high_hz", high_hz, "Hz")
    first, last = round(10 * math.log10(low_hz)), round(10 * math.log10(high_hz))
    if last < first:
        msg = f"high_hz={high_hz!r} is below low_hz={low_hz!r}; expected low_hz <= high_hz"
        raise ParameterError(msg)
    numbers = np.arange(first, last + 1)
    if nominal:
        centres = np.array([_NOMINAL_DECADE[n % 10] * 10.0 ** (n // 10) for n in numbers])
    else:
        centres = 10.0 ** (numbers / 10.0)
    return ThirdOctaveBands(centres)


# ----------------------------------------------------------------------------- objective
WeightingLike = str | Callable[[NDArray[np.float64]], ArrayLike] | ArrayLike
"""A weighting name, a callable ``w(freq_hz)``, or the factors at the band centres."""


def _weighting_factors(weighting: WeightingLike, bands: ThirdOctaveBands) -> NDArray[np.float64]:
    if isinstance(weighting, str):
        from mreseat_iso2631.weighting import weighting_magnitude

        factors = weighting_magnitude(weighting, bands.centre_hz)
    elif callable(weighting):
        factors = np.asarray(weighting(bands.centre_hz), dtype=float)
    else:
        factors = np.asarray(weighting, dtype=float)
    factors = require_finite_array("weighting factors", np.ravel(factors))
    if factors.size != len(bands):
        msg = (f"weighting has {factors.size} factors for {len(bands)} bands; expected one "
               "factor per band centre")
        raise ParameterError(msg)
    if (factors < 0).any():
        msg = f"weighting factors contain {factors.min()!r}; expected factors >= 0"
        raise ParameterError(msg)
    return factors


@dataclass(frozen=True, slots=True, eq=False)
class SeatObjective:
    """The objective ``F`` of thesis Eq. 3-25 for one weighting and band set.

    Parameters
    ----------
    bands : ThirdOctaveBands
        The 1/3-octave bands (Eqs 3-26..3-28).
    weighting : str, callable or array_like
        Weighting name for :func:`~mreseat_iso2631.weighting.weighting_magnitude`,
        a callable ``w(freq_hz)``, or one factor per band centre [-].
    input_psd_m2_s4_per_hz : float
        One-sided PSD ``S`` of the floor acceleration [(m/s^2)^2/Hz]; 0.2 in the thesis.
    response_dof : str
        Mass whose acceleration is weighted: ``"seat"`` (the thesis's ``H_s``) or
        ``"head"`` (for comparison only).
    human : HumanParameters, optional
        Occupant; Table 2.1 when omitted.
    """

    bands: ThirdOctaveBands
    weighting: WeightingLike
    input_psd_m2_s4_per_hz: float = INPUT_PSD_M2_S4_PER_HZ
    response_dof: str = SEAT
    human: HumanParameters | None = None
    weighting_factors: NDArray[np.float64] = field(init=False)

    def __post_init__(self) -> None:
        require_positive("input_psd_m2_s4_per_hz", self.input_psd_m2_s4_per_hz, "(m/s^2)^2/Hz")
        if self.response_dof not in (SEAT, HEAD):
            msg = f"response_dof={self.response_dof!r}; expected {SEAT!r} or {HEAD!r}"
            raise ParameterError(msg)
        object.__setattr__(self, "weighting_factors",
                           _weighting_factors(self.weighting, self.bands))

    def transmissibility(self, seat_mass_kg: float, stiffness_n_per_m: float,
                         damping_n_s_per_m: float) -> NDArray[np.float64]:
        """``|H(f_c)|`` [-] of the response mass at the band centres (Eq. 3-22)."""
        model = passive_seat_model(seat_mass_kg, stiffness_n_per_m, damping_n_s_per_m,
                                   self.human)
        response = model.frequency_response(self.bands.centre_hz)
        return np.abs(response[:, model.index(self.response_dof)])

    def band_mean_squares(self, seat_mass_kg: float, stiffness_n_per_m: float,
                          damping_n_s_per_m: float) -> NDArray[np.float64]:
        """Weighted mean-square acceleration of each band [(m/s^2)^2] (terms of Eq. 3-25)."""
        gain = self.transmissibility(seat_mass_kg, stiffness_n_per_m, damping_n_s_per_m)
        return (gain**2 * self.bands.width_hz * self.input_psd_m2_s4_per_hz
                * self.weighting_factors**2)

    def value(self, seat_mass_kg: float, stiffness_n_per_m: float,
              damping_n_s_per_m: float) -> float:
        """The objective ``F`` [m/s^2] of Eq. 3-25."""
        return float(np.sqrt(np.sum(self.band_mean_squares(
            seat_mass_kg, stiffness_n_per_m, damping_n_s_per_m))))


def seat_objective(
    weighting: WeightingLike,
    *,
    low_hz: float = 0.1,
    high_hz: float = 100.0,
    nominal_bands: bool = True,
    input_psd_m2_s4_per_hz: float = INPUT_PSD_M2_S4_PER_HZ,
    response_dof: str = SEAT,
    human: HumanParameters | None = None,
) -> SeatObjective:
    """Build the Eq. 3-25 objective on the 1/3-octave bands ``low_hz``..``high_hz``.

    See :class:`SeatObjective` for the parameters.
    """
    return SeatObjective(
        third_octave_bands(low_hz, high_hz, nominal=nominal_bands),
        weighting,
        input_psd_m2_s4_per_hz=input_psd_m2_s4_per_hz,
        response_dof=response_dof,
        human=human,
    )


# ----------------------------------------------------------------------- single-DOF seat
def damping_ratio(damping_n_s_per_m: float, stiffness_n_per_m: float,
                  seat_mass_kg: float = SEAT_MASS_KG) -> float:
    """Damping ratio ``zeta_s = c_s / (2 sqrt(k_s m_s))`` [-] of the seat alone (Table 3.5).

    Notes
    -----
    Table 3.5 uses the seat mass only (30 kg), not seat + occupant (90.67 kg): e.g. case 1,
    1997: 326.18 / (2 sqrt(2500 * 30)) = 0.596 -> 0.60, whereas 90.67 kg would give 0.34.
    """
    require_positive("stiffness_n_per_m", stiffness_n_per_m, "N/m")
    require_positive("seat_mass_kg", seat_mass_kg, "kg")
    return damping_n_s_per_m / (2.0 * math.sqrt(stiffness_n_per_m * seat_mass_kg))


def natural_frequency_hz(stiffness_n_per_m: float, seat_mass_kg: float = SEAT_MASS_KG) -> float:
    """Natural frequency ``f_n = sqrt(k_s / m_s) / (2 pi)`` [Hz] of the seat alone (Table 3.5).

    Notes
    -----
    Table 3.5 uses the seat mass only: sqrt(2500 / 30) / (2 pi) = 1.453 Hz -> 1.45 Hz. The
    seat + occupant as one rigid mass (90.67 kg) would give 0.84 Hz, close to the ~0.8 Hz
    floor-to-head peak the thesis reads from Figure 3.10 for case 1.
    """
    require_positive("stiffness_n_per_m", stiffness_n_per_m, "N/m")
    require_positive("seat_mass_kg", seat_mass_kg, "kg")
    return math.sqrt(stiffness_n_per_m / seat_mass_kg) / (2.0 * math.pi)


# ----------------------------------------------------------------------------- optimiser
@dataclass(frozen=True, slots=True)
class PassiveSeatDesign:
    """An optimal passive seat (one row of Table 3.5).

    Attributes
    ----------
    seat_mass_kg : float
        ``m_s`` [kg] (fixed).
    stiffness_n_per_m, damping_n_s_per_m : float
        Optimal ``k_s`` [N/m] and ``c_s`` [N s/m].
    objective_m_s2 : float
        ``F`` of Eq. 3-25 at the optimum [m/s^2].
    stiffness_lower_bound_n_per_m : float
        ``k_s1`` of Eq. 3-31 [N/m].
    n_starts : int
        Number of local searches run.
    n_starts_at_best : int
        How many of them ended within 1e-6 (relative) of the best objective.
    """

    seat_mass_kg: float
    stiffness_n_per_m: float
    damping_n_s_per_m: float
    objective_m_s2: float
    stiffness_lower_bound_n_per_m: float
    n_starts: int
    n_starts_at_best: int

    @property
    def damping_ratio(self) -> float:
        """``zeta_s`` [-] of the seat alone, as in Table 3.5 (see :func:`damping_ratio`)."""
        return damping_ratio(self.damping_n_s_per_m, self.stiffness_n_per_m, self.seat_mass_kg)

    @property
    def natural_frequency_hz(self) -> float:
        """``f_n`` [Hz] of the seat alone, as in Table 3.5 (see :func:`natural_frequency_hz`)."""
        return natural_frequency_hz(self.stiffness_n_per_m, self.seat_mass_kg)


def optimise_passive_seat(
    objective: SeatObjective,
    stiffness_lower_bound_n_per_m: float,
    *,
    seat_mass_kg: float = SEAT_MASS_KG,
    damping_bounds_n_s_per_m: tuple[float, float] = DAMPING_BOUNDS_N_S_PER_M,
    stiffness_upper_bound_n_per_m: float = STIFFNESS_UPPER_BOUND_N_PER_M,
    n_starts: int = 12,
    rng: np.random.Generator | None = None,
) -> PassiveSeatDesign:
    """Minimise ``F`` over ``c_s`` and ``k_s`` within Eqs 3-30/3-31 from many starts.

    Parameters
    ----------
    objective : SeatObjective
        The Eq. 3-25 objective.
    stiffness_lower_bound_n_per_m : float
        ``k_s1`` [N/m] of Eq. 3-31.
    seat_mass_kg : float
        Fixed seat mass [kg], within Eq. 3-29 (3-30 kg) unless you know better; 30 kg.
    damping_bounds_n_s_per_m : (float, float)
        Eq. 3-30 [N s/m].
    stiffness_upper_bound_n_per_m : float
        Upper bound of Eq. 3-31 [N/m].
    n_starts : int
        Number of bounded local searches (L-BFGS-B) from random starts, >= 1.
    rng : numpy.random.Generator, optional
        Source of the start points; ``default_rng(0)`` when omitted.

    Returns
    -------
    PassiveSeatDesign
        The best local optimum.

    Notes
    -----
    The thesis runs MATLAB's SQP from several random starts and keeps the best local
    minimum (section 3.3.2). Here each start is drawn log-uniformly in the box and
    L-BFGS-B searches in ``(log10 c_s, log10 k_s)``, which puts both variables on one
    scale; the best end point wins.
    """
    require_positive("seat_mass_kg", seat_mass_kg, "kg")
    c_lo, c_hi = (require_positive("damping_bounds_n_s_per_m", v, "N s/m")
                  for v in damping_bounds_n_s_per_m)
    k_lo = require_positive("stiffness_lower_bound_n_per_m", stiffness_lower_bound_n_per_m, "N/m")
    k_hi = require_positive("stiffness_upper_bound_n_per_m", stiffness_upper_bound_n_per_m, "N/m")
    if not (c_lo < c_hi and k_lo < k_hi):
        msg = (f"bounds c_s in [{c_lo}, {c_hi}] N s/m, k_s in [{k_lo}, {k_hi}] N/m are empty; "
               "expected lower < upper")
        raise ParameterError(msg)
    if int(n_starts) < 1:
        msg = f"n_starts={n_starts!r} is out of range; expected an integer >= 1"
        raise ParameterError(msg)
    generator = rng if rng is not None else np.random.default_rng(0)
    log_bounds = np.log10([[c_lo, c_hi], [k_lo, k_hi]])

    def fun(z: NDArray[np.float64]) -> float:
        return objective.value(seat_mass_kg, 10.0 ** z[1], 10.0 ** z[0])

    starts = generator.uniform(log_bounds[:, 0], log_bounds[:, 1], size=(int(n_starts), 2))
    ends: list[tuple[float, NDArray[np.float64]]] = []
    for start in starts:
        result = minimize(fun, start, method="L-BFGS-B", bounds=log_bounds,
                          options={"ftol": 1e-15, "gtol": 1e-11, "maxiter": 1000})
        if np.isfinite(result.fun):
            ends.append((float(result.fun), np.clip(result.x, log_bounds[:, 0],
                                                    log_bounds[:, 1])))
    if not ends:
        msg = "every local search of the passive seat objective returned a non-finite value"
        raise SimulationError(msg)
    best_value, best_z = min(ends, key=lambda item: item[0])
    at_best = sum(1 for value, _ in ends if value <= best_value * (1 + 1e-6))
    return PassiveSeatDesign(
        seat_mass_kg=float(seat_mass_kg),
        stiffness_n_per_m=float(10.0 ** best_z[1]),
        damping_n_s_per_m=float(10.0 ** best_z[0]),
        objective_m_s2=best_value,
        stiffness_lower_bound_n_per_m=k_lo,
        n_starts=int(n_starts),
        n_starts_at_best=at_best,
    )


# ------------------------------------------------------------------------------ Table 3.5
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
