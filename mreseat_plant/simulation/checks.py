"""Checks of an offline run: its plant and excitation, divergence, the MRE strain limit."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.config import SimulationConfig, plant_for
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = [
    "DIVERGENCE_LIMIT_M",
    "MRE_STRAIN_LIMIT",
    "check_excitation",
    "check_states",
    "plant_for_run",
]

DIVERGENCE_LIMIT_M = 10.0
"""A displacement beyond this [m] means the recursion diverged (an unstable discretisation)."""

MRE_STRAIN_LIMIT = 0.30
"""Design limit of the MRE shear strain (thesis section 4.4.2, Eq. 4-35)."""


def check_excitation(excitation: FloorExcitation, plant: DiscretePlant) -> None:
    """Raise unless ``excitation`` is a floor record sampled at the plant step.

    Raises
    ------
    ParameterError
        Not a :class:`~mreseat_plant.excitation.profiles.FloorExcitation`, or its sample
        interval differs from ``plant.dt_s`` by more than 1e-9 relative.
    """
    if not isinstance(excitation, FloorExcitation):
        msg = f"excitation={excitation!r} is not a FloorExcitation"
        raise ParameterError(msg)
    if abs(excitation.dt_s - plant.dt_s) > 1e-9 * plant.dt_s:
        msg = (f"excitation sample interval {excitation.dt_s!r} s differs from the plant step "
               f"dt_s={plant.dt_s!r} s")
        raise ParameterError(msg)


def plant_for_run(plant: DiscretePlant | None, config: SimulationConfig,
                  excitation: FloorExcitation) -> DiscretePlant:
    """The plant of a run: ``plant``, or the config's default at the excitation's step.

    Raises
    ------
    ParameterError
        See :func:`check_excitation` and :func:`~mreseat_plant.simulation.config.plant_for`.
    """
    if not isinstance(excitation, FloorExcitation):
        msg = f"excitation={excitation!r} is not a FloorExcitation"
        raise ParameterError(msg)
    resolved = plant_for(plant, config, excitation.dt_s)
    check_excitation(excitation, resolved)
    return resolved


def check_states(states: NDArray[np.float64], plant: DiscretePlant,
                 time_s: NDArray[np.float64]) -> None:
    """Raise if the run's states diverged or became non-finite.

    Parameters
    ----------
    states : ndarray, shape (n, 12)
        ``z = [x, x']`` per sample [m, m/s].
    plant : DiscretePlant
        The plant that produced them (named in the message with its discretisation).
    time_s : ndarray, shape (n,)
        Sample times [s] (the first bad one is named).

    Raises
    ------
    SimulationError
        A displacement above :data:`DIVERGENCE_LIMIT_M`, or a non-finite state.
    """
    n_dof = plant.n_dof
    peak = float(np.max(np.abs(states[:, :n_dof])))
    if not peak <= DIVERGENCE_LIMIT_M:  # also catches NaN
        if not np.all(np.isfinite(states)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(states), axis=1))[0])
            msg = (f"the plant state became non-finite at t={float(time_s[bad]):g} "
                   f"s (discretisation {plant.discretisation!r}); use 'foh' or 'zoh'")
            raise SimulationError(msg)
        bad = int(np.flatnonzero(np.max(np.abs(states[:, :n_dof]), axis=1)
                                 > DIVERGENCE_LIMIT_M)[0])
        msg = (f"the simulation diverged: a displacement of {peak:.3g} m (> "
               f"{DIVERGENCE_LIMIT_M:g} m) from t={float(time_s[bad]):g} s "
               f"(discretisation {plant.discretisation!r}); use 'foh' or 'zoh'")
        raise SimulationError(msg)
    if not np.all(np.isfinite(states[-1])):
        msg = (f"the plant state became non-finite at the last sample "
               f"(discretisation {plant.discretisation!r}); use 'foh' or 'zoh'")
        raise SimulationError(msg)
