"""Every (case, seed, controller) simulated: tasks, run inline or in a process pool.

A task is one record of one case: the cheap controllers (passive, the causal laws, the best
constant current) run together on it; each costly reference (the segment bound, the limit)
on one of the first ``limit_seeds`` seeds is a task of its own. Costly tasks are submitted
first (longest first), so two workers stay busy to the end. Every run goes through
:func:`~mreseat_plant.simulation.run.simulate` (its fast engines where the controller allows:
constant current, switching, lean) with the case's config.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from mreseat_control.evaluation.cases import EvaluationCase
from mreseat_control.evaluation.controllers import EvaluatedController, selected_controllers
from mreseat_core.errors import ParameterError

if TYPE_CHECKING:  # the simulation stack is imported when a task runs
    from mreseat_plant.excitation.profiles import FloorExcitation
    from mreseat_plant.simulation.config import SimulationConfig

__all__ = ["EvaluationTask", "SeedRun", "evaluation_tasks", "run_evaluation", "run_task"]


@dataclass(frozen=True, slots=True)
class SeedRun:
    """One controller on one record of one case."""

    case: str
    seed: int
    controller: str
    head_aw_m_s2: float
    """Wk-weighted rms head acceleration over the record [m/s^2]."""
    mean_current_a: float
    engine: str
    """The simulation engine that ran."""
    elapsed_s: float
    """Wall time of building the controller (its offline optimisation) and the run [s]."""


@dataclass(frozen=True, slots=True)
class EvaluationTask:
    """One record of one case and the controllers to run on it."""

    case: EvaluationCase
    seed: int
    controllers: tuple[EvaluatedController, ...]


def _options(controller: EvaluatedController, excitation: FloorExcitation,
             config: SimulationConfig) -> dict[str, object]:
    """Factory options of ``controller`` on this record (see ``controllers``' docstring)."""
    from mreseat_control.registry import controller_options

    options = dict(controller.options)
    accepted = controller_options(controller.registry_name)
    if not controller.causal and "excitation" in accepted:
        options["excitation"] = excitation
    if "config" in accepted:
        # A causal law may know the coil (hardware, measured once), not the held-out occupant.
        options["config"] = config if not controller.causal else replace(config, occupant=None)
    return options


def run_task(task: EvaluationTask) -> list[SeedRun]:
    """Simulate every controller of ``task`` on its record (top-level: runs in a worker)."""
    from mreseat_control.registry import make_controller
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.run import simulate

    excitation = task.case.build_excitation(task.seed)
    config = task.case.config()
    out: list[SeedRun] = []
    for controller in task.controllers:
        start = time.perf_counter()
        built = make_controller(controller.registry_name,
                                **_options(controller, excitation, config))
        result = simulate(excitation, built, config)
        metrics = compute_metrics(result)
        out.append(SeedRun(task.case.name, task.seed, controller.name,
                           float(metrics.head_aw_m_s2), float(metrics.mean_current_a),
                           result.engine, time.perf_counter() - start))
    return out


def evaluation_tasks(cases: Sequence[EvaluationCase], *, limit_seeds: int = 3,
                     controllers: Sequence[EvaluatedController] | None = None,
                     ) -> list[EvaluationTask]:
    """The tasks of an evaluation, costly ones first (longest records first)."""
    if int(limit_seeds) != limit_seeds or limit_seeds < 1:
        msg = f"limit_seeds={limit_seeds!r} is out of range; expected an integer >= 1"
        raise ParameterError(msg)
    chosen = tuple(controllers) if controllers is not None else selected_controllers()
    cheap = tuple(c for c in chosen if not c.costly)
    costly = tuple(c for c in chosen if c.costly)
    heavy: list[EvaluationTask] = []
    light: list[EvaluationTask] = []
    for case in cases:
        for i, seed in enumerate(case.seeds):
            if cheap:
                light.append(EvaluationTask(case, seed, cheap))
            if i < limit_seeds:
                heavy += [EvaluationTask(case, seed, (c,)) for c in costly]
    heavy.sort(key=lambda t: (-t.case.duration_s, t.case.coil_time_constant_s is None))
    return heavy + light


def run_evaluation(cases: Sequence[EvaluationCase], *, limit_seeds: int = 3, jobs: int = 1,
                   controllers: Sequence[EvaluatedController] | None = None,
                   progress: Callable[[EvaluationTask], None] | None = None,
                   ) -> list[SeedRun]:
    """Run every task of the evaluation; ``jobs`` > 1 runs them in a process pool.

    ``progress`` is called in this process after each finished task.
    """
    tasks = evaluation_tasks(cases, limit_seeds=limit_seeds, controllers=controllers)
    if int(jobs) != jobs or jobs < 1:
        msg = f"jobs={jobs!r} is out of range; expected an integer >= 1"
        raise ParameterError(msg)
    runs: list[SeedRun] = []
    if jobs == 1:
        for task in tasks:
            runs += run_task(task)
            if progress is not None:
                progress(task)
        return runs
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from mreseat_core.worker_processes import worker_context

    # workers from the forkserver, never forked from this process (its threads' locks)
    with ProcessPoolExecutor(max_workers=int(jobs), mp_context=worker_context(
            ("mreseat_control.evaluation.run", "mreseat_plant.simulation.run"))) as pool:
        futures = {pool.submit(run_task, task): task for task in tasks}
        for future in as_completed(futures):
            runs += future.result()
            if progress is not None:
                progress(futures[future])
    return runs
