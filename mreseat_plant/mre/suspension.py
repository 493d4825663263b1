"""The parallel-series MRE seat at a given coil current (thesis section 4.4, Eqs 4-24..4-35).

This module turns the isolator of :mod:`mreseat_plant.mre.isolator` into the 6-DOF
human/seat/MRE model of :func:`mreseat_plant.models.seat.mre_seat_model`, and derives
from it the floor-to-head transmissibility family of Figure 4.14 and the best current at
each excitation frequency (the "desired current" of thesis section 5.5.1).

Which "best"
------------
:class:`BestCurrentMap` minimises ``|X_head / X_floor|`` at each frequency. For a
harmonic floor input at one frequency ``f`` the ISO 2631-1 Wk-weighted head
acceleration is ``W_k(f) |H_head(f, I)| A_0``; ``W_k(f)`` does not depend on the current,
so both criteria have the same minimiser and the weighting cannot change the map. It
only matters for broadband inputs, where one current has to serve many frequencies at
once; that is the controllers' business, not this per-frequency lookup.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array
from mreseat_plant.models.human import HEAD, HumanParameters
from mreseat_plant.models.lumped import LumpedModel
from mreseat_plant.models.seat import MRE_ELEMENT, SEAT, MreSeatParameters, mre_seat_model
from mreseat_plant.mre.isolator import MreIsolator

__all__ = [
    "BEST_CURRENT_CRITERION",
    "DESIGN_FREQ_HZ",
    "REFERENCE_FLOOR_HARMONICS",
    "TABLE_4_4_BOUNDS_N_PER_M",
    "BestCurrentMap",
    "SpringDesign",
    "best_current_map",
    "design_springs",
    "equivalent_stiffness_n_per_m",
    "evaluate_springs",
    "floor_to_head_transmissibility",
    "floor_to_seat_transmissibility",
    "mre_deflection_transmissibility",
    "mre_seat_at_current",
    "natural_frequency_hz",
    "peak_dynamic_mre_deflection_m",
    "static_mre_deflection_m",
    "suspended_mass_kg",
    "transmissibility_family",
]

DESIGN_FREQ_HZ = 10.0
"""Frequency [Hz] at which the MRE moduli are evaluated when one constant ``k_MRE``,
``c_MRE`` is needed (``k_eq`` of Table 4.5, time-domain models without a frequency).
10 Hz is the top of the 4-10 Hz band the thesis names as the most sensitive one
(sections 3.3.2, 4.4.2) and of the rheometer range (0.2-10 Hz); see docs/mre_isolator.md."""

BEST_CURRENT_CRITERION = "min |X_head/X_floor| per frequency (= min Wk-weighted head response)"


def _resolve(
    isolator: MreIsolator | None, seat: MreSeatParameters | None
) -> tuple[MreIsolator, MreSeatParameters]:
    if isolator is None or seat is None:
        from mreseat_plant.mre.isolator import default_isolator_path, load_isolator_file

        packaged = load_isolator_file(default_isolator_path())
        return isolator or packaged.isolator, seat or packaged.seat
    return isolator, seat


def mre_seat_at_current(
    current_a: float,
    freq_hz: float | None = None,
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
) -> LumpedModel:
    """The 6-DOF model of Eqs 4-24..4-29 with ``k_MRE``, ``c_MRE`` at one current.

    Parameters
    ----------
    current_a : float
        Coil current [A], 0 <= current <= ``isolator.max_current_a``.
    freq_hz : float, optional
        Frequency [Hz] at which Eqs 4-20/4-21 are evaluated; default
        :data:`DESIGN_FREQ_HZ`. Constant ``k``, ``c`` represent the MRE exactly only at
        this frequency; use :func:`floor_to_head_transmissibility` for the
        frequency-dependent response.
    isolator, seat, human : optional
        Default: the packaged isolator file (thesis design) and Table 2.1 human.
    """
    iso, s = _resolve(isolator, seat)
    f = DESIGN_FREQ_HZ if freq_hz is None else freq_hz
    k = float(iso.stiffness_n_per_m(current_a, f))
    c = float(iso.damping_n_s_per_m(current_a, f))
    return mre_seat_model(k, c, seat=s, human=human)


def _response(
    current_a: float,
    freq_hz: ArrayLike,
    isolator: MreIsolator | None,
    seat: MreSeatParameters | None,
    human: HumanParameters | None,
) -> tuple[LumpedModel, NDArray[np.complex128]]:
    freqs = require_finite_array("freq_hz", freq_hz)
    if (freqs <= 0).any():
        msg = f"freq_hz contains {freqs.min()!r}; expected frequencies > 0 Hz"
        raise ParameterError(msg)
    iso, s = _resolve(isolator, seat)
    model = mre_seat_at_current(current_a, None, iso, s, human)
    k_star = iso.dynamic_stiffness(current_a, freqs)
    return model, model.frequency_response(freqs, {MRE_ELEMENT: k_star})


def floor_to_head_transmissibility(
    current_a: float,
    freq_hz: ArrayLike,
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
) -> NDArray[np.complex128]:
    """Complex ``X_head / X_floor`` at a constant current (Figure 4.14).

    The MRE enters with its frequency-dependent dynamic stiffness
    ``(A/l)(G'(B, f) + j G''(B, f))`` at every frequency (Eqs 4-20/4-21), not with
    constants frozen at one frequency.

    Parameters
    ----------
    current_a : float
        Coil current [A].
    freq_hz : array_like
        Frequencies [Hz], 1-D, > 0.
    """
    model, response = _response(current_a, freq_hz, isolator, seat, human)
    return response[:, model.index(HEAD)]


def floor_to_seat_transmissibility(
    current_a: float,
    freq_hz: ArrayLike,
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
) -> NDArray[np.complex128]:
    """Complex ``X_seat / X_floor`` at a constant current (the suspension's own response)."""
    model, response = _response(current_a, freq_hz, isolator, seat, human)
    return response[:, model.index(SEAT)]


def transmissibility_family(
    currents_a: ArrayLike,
    freq_hz: ArrayLike,
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
) -> NDArray[np.float64]:
    """``|X_head/X_floor|`` for each current (rows) and frequency (columns), Figure 4.14."""
    currents = require_finite_array("currents_a", currents_a)
    iso, s = _resolve(isolator, seat)
    return np.vstack(
        [np.abs(floor_to_head_transmissibility(float(i), freq_hz, iso, s, human))
         for i in currents]
    )


@dataclass(frozen=True, slots=True, eq=False)
class BestCurrentMap:
    """Best constant coil current per excitation frequency (section 5.5.1 "desired current").

    Parameters
    ----------
    freq_hz : ndarray
        Ascending frequency grid [Hz], > 0.
    best_current_a : ndarray
        Current [A] minimising ``|X_head/X_floor|`` at each grid frequency.
    min_transmissibility : ndarray
        The minimised ``|X_head/X_floor|`` [-] at each grid frequency.
    criterion : str
        What "best" means (:data:`BEST_CURRENT_CRITERION`).
    """

    freq_hz: NDArray[np.float64]
    best_current_a: NDArray[np.float64]
    min_transmissibility: NDArray[np.float64]
    criterion: str = BEST_CURRENT_CRITERION

    def __post_init__(self) -> None:
        f = require_finite_array("freq_hz", self.freq_hz)
        i = require_finite_array("best_current_a", self.best_current_a)
        t = require_finite_array("min_transmissibility", self.min_transmissibility)
        if not (f.shape == i.shape == t.shape):
            msg = (
                f"freq_hz {f.shape}, best_current_a {i.shape} and min_transmissibility "
                f"{t.shape} must have the same shape"
            )
            raise ParameterError(msg)
        if (f <= 0).any() or (np.diff(f) <= 0).any():
            msg = "freq_hz must be strictly ascending and > 0 Hz"
            raise ParameterError(msg)
        for name, array in (("freq_hz", f), ("best_current_a", i), ("min_transmissibility", t)):
            frozen = array.copy()
            frozen.flags.writeable = False
            object.__setattr__(self, name, frozen)

    def current_a(self, freq_hz: ArrayLike) -> NDArray[np.float64] | float:
        """Best current [A] at ``freq_hz`` [Hz]: linear in log-frequency, clamped at the ends."""
        f = np.asarray(freq_hz, dtype=float)
        if not np.all(np.isfinite(f)) or np.any(f <= 0):
            msg = f"freq_hz={freq_hz!r} is out of range; expected finite frequencies > 0 Hz"
            raise ParameterError(msg)
        value = np.interp(np.log(f), np.log(self.freq_hz), self.best_current_a)
        return float(value) if value.ndim == 0 else value

    def to_dict(self) -> dict[str, object]:
        """JSON-ready mapping with unit-suffixed keys."""
        return {
            "criterion": self.criterion,
            "freq_hz": self.freq_hz.tolist(),
            "best_current_a": self.best_current_a.tolist(),
            "min_transmissibility": self.min_transmissibility.tolist(),
        }


def best_current_map(
    freq_hz: ArrayLike | None = None,
    currents_a: ArrayLike | None = None,
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
) -> BestCurrentMap:
    """Build the :class:`BestCurrentMap` from the transmissibility family.

    Parameters
    ----------
    freq_hz : array_like, optional
        Frequency grid [Hz]; default 300 log-spaced points from 0.5 to 80 Hz.
    currents_a : array_like, optional
        Candidate currents [A]; default 0 to ``isolator.max_current_a`` in 0.01 A steps.
    """
    iso, s = _resolve(isolator, seat)
    freqs = (np.geomspace(0.5, 80.0, 300) if freq_hz is None
             else require_finite_array("freq_hz", freq_hz))
    currents = (np.linspace(0.0, iso.max_current_a, round(iso.max_current_a / 0.01) + 1)
                if currents_a is None else require_finite_array("currents_a", currents_a))
    family = transmissibility_family(currents, freqs, iso, s, human)
    best = np.argmin(family, axis=0)
    return BestCurrentMap(
        freq_hz=freqs,
        best_current_a=currents[best],
        min_transmissibility=family[best, np.arange(freqs.size)],
    )



# ------------------------------------------------------------ spring design (4.4.2)
G_M_PER_S2 = 9.81
"""Standard gravity [m/s^2] used for the static load of the occupant and seat."""

REFERENCE_FLOOR_HARMONICS: tuple[tuple[float, float], ...] = (
    (5.4, 0.03), (10.8, 0.03), (16.2, 0.01), (21.6, 0.03),
    (27.0, 0.01), (32.4, 0.01), (37.8, 0.01), (43.2, 0.03),
)
"""Bell-412 floor harmonics of thesis Table 5.1: (frequency [Hz], acceleration amplitude
[g]); the reference input for the dynamic MRE-deflection limit of Eq. 4-35."""

TABLE_4_4_BOUNDS_N_PER_M: tuple[tuple[float, float], tuple[float, float]] = (
    (1000.0, 50000.0), (1000.0, 50000.0),
)
"""Bounds of k_s1 and k_s2 [N/m] (thesis Table 4.4)."""


def equivalent_stiffness_n_per_m(
    parallel_n_per_m: ArrayLike, series_n_per_m: ArrayLike, mre_n_per_m: ArrayLike
) -> NDArray[np.float64] | float:
    """``k_eq = k_s1 + k_s2 k_MRE / (k_s2 + k_MRE)`` [N/m] (thesis Eqs 4-33/4-34)."""
    ks1 = np.asarray(parallel_n_per_m, dtype=float)
    ks2 = np.asarray(series_n_per_m, dtype=float)
    km = np.asarray(mre_n_per_m, dtype=float)
    value = ks1 + ks2 * km / (ks2 + km)
    return float(value) if value.ndim == 0 else value


def natural_frequency_hz(
    stiffness_n_per_m: ArrayLike, mass_kg: float
) -> NDArray[np.float64] | float:
    """``f_n = sqrt(k_eq / m_total) / (2 pi)`` [Hz] (thesis Eqs 4-31/4-32)."""
    k = np.asarray(stiffness_n_per_m, dtype=float)
    if mass_kg <= 0:
        msg = f"mass_kg={mass_kg!r} is out of range; expected > 0 kg"
        raise ParameterError(msg)
    value = np.sqrt(k / mass_kg) / (2.0 * np.pi)
    return float(value) if value.ndim == 0 else value


def suspended_mass_kg(seat: MreSeatParameters | None = None,
                      human: HumanParameters | None = None) -> float:
    """``m_total`` of Eq. 4-31 [kg]: seat + occupant (15 + 60.67 kg); the ~0.1 kg connector is
    neglected as in thesis section 4.4.1."""
    s = seat or MreSeatParameters()
    h = human or HumanParameters()
    return s.seat_mass_kg + h.total_mass_kg


def mre_deflection_transmissibility(
    current_a: float,
    freq_hz: ArrayLike,
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
) -> NDArray[np.complex128]:
    """Complex shear deflection of the MRE per floor displacement, ``(X_c - X_0) / X_0``."""
    model, response = _response(current_a, freq_hz, isolator, seat, human)
    from mreseat_plant.models.seat import CONNECTOR

    return response[:, model.index(CONNECTOR)] - 1.0


def peak_dynamic_mre_deflection_m(
    current_a: float,
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
    harmonics: tuple[tuple[float, float], ...] = REFERENCE_FLOOR_HARMONICS,
) -> float:
    """Upper bound of the MRE shear deflection [m] under a floor made of harmonics.

    ``sum_i |(X_c - X_0)/X_0|(f_i) * a_i g / (2 pi f_i)^2``: the harmonics of
    :data:`REFERENCE_FLOOR_HARMONICS` (thesis Table 5.1) added in phase (worst case).
    """
    freqs = np.array([h[0] for h in harmonics])
    amp_m = np.array([h[1] for h in harmonics]) * G_M_PER_S2 / (2.0 * np.pi * freqs) ** 2
    h_def = np.abs(mre_deflection_transmissibility(current_a, freqs, isolator, seat, human))
    return float(np.sum(h_def * amp_m))


def static_mre_deflection_m(
    current_a: float,
    freq_hz: float = DESIGN_FREQ_HZ,
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
) -> float:
    """MRE shear [m] if the pads carried their share of the static weight of seat + occupant.

    ``x_c = W (k_ser / k_eq) / k_MRE`` with ``k_ser = k_s2 k_MRE / (k_s2 + k_MRE)`` and
    ``W = m_total g``; ``k_MRE`` at ``freq_hz`` (the power law of Eq. 4-1 has no static
    limit, G' -> 0 as f -> 0, so this is a lower bound of the true static shear).
    """
    iso, s = _resolve(isolator, seat)
    km = float(iso.stiffness_n_per_m(current_a, freq_hz))
    ks2 = s.series_stiffness_n_per_m
    k_ser = ks2 * km / (ks2 + km)
    k_eq = s.parallel_stiffness_n_per_m + k_ser
    weight = suspended_mass_kg(s, human) * G_M_PER_S2
    return weight * (k_ser / k_eq) / km


@dataclass(frozen=True, slots=True)
class SpringDesign:
    """Result of :func:`design_springs` and the seat it implies (Tables 4.4/4.5)."""

    parallel_stiffness_n_per_m: float
    series_stiffness_n_per_m: float
    k_eq_0a_n_per_m: float
    k_eq_max_n_per_m: float
    f_n_0a_hz: float
    """Eq. 4-31 with ``m_total`` of :func:`suspended_mass_kg`."""
    f_n_max_hz: float
    f_n_6dof_0a_hz: float
    """Lowest undamped natural frequency of the coupled 6-DOF model (Eqs 4-24..4-29)."""
    f_n_6dof_max_hz: float
    peak_dynamic_mre_deflection_m: float
    """Worst of 0 A / max current under the Table 5.1 floor (Eq. 4-35 as a dynamic limit)."""
    static_mre_deflection_0a_m: float
    """Shear the pads would take from the static weight at 0 A (why the limit is dynamic)."""
    freq_hz: float
    """Frequency at which G' was evaluated for k_MRE."""
    mass_kg: float


def design_springs(
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
    *,
    freq_hz: float = DESIGN_FREQ_HZ,
    bounds_n_per_m: tuple[tuple[float, float], tuple[float, float]] = TABLE_4_4_BOUNDS_N_PER_M,
    seed: int = 0,
    maxiter: int = 40,
    progress: bool = True,
    deflection_limit: str = "dynamic",
) -> SpringDesign:
    """Find ``k_s1``, ``k_s2`` maximising ``omega_n2 - omega_n1`` (thesis Eqs 4-30..4-35).

    The MRE stiffnesses at 0 A and at the maximum current are evaluated at ``freq_hz``
    (Eq. 4-20). The deflection limit of Eq. 4-35 is applied as a dynamic limit: the
    peak MRE shear under the Table 5.1 floor (:func:`peak_dynamic_mre_deflection_m`) must
    not exceed ``isolator.max_deflection_m`` (7.5 mm = 30 % of 25 mm). With
    ``deflection_limit="static"`` the limit applies instead to the static shear from the
    weight of seat + occupant (:func:`static_mre_deflection_m`, both currents), the
    alternative reading that the thesis's own optimum violates ninefold. Global search by
    seeded differential evolution, then SLSQP.
    """
    if deflection_limit not in ("dynamic", "static"):
        msg = f"deflection_limit={deflection_limit!r}; expected 'dynamic' or 'static'"
        raise ParameterError(msg)
    from scipy.optimize import (
        Bounds,
        NonlinearConstraint,
        OptimizeResult,
        differential_evolution,
        minimize,
    )

    iso, s = _resolve(isolator, seat)
    mass = suspended_mass_kg(s, human)
    k1 = float(iso.stiffness_n_per_m(0.0, freq_hz))
    k2 = float(iso.stiffness_n_per_m(iso.max_current_a, freq_hz))
    lo = np.array([b[0] for b in bounds_n_per_m])
    hi = np.array([b[1] for b in bounds_n_per_m])

    def objective(z: NDArray[np.float64]) -> float:
        ks1, ks2 = lo + z * (hi - lo)
        w1 = np.sqrt(equivalent_stiffness_n_per_m(ks1, ks2, k1) / mass)
        w2 = np.sqrt(equivalent_stiffness_n_per_m(ks1, ks2, k2) / mass)
        return -float(w2 - w1)

    def deflection_margin(z: NDArray[np.float64]) -> float:
        ks1, ks2 = lo + z * (hi - lo)
        trial = MreSeatParameters(s.seat_mass_kg, s.connector_mass_kg, float(ks1), float(ks2))
        if deflection_limit == "static":
            worst = max(static_mre_deflection_m(i, freq_hz, iso, trial, human)
                        for i in (0.0, iso.max_current_a))
        else:
            worst = max(peak_dynamic_mre_deflection_m(i, iso, trial, human)
                        for i in (0.0, iso.max_current_a))
        return 1.0 - worst / iso.max_deflection_m

    def deflection_margins(z: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([deflection_margin(z)])

    pbar = None
    if progress:
        from tqdm import tqdm

        pbar = tqdm(total=maxiter, desc="spring DE", file=sys.stderr, leave=False, disable=None)

    def tick(intermediate_result: OptimizeResult) -> None:
        if pbar is not None:
            pbar.update(1)

    de = differential_evolution(
        objective, Bounds([0.0, 0.0], [1.0, 1.0]),
        constraints=NonlinearConstraint(deflection_margins, 0.0, np.inf),
        seed=np.random.default_rng(seed), maxiter=maxiter, popsize=10, tol=1e-10,
        polish=False, callback=tick,
    )
    if pbar is not None:
        pbar.close()
    res = minimize(objective, de.x, method="SLSQP", bounds=[(0.0, 1.0)] * 2,
                   constraints=({"type": "ineq", "fun": deflection_margin},),
                   options={"ftol": 1e-14, "maxiter": 200})
    z = np.clip(res.x if deflection_margin(np.clip(res.x, 0, 1)) >= -1e-9 else de.x, 0.0, 1.0)
    ks1, ks2 = (float(v) for v in lo + z * (hi - lo))
    return evaluate_springs(ks1, ks2, iso, s, human, freq_hz=freq_hz)


def evaluate_springs(
    parallel_stiffness_n_per_m: float,
    series_stiffness_n_per_m: float,
    isolator: MreIsolator | None = None,
    seat: MreSeatParameters | None = None,
    human: HumanParameters | None = None,
    *,
    freq_hz: float = DESIGN_FREQ_HZ,
) -> SpringDesign:
    """Table 4.5 quantities for given springs: k_eq, f_n by Eq. 4-31 and by the 6-DOF model."""
    iso, s0 = _resolve(isolator, seat)
    s = MreSeatParameters(s0.seat_mass_kg, s0.connector_mass_kg,
                          parallel_stiffness_n_per_m, series_stiffness_n_per_m)
    mass = suspended_mass_kg(s, human)
    k1 = float(iso.stiffness_n_per_m(0.0, freq_hz))
    k2 = float(iso.stiffness_n_per_m(iso.max_current_a, freq_hz))
    keq1 = float(equivalent_stiffness_n_per_m(parallel_stiffness_n_per_m,
                                              series_stiffness_n_per_m, k1))
    keq2 = float(equivalent_stiffness_n_per_m(parallel_stiffness_n_per_m,
                                              series_stiffness_n_per_m, k2))
    fn6_1 = float(mre_seat_at_current(0.0, freq_hz, iso, s, human)
                  .undamped_natural_frequencies_hz()[0])
    fn6_2 = float(mre_seat_at_current(iso.max_current_a, freq_hz, iso, s, human)
                  .undamped_natural_frequencies_hz()[0])
    return SpringDesign(
        parallel_stiffness_n_per_m=parallel_stiffness_n_per_m,
        series_stiffness_n_per_m=series_stiffness_n_per_m,
        k_eq_0a_n_per_m=keq1,
        k_eq_max_n_per_m=keq2,
        f_n_0a_hz=float(natural_frequency_hz(keq1, mass)),
        f_n_max_hz=float(natural_frequency_hz(keq2, mass)),
        f_n_6dof_0a_hz=fn6_1,
        f_n_6dof_max_hz=fn6_2,
        peak_dynamic_mre_deflection_m=max(
            peak_dynamic_mre_deflection_m(i, iso, s, human) for i in (0.0, iso.max_current_a)),
        static_mre_deflection_0a_m=static_mre_deflection_m(0.0, freq_hz, iso, s, human),
        freq_hz=freq_hz,
        mass_kg=mass,
    )
