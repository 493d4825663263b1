"""The optimal passive seat: ``min F`` of thesis Eq. 3-25 within Eqs 3-29..3-31 (section 3.3.2).

The seat mass is fixed at 30 kg (the thesis's choice); seat damping ``c_s`` and stiffness
``k_s`` are optimised from many random starts, and the seat-only damping ratio and natural
frequency that Table 3.5 prints are derived from the optimum.

References
----------
.. [1] Thesis ``000_4100525da173c66a``, section 3.3.2, Eqs 3-29..3-31 and Table 3.5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.validation import require_positive
from mreseat_design.passive_objective import SeatObjective

__all__ = [
    "DAMPING_BOUNDS_N_S_PER_M",
    "SEAT_MASS_BOUNDS_KG",
    "SEAT_MASS_KG",
    "STIFFNESS_UPPER_BOUND_N_PER_M",
    "PassiveSeatDesign",
    "damping_ratio",
    "natural_frequency_hz",
    "optimise_passive_seat",
]

SEAT_MASS_KG = 30.0
"""Seat mass ``m_s`` held fixed in Table 3.5 [kg] (thesis section 3.3.2)."""
SEAT_MASS_BOUNDS_KG = (3.0, 30.0)
"""Eq. 3-29 [kg]; not optimised (the thesis fixes ``m_s`` = 30 kg), kept for validation."""
DAMPING_BOUNDS_N_S_PER_M = (10.0, 10000.0)
"""Eq. 3-30 [N s/m]."""
STIFFNESS_UPPER_BOUND_N_PER_M = 500000.0
"""Upper bound of Eq. 3-31 [N/m]."""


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
    search_bounds = [(float(lo), float(hi)) for lo, hi in log_bounds]

    def fun(z: NDArray[np.float64]) -> float:
        return objective.value(seat_mass_kg, 10.0 ** z[1], 10.0 ** z[0])

    starts = generator.uniform(log_bounds[:, 0], log_bounds[:, 1], size=(int(n_starts), 2))
    ends: list[tuple[float, NDArray[np.float64]]] = []
    for start in starts:
        result = minimize(fun, start, method="L-BFGS-B", bounds=search_bounds,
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
