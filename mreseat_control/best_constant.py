"""Best constant coil current for one excitation, found by a sweep (a baseline, not thesis).

With full knowledge of the excitation, the constant current that minimises the
Wk-weighted rms head acceleration ``head_aw_m_s2`` is found by simulating a grid of
currents (the vectorised constant-current path of the simulation core) and refining the
best grid point with a bounded scalar minimisation (scipy ``minimize_scalar``, method
"bounded", between the grid neighbours). Any controller that does worse than this one
does worse than a fixed, well-chosen current.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_control.passive import PassiveController
from mreseat_core.errors import ParameterError

if TYPE_CHECKING:
    from mreseat_plant.excitation.profiles import FloorExcitation
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["BestConstantController", "BestConstantResult", "find_best_constant_current"]

METRICS = ("head_aw_m_s2", "head_rms_m_s2", "head_vdv_m_s175", "head_mtvv_m_s2")


@dataclass(frozen=True, slots=True)
class BestConstantResult:
    """Outcome of :func:`find_best_constant_current`."""

    current_a: float
    """Best constant current [A]."""
    value: float
    """The metric at ``current_a``."""
    metric: str
    grid_current_a: NDArray[np.float64]
    grid_value: NDArray[np.float64]


def find_best_constant_current(excitation: FloorExcitation,
                               config: SimulationConfig | None = None, *,
                               metric: str = "head_aw_m_s2", n_grid: int = 21,
                               max_current_a: float = COIL_MAX_CURRENT_A, refine: bool = True,
                               plant: DiscretePlant | None = None) -> BestConstantResult:
    """Sweep constant currents on ``excitation`` and return the best one.

    Parameters
    ----------
    excitation : FloorExcitation
        The floor motion (full knowledge: this is an offline baseline).
    config : SimulationConfig, optional
        Simulation switches.
    metric : str
        A :class:`~mreseat_plant.simulation.metrics.RunMetrics` field to minimise.
    n_grid : int
        Grid points over ``[0, max_current_a]`` (default 21, 0.1 A apart).
    refine : bool
        Refine between the best grid point's neighbours with ``minimize_scalar``.
    plant : DiscretePlant, optional
        The seat to tune (default: the thesis seat); a study tunes each case on its own.
    """
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.run import simulate

    if metric not in METRICS:
        msg = f"metric={metric!r} is unknown; expected one of {METRICS}"
        raise ParameterError(msg)
    if int(n_grid) != n_grid or n_grid < 2:
        msg = f"n_grid={n_grid!r} is out of range; expected an integer >= 2"
        raise ParameterError(msg)

    def value(current: float) -> float:
        run = simulate(excitation, PassiveController(float(current),
                                                     max_current_a=max_current_a), config,
                       plant=plant)
        return float(getattr(compute_metrics(run), metric))

    grid = np.linspace(0.0, max_current_a, int(n_grid))
    values = np.array([value(c) for c in grid])
    k = int(np.argmin(values))
    best_c, best_v = float(grid[k]), float(values[k])
    if refine:
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
        res = scipy.optimize.minimize_scalar(value, bounds=(lo, hi), method="bounded",
                                             options={"xatol": 1e-3})
        if res.fun < best_v:
            best_c, best_v = float(res.x), float(res.fun)
    return BestConstantResult(current_a=best_c, value=best_v, metric=metric,
                              grid_current_a=grid, grid_value=values)


class BestConstantController(PassiveController):
    """A passive seat at the best constant current for a given excitation.

    Parameters
    ----------
    excitation : str or FloorExcitation
        The excitation to tune for (a name of ``make_excitation`` or the record itself).
    duration_s, seed
        Used when ``excitation`` is a name.
    current_a : float, optional
        Skip the sweep and use this current [A] (e.g. one found before).
    plant : DiscretePlant, optional
        The seat to tune on (default: the thesis seat).
    """

    def __init__(self, excitation: FloorExcitation | str = "bell412-noise", *,
                 duration_s: float = 10.0, seed: int = 0,
                 config: SimulationConfig | None = None, metric: str = "head_aw_m_s2",
                 current_a: float | None = None,
                 max_current_a: float = COIL_MAX_CURRENT_A,
                 plant: DiscretePlant | None = None) -> None:
        if current_a is None:
            if isinstance(excitation, str):
                from mreseat_plant.excitation.profiles import make_excitation

                excitation = make_excitation(excitation, duration_s, 1000.0, seed)
            self.result: BestConstantResult | None = find_best_constant_current(
                excitation, config, metric=metric, max_current_a=max_current_a, plant=plant)
            current_a = self.result.current_a
        else:
            self.result = None
        super().__init__(current_a, max_current_a=max_current_a)
        self.name = "best-constant"
