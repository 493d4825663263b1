"""Start trajectories of the limit solver: 0 A, the best constant, stiffness switching, the
old segment bound (each as the per-sample commands a run would replay)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import FloorExcitation

__all__ = ["EXTRA_START_NAMES", "START_NAMES", "StartSpec", "start_commands"]

START_NAMES = ("zero", "best-constant", "stiffness-switching", "segments")
"""The default starts: ``zero`` (0 A), ``best-constant`` (:func:`~mreseat_control.
best_constant.find_best_constant_current`, 11-point sweep refined), ``stiffness-switching``
(the commands of a ``simulate`` run of the default :class:`~mreseat_control.
stiffness_switching.StiffnessSwitchingController`), ``segments`` (the old segment bound's
problem, 50 piecewise-constant segments by L-BFGS-B from the best constant current, 30
iterations, solved with the adjoint's exact gradient, the sum of the per-step gradients over
each segment, instead of :func:`~mreseat_control.bound.offline_bound`'s finite differences
over ``simulate_batch``: the same optimum, 0.061809 against 0.061810 m/s^2 on
bell412-noise seed 0, at about 1/16 of the cost, ``bench/bench_limit.py``)."""

EXTRA_START_NAMES = ("bound",)
"""Further named starts: ``bound``, the old :func:`~mreseat_control.bound.offline_bound`
itself (50 segments, finite differences)."""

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
        elif spec == "segments":
            out[spec] = _segment_optimum(excitation, cfg, max_current_a)
        else:
            msg = (f"start={spec!r} is unknown; expected one of "
                   f"{START_NAMES + EXTRA_START_NAMES} or (label, array)")
            raise ParameterError(msg)
    return out


def _segment_optimum(excitation: FloorExcitation, config: object, max_current_a: float, *,
                     n_segments: int = 50, max_iter: int = 30) -> NDArray[np.float64]:
    """Per-sample commands of the 50-segment optimum by adjoint gradients (``segments``)."""
    import scipy.optimize

    from mreseat_control.best_constant import find_best_constant_current
    from mreseat_control.bound import segment_controls
    from mreseat_control.optimal.adjoint import adjoint
    from mreseat_control.optimal.forward import forward
    from mreseat_control.optimal.objective import Objective
    from mreseat_control.optimal.problem import RecordProblem, applied_from_commands
    from mreseat_plant.simulation.config import SimulationConfig

    cfg = config if isinstance(config, SimulationConfig) else SimulationConfig()
    problem = RecordProblem.build(excitation, cfg, None, max_current_a)
    obj = Objective("aw", excitation.fs_hz)
    past = obj.start(problem.head0_m_s2)
    segment = problem.segment(0, problem.n_steps, problem.z0, problem.initial_current_a)
    n, d = excitation.n_samples, problem.delay_steps
    owner = segment_controls(np.arange(n_segments, dtype=float)[None, :], n)[0].astype(int)

    def fun(x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        commands = segment_controls(np.clip(x, 0.0, max_current_a)[None, :], n)[0]
        tape = forward(segment, applied_from_commands(problem, commands))
        value, gh, gm = obj.value_and_grad(past, tape.head_m_s2, tape.mean_current_a)
        grad_applied = adjoint(segment, tape, gh, gm)
        # command j acts over step j + d; the first d steps apply the initial current
        grad_commands = np.zeros(n)
        grad_commands[:problem.n_steps - d] = grad_applied[d:]
        per_segment = np.bincount(owner, weights=grad_commands, minlength=n_segments)
        return value, np.asarray(per_segment, dtype=np.float64)

    start = find_best_constant_current(excitation, cfg, n_grid=11,
                                       max_current_a=max_current_a).current_a
    x0 = np.full(n_segments, start)
    res = scipy.optimize.minimize(fun, x0, jac=True, method="L-BFGS-B",
                                  bounds=[(0.0, max_current_a)] * n_segments,
                                  options={"maxiter": max_iter})
    x = np.asarray(res.x, dtype=np.float64) if float(res.fun) <= fun(x0)[0] else x0
    commands: NDArray[np.float64] = segment_controls(np.clip(x, 0.0, max_current_a)[None, :],
                                                     n)[0]
    return commands
