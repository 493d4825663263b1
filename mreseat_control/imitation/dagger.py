"""DAgger for the imitation: the limit re-solved from the states the learned policy visits.

Behavioural cloning fits the limit's actions on the limit's own trajectory; in closed loop
the policy's small errors take the seat to states the limit never visited, where the fit
has no data (Ross, Gordon & Bagnell, "A reduction of imitation learning and structured
prediction to no-regret online learning", AISTATS 2011: DAgger). One round here:

1. the current policy runs in closed loop on a training record (``simulate``, the case's
   config); its causal features and its commands are recorded;
2. every ``resolve_every_s`` along that run, the per-step limit is re-solved **from the
   policy's plant state and Wk-filter state at that instant** (the solver's own window
   machinery, :mod:`mreseat_control.optimal`: L-BFGS-B with the adjoint gradient over a
   ``horizon_s`` window from the policy's own currents as the start, the record's past as
   committed), and its currents over the next ``resolve_every_s`` label the policy's
   features at those steps (the expert's plan from the learner's state; the learner's
   states drift from the plan's over that stretch, which is why it is short);
3. the pairs are added to the training pairs and the network is refitted.

The horizon is shorter than the limit's (``horizon_s`` = 1 s against the whole record with
2 s windows), so the relabelled actions are those of a 1 s look-ahead optimum: still
non-causal, as the limit is.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from mreseat_control.evaluation.cases import EvaluationCase
from mreseat_control.imitation.controller import ImitationController
from mreseat_control.imitation.data import RecordPairs
from mreseat_control.imitation.features import ImitationFeatures
from mreseat_control.imitation.policy import ImitationPolicy
from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Measurement

__all__ = ["dagger_pairs"]


class _Recorder:
    """Runs the policy and records its features and commands."""

    def __init__(self, controller: ImitationController) -> None:
        self.name = "imitation-recorded"
        self.controller = controller
        self.rows: list[NDArray[np.float64]] = []
        self.commands: list[float] = []

    def reset(self) -> None:
        self.controller.reset()
        self.rows.clear()
        self.commands.clear()

    def step(self, measurement: Measurement, dt_s: float) -> float:
        command = self.controller.step(measurement, dt_s)
        self.rows.append(self.controller.features.last.copy())
        self.commands.append(command)
        return command


def dagger_pairs(case: EvaluationCase, seed: int, policy: ImitationPolicy, *,
                 resolve_every_s: float = 0.1, horizon_s: float = 1.0,
                 max_iter: int = 40) -> RecordPairs:
    """The policy's closed-loop features labelled by the re-solved limit (module docstring).

    Raises
    ------
    ParameterError
        A control delay (the labels assume the command of a step acts over that step), or
        a re-solve interval longer than the horizon.
    """
    from mreseat_control.optimal.objective import Objective
    from mreseat_control.optimal.problem import RecordProblem, applied_from_commands
    from mreseat_control.optimal.window import commit, solve_window
    from mreseat_plant.simulation.run import simulate

    excitation = case.build_excitation(seed)
    config = case.config()
    if config.control_delay_steps != 0:
        msg = (f"control_delay_steps={config.control_delay_steps}; DAgger relabelling "
               "expects 0 (the tuning cases')")
        raise ParameterError(msg)
    fs = excitation.fs_hz
    every = max(1, round(resolve_every_s * fs))
    horizon = max(1, round(horizon_s * fs))
    if every > horizon:
        msg = (f"resolve_every_s={resolve_every_s!r} is out of range; expected at most "
               f"horizon_s={horizon_s!r}")
        raise ParameterError(msg)
    features = ImitationFeatures(config=replace(config, occupant=None))
    recorder = _Recorder(ImitationController(policy, features=features))
    simulate(excitation, recorder, config, engine="step")
    problem = RecordProblem.build(excitation, config, None, COIL_MAX_CURRENT_A)
    n_steps = problem.n_steps
    applied = applied_from_commands(problem, np.asarray(recorder.commands))
    obj = Objective("aw", fs)
    past = obj.start(problem.head0_m_s2)
    z, coil_now = problem.z0, problem.initial_current_a
    labels = np.empty(n_steps)
    top = problem.max_current_a
    for start in range(0, n_steps, every):
        stop = min(start + horizon, n_steps)
        segment = problem.segment(start, stop, z, coil_now)

        best, _ = solve_window(segment, obj, past, applied[start:stop], top, max_iter)
        end = min(start + every, n_steps)
        labels[start:end] = best[:end - start]
        past, z, coil_now = commit(problem, obj, past, start, end, z, coil_now,
                                   applied[start:end])
    rows = np.asarray(recorder.rows[:n_steps], dtype=float)
    return RecordPairs(case.name, int(seed), rows, labels, features.names)
