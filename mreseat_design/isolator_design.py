"""Design optimisation of the C-core MRE isolator (thesis Eqs 4-17..4-19, Table 4.3).

Maximise the flux density in the pads at the maximum current (Eq. 4-17, ``J = -B``,
``I = 2 A``) over ``theta = [x1..x6]`` (Eq. 4-18) within the bounds of Table 4.3 and
the constraints of Eq. 4-19 (envelope, mass, off/on-state stiffness, current
density). The thesis used a GA followed by SQP; here scipy's
``differential_evolution`` (seeded) finds the basin and SLSQP polishes it. The wire
diameter is then rounded up to the next AWG size (the bounds of x6 are AWG 24 and
AWG 10 exactly) and the other variables are polished again with x6 fixed.

See docs/mre_isolator.md for how far this reproduces Table 4.3.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import (
    Bounds,
    NonlinearConstraint,
    OptimizeResult,
    differential_evolution,
    minimize,
)

from mreseat_core.errors import ParameterError
from mreseat_plant.mre.magnetic_circuit import (
    CircuitConstants,
    CircuitReport,
    IsolatorGeometry,
    analyse_circuit,
    awg_at_least,
)
from mreseat_plant.mre.material import TABLE_4_1_STRAIN_15, MreMaterial

__all__ = [
    "TABLE_4_3_BOUNDS_MM",
    "DesignLimits",
    "DesignResult",
    "design_isolator",
    "pad_area_over_thickness_m",
]

TABLE_4_3_BOUNDS_MM: tuple[tuple[float, float], ...] = (
    (30.0, 150.0), (25.0, 60.0), (100.0, 250.0), (20.0, 250.0), (30.0, 250.0), (0.511, 2.588),
)
"""Lower/upper bounds of x1..x6 [mm] (thesis Table 4.3)."""

PadReading = Literal["parallel", "eq_4_20"]


@dataclass(frozen=True, slots=True)
class DesignLimits:
    """Constraints of thesis Eq. 4-19 and the operating point of Eq. 4-17."""

    height_mm: tuple[float, float] = (100.0, 280.0)
    width_mm: tuple[float, float] = (100.0, 400.0)
    depth_mm: tuple[float, float] = (100.0, 150.0)
    mass_kg: tuple[float, float] = (5.0, 25.0)
    min_off_stiffness_n_per_m: float = 2500.0
    min_on_stiffness_n_per_m: float = 20000.0
    max_current_density_a_per_mm2: float = 5.0
    current_a: float = 2.0
    """``I`` of Eq. 4-17 (the thesis sets it at 2 A)."""
    stiffness_freq_hz: float = 10.0
    """Frequency [Hz] of G' in the stiffness constraints (see docs/mre_isolator.md)."""
    bounds_mm: tuple[tuple[float, float], ...] = TABLE_4_3_BOUNDS_MM

    def __post_init__(self) -> None:
        if len(self.bounds_mm) != 6:
            msg = f"bounds_mm has {len(self.bounds_mm)} pairs; expected 6 (x1..x6)"
            raise ParameterError(msg)
        for i, (lo, hi) in enumerate(self.bounds_mm, start=1):
            if not 0.0 < lo <= hi:
                msg = f"bounds of x{i} = ({lo!r}, {hi!r}) mm; expected 0 < lower <= upper"
                raise ParameterError(msg)
        if self.current_a <= 0.0:
            msg = f"current_a={self.current_a!r} is out of range; expected > 0 A"
            raise ParameterError(msg)


def pad_area_over_thickness_m(report: CircuitReport, reading: PadReading) -> float:
    """``A/l`` [m] of the pad pair: ``2 x1 x3 / x2`` ("parallel") or ``x1 x3 / (2 x2)``.

    "parallel" is the sandwich of Figure 4.11 (connector between two pads that shear
    side by side); "eq_4_20" is thesis Eq. 4-20 as printed (pads in series).
    """
    if reading == "parallel":
        return 2.0 * report.pad_area_m2 / report.pad_thickness_m
    if reading == "eq_4_20":
        return report.pad_area_m2 / (2.0 * report.pad_thickness_m)
    msg = f"reading={reading!r} is not known; expected 'parallel' or 'eq_4_20'"
    raise ParameterError(msg)


@dataclass(frozen=True, slots=True)
class DesignResult:
    """Outcome of :func:`design_isolator`."""

    geometry: IsolatorGeometry
    report: CircuitReport
    flux_density_t: float
    """B at ``limits.current_a`` [T]."""
    off_stiffness_n_per_m: float
    on_stiffness_n_per_m: float
    constraint_values: dict[str, float] = field(default_factory=dict)
    """Each Eq. 4-19 constraint as ``g >= 0`` (feasible)."""
    n_evaluations: int = 0
    success: bool = True


def _geometry(x: NDArray[np.float64], xc_mm: float) -> IsolatorGeometry:
    """The geometry of ``theta = [x1..x6]`` (Eq. 4-18) with the fixed ``xc_mm``."""
    x1, x2, x3, x4, x5, x6 = (float(v) for v in x)
    return IsolatorGeometry(x1, x2, x3, x4, x5, x6, xc_mm=xc_mm)


def _constraints(
    x: NDArray[np.float64], xc_mm: float, limits: DesignLimits, constants: CircuitConstants,
    material: MreMaterial, reading: PadReading,
) -> dict[str, float]:
    g = _geometry(x, xc_mm)
    r = analyse_circuit(g, constants)
    a_over_l = pad_area_over_thickness_m(r, reading)
    b_on = r.b_per_current_t_per_a * limits.current_a
    f = limits.stiffness_freq_hz
    k_off = a_over_l * float(material.storage_modulus_pa(0.0, f))
    k_on = a_over_l * float(material.storage_modulus_pa(b_on, f))
    return {
        "height_min": r.height_mm - limits.height_mm[0],
        "height_max": limits.height_mm[1] - r.height_mm,
        "width_min": r.width_mm - limits.width_mm[0],
        "width_max": limits.width_mm[1] - r.width_mm,
        "depth_min": r.depth_mm - limits.depth_mm[0],
        "depth_max": limits.depth_mm[1] - r.depth_mm,
        "mass_min": r.mass_kg - limits.mass_kg[0],
        "mass_max": limits.mass_kg[1] - r.mass_kg,
        "k_off": k_off / limits.min_off_stiffness_n_per_m - 1.0,
        "k_on": k_on / limits.min_on_stiffness_n_per_m - 1.0,
        "current_density": limits.max_current_density_a_per_mm2
        - limits.current_a * r.current_density_a_per_mm2_per_a,
    }


def design_isolator(
    *,
    limits: DesignLimits | None = None,
    constants: CircuitConstants | None = None,
    material: MreMaterial = TABLE_4_1_STRAIN_15,
    reading: PadReading = "parallel",
    xc_mm: float = 20.0,
    seed: int = 0,
    maxiter: int = 200,
    popsize: int = 20,
    round_wire_to_awg: bool = True,
    progress: bool = True,
) -> DesignResult:
    """Solve Eqs 4-17..4-19: differential evolution, SLSQP polish, AWG wire, polish again.

    Parameters
    ----------
    limits, constants, material :
        Constraints (Eq. 4-19, Table 4.3 bounds), circuit constants, MRE moduli.
    reading : {"parallel", "eq_4_20"}
        How the two pads add up in the stiffness constraints (see
        :func:`pad_area_over_thickness_m`).
    seed : int
        Seed of the differential evolution (an ``np.random.Generator`` is built from it).
    maxiter, popsize : int
        Budget of the global search (generations; population size per variable).
    round_wire_to_awg : bool
        Round x6 up to the next AWG bare diameter and re-polish the rest.
    progress : bool
        Show a tqdm bar on stderr.
    """
    lim = limits or DesignLimits()
    cst = constants or CircuitConstants()
    lo = np.array([b[0] for b in lim.bounds_mm])
    hi = np.array([b[1] for b in lim.bounds_mm])
    evaluations = 0

    def objective(x: NDArray[np.float64]) -> float:
        nonlocal evaluations
        evaluations += 1
        r = analyse_circuit(_geometry(x, xc_mm), cst)
        return -r.b_per_current_t_per_a * lim.current_a

    def cons_vector(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array(list(_constraints(x, xc_mm, lim, cst, material, reading).values()))

    pbar = None
    if progress:
        from tqdm import tqdm

        pbar = tqdm(total=maxiter, desc="isolator DE", file=sys.stderr, leave=False,
                    disable=None)

    def tick(intermediate_result: OptimizeResult) -> None:
        if pbar is not None:
            pbar.update(1)

    de = differential_evolution(
        objective,
        Bounds(lo, hi),
        constraints=NonlinearConstraint(cons_vector, 0.0, np.inf),
        seed=np.random.default_rng(seed),
        maxiter=maxiter,
        popsize=popsize,
        tol=1e-8,
        polish=False,
        callback=tick,
    )
    if pbar is not None:
        pbar.close()

    def polish(x0: NDArray[np.float64], fixed_x6: float | None) -> NDArray[np.float64]:
        """SLSQP over the free variables scaled to [0, 1]; x6 held at ``fixed_x6`` if given."""
        n_free = 6 if fixed_x6 is None else 5
        base = lo[:n_free]
        scale = hi[:n_free] - base

        def full(y: NDArray[np.float64]) -> NDArray[np.float64]:
            return y if fixed_x6 is None else np.append(y, fixed_x6)

        def f_scaled(z: NDArray[np.float64]) -> float:
            return objective(full(base + z * scale))

        def c_scaled(z: NDArray[np.float64]) -> NDArray[np.float64]:
            return cons_vector(full(base + z * scale))

        z0 = (x0[:n_free] - base) / scale
        res = minimize(
            f_scaled, z0, method="SLSQP",
            bounds=Bounds(np.zeros(n_free), np.ones(n_free)),
            constraints=NonlinearConstraint(c_scaled, 0.0, np.inf),
            options={"maxiter": 500, "ftol": 1e-12},
        )
        z = np.clip(res.x, 0.0, 1.0)
        if np.min(c_scaled(z)) < -1e-6:  # keep the feasible start if SLSQP wandered off
            z = z0
        return full(base + z * scale)

    x = polish(np.asarray(de.x, dtype=float), None)
    if round_wire_to_awg:
        x6 = awg_at_least(float(x[5]))
        x = polish(np.append(x[:5], x6), x6)
    geometry = _geometry(x, xc_mm)
    report = analyse_circuit(geometry, cst)
    cons = _constraints(x, xc_mm, lim, cst, material, reading)
    a_over_l = pad_area_over_thickness_m(report, reading)
    b_on = report.b_per_current_t_per_a * lim.current_a
    f = lim.stiffness_freq_hz
    return DesignResult(
        geometry=geometry,
        report=report,
        flux_density_t=b_on,
        off_stiffness_n_per_m=a_over_l * float(material.storage_modulus_pa(0.0, f)),
        on_stiffness_n_per_m=a_over_l * float(material.storage_modulus_pa(b_on, f)),
        constraint_values=cons,
        n_evaluations=evaluations,
        success=min(cons.values()) >= -1e-6,
    )
