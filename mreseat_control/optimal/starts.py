"""Start trajectories of the limit solver: 0 A, the best constant, stiffness switching, the
old segment bound (each as the per-sample commands a run would replay)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import FloorExcitation

__all__ = ["START_NAMES", "StartSpec", "start_commands"]

START_NAMES = ("zero", "best-constant", "stiffness-switching", "bound")
"""Named starts: ``zero`` (0 A), ``best-constant`` (:func:`~mreseat_control.best_constant.
find_best_constant_current`, 11-point sweep refined), ``stiffness-switching`` (the commands of
a ``simulate`` run of the default :class:`~mreseat_control.stiffness_switching.
StiffnessSwitchingController`), ``bound`` (:func:`~mreseat_control.bound.offline_bound`, 50
segments)."""

StartSpec = str | tuple[str, ArrayLike]
"""A start name of :data:`START_NAMES`, or ``(label, per-sample commands [A])``."""


def start_commands(starts: Sequence[StartSpec], excitation: FloorExcitation,
                   config: object, max_current_a: float) -> dict[str, NDArray[np.float64]]:
    """Per-sample command trajectories (n,) [A] of ``starts``, by label, in order."""
    from mreseat_plant.simulation.config import SimulationConfig

    cfg = config if isinstance(config, SimulationConfig) else SimulationConfig()
    n = excitation.n_samples
    out: dict[str, NDArray[np.float64]] = {}
    if not starts:
        msg = f"starts={starts!r} is empty; expected at least one of {START_NAMES} or a trajectory"
        raise ParameterError(msg)
    for spec in starts:
        if isinstance(spec, tuple):
            label, values = spec
            c = np.asarray(values, dtype=float).ravel()
            if c.size != n or not np.all(np.isfinite(c)):
                msg = (f"start {label!r} has {c.size} samples; expected {n} finite commands "
                       "in A")
                raise ParameterError(msg)
            out[str(label)] = np.clip(c, 0.0, max_current_a)
            continue
        if spec == "zero":
            out[spec] = np.zeros(n)
        elif spec == "best-constant":
            from mreseat_control.best_constant import find_best_constant_current

            best = find_best_constant_current(excitation, cfg, n_grid=11,
                                              max_current_a=max_current_a)
            out[spec] = np.full(n, best.current_a)
        elif spec == "stiffness-switching":
            from mreseat_control.stiffness_switching import StiffnessSwitchingController
            from mreseat_plant.simulation.run import simulate

            run = simulate(excitation, StiffnessSwitchingController(), cfg)
            out[spec] = np.clip(run.command_current_a, 0.0, max_current_a)
        elif spec == "bound":
            from mreseat_control.bound import offline_bound

            out[spec] = offline_bound(excitation, cfg, max_current_a=max_current_a).currents_a
        else:
            msg = f"start={spec!r} is unknown; expected one of {START_NAMES} or (label, array)"
            raise ParameterError(msg)
    return out
