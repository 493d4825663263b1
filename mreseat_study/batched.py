"""The cases of a task that run together on the vectorised batch engine, and their rows.

A study's cases differ by floor (seed, rotor speed, amplitude), occupant and springs, the
usual axes; :func:`~mreseat_plant.simulation.batch_cases.simulate_cases` steps such cases
side by side (per-case floors and plants) and is bit-for-bit the lean engine of each. So a
case is run in a group when the one-case path would run it on the lean engine too:

1. its controller's factory has an exact vectorised form
   (:class:`mreseat_core.interfaces.VectorisedController`: today stiffness switching; the
   passive seat and on-off skyhook also have one, but ``simulate`` runs them on the constant
   and switching engines, which agree with the lean recursion to ~2e-12 only, so they stay
   on their own engines) and tunes nothing on the case's record;
2. ``choose_engine("auto", ...)`` picks the lean engine for it (ideal coil, fixed MRE
   frequency, no constant or switching special case);
3. it shares the group key of :func:`group_hint` (controller, options, record length,
   rate, discretisation) and the plant's :func:`plant_signature` with at least
   :data:`MIN_GROUP_CASES` - 1 other cases of the task (fewer run faster one at a time).

Everything else, and any group whose batched run or metrics raise, runs one case at a time
(:func:`~mreseat_study.run_case.run_case`, with its retry), so a row does not depend on
whether its case was batched, nor on the task it was in: every column is equal bit for bit
(``engine`` is ``"lean"`` either way: the batched arithmetic is the lean engine's) except
``run_time_s``, which for a batched case is the group's wall time (building every case's
inputs, the batched run, every case's metrics) divided by the number of cases in the group
(every case of a group has the same value).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

from mreseat_control.registry import controller_factory, controller_options
from mreseat_core.errors import MreseatError
from mreseat_core.interfaces import VectorisedController
from mreseat_plant.simulation.batch_cases import plant_signature, simulate_cases
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.results import SimulationResult
from mreseat_plant.simulation.run import choose_engine
from mreseat_study.build import RunInputs, build_controller, build_excitation, build_plant
from mreseat_study.cases import Case

__all__ = ["MAX_GROUP_CASES", "MAX_GROUP_SAMPLES", "MIN_GROUP_CASES", "Group", "group_cap",
           "group_hint", "plan_groups", "run_groups"]

Rows = list[dict[str, object]]

logger = logging.getLogger(__name__)

MIN_GROUP_CASES = 10
"""Fewest cases a group runs with on the batch engine; fewer run alone. A step of the batch
loop costs about as much as 7-9 lean steps plus a little per case (numpy's per-call overhead
on small arrays), so below about 9 cases one at a time is faster (measured on 10 s
stiffness-switching runs, docs/studies.md)."""

MAX_GROUP_CASES = 64
"""Most cases of one group (and of one task of a group, ``make_batches``)."""

MAX_GROUP_SAMPLES = 700_000
"""Most case-samples of one group: its arrays hold about 0.2 MB per simulated second and
case at 1 kHz, so 64 cases of 10 s take about 130 MB; longer records make smaller groups
(below :data:`MIN_GROUP_CASES`: none, every case runs alone)."""


def group_cap(case: Case) -> int:
    """Most cases a group of ``case``'s kind holds (:data:`MAX_GROUP_SAMPLES`)."""
    values = case.values
    n = round(float(values.get("duration_s") or 10.0)  # type: ignore[arg-type]
              * float(values.get("fs_hz") or 1000.0)) + 1  # type: ignore[arg-type]
    return max(1, min(MAX_GROUP_CASES, MAX_GROUP_SAMPLES // max(1, n)))


@lru_cache(maxsize=64)
def _vectorised(name: str) -> bool:
    """True when controller ``name`` has a vectorised form and tunes nothing per case."""
    try:
        factory = controller_factory(name)
    except MreseatError:
        return False
    return (callable(getattr(factory, "batch_controller", None))
            and "excitation" not in controller_options(name))


def group_hint(case: Case) -> tuple[object, ...] | None:
    """What cases must share to run together (from the case's values), or None: never batched.

    Floors, occupants and springs may differ; controller, its options, record length, rate
    and discretisation may not.
    """
    values = case.values
    name = str(values.get("controller", "passive"))
    if not _vectorised(name):
        return None
    return (name, json.dumps(case.controller_options, sort_keys=True, default=repr),
            values.get("duration_s"), values.get("fs_hz"), values.get("discretisation"),
            values.get("excitation") == "csv")


def plan_groups(cases: Sequence[Case],
                min_group: int = MIN_GROUP_CASES) -> tuple[list[list[Case]], list[Case]]:
    """``(groups, singles)``: the cases of one task that may run together, and the others.

    A group has at least ``min_group`` (>= 2) and at most :func:`group_cap` cases of one
    :func:`group_hint` (in task order); the engine check (the lean engine, equal plant
    signatures) is made when the group runs.
    """
    least = max(2, int(min_group))
    by_hint: dict[tuple[object, ...], list[Case]] = {}
    singles: list[Case] = []
    for case in cases:
        hint = group_hint(case)
        if hint is None:
            singles.append(case)
        else:
            by_hint.setdefault(hint, []).append(case)
    groups = []
    for members in by_hint.values():
        cap = group_cap(members[0])
        for chunk in (members[i:i + cap] for i in range(0, len(members), cap)):
            if len(chunk) >= least:
                groups.append(chunk)
            else:
                singles.extend(chunk)
    return groups, singles


@dataclass(frozen=True)
class Group:
    """Cases built and checked to run together: the inputs of each, in order."""

    cases: tuple[Case, ...]
    inputs: tuple[RunInputs, ...]


def _candidate(case: Case) -> RunInputs | None:
    """The case's inputs when the one-case path would run it on the lean engine, else None."""
    values = case.values
    config = SimulationConfig(discretisation=str(values.get("discretisation", "foh")))
    try:
        plant = build_plant(values, config)
        excitation = build_excitation(values)
        controller = build_controller(str(values.get("controller")), case.controller_options,
                                      excitation, config, plant, values=values)
        if not isinstance(controller, VectorisedController):
            return None
        if choose_engine("auto", controller, config, plant).engine != "lean":
            return None
    except Exception:  # the one-case path meets (and records) the same error
        return None
    return RunInputs(excitation, plant, config, controller)


def _split(cases: Sequence[Case], least: int) -> tuple[list[Group], list[Case]]:
    """The cases that pass :func:`_candidate`, grouped by config, plant signature, length."""
    keyed: dict[tuple[object, ...], list[tuple[Case, RunInputs]]] = {}
    rest: list[Case] = []
    for case in cases:
        inputs = _candidate(case)
        if inputs is None:
            rest.append(case)
            continue
        key = (inputs.config, plant_signature(inputs.plant), inputs.excitation.n_samples)
        keyed.setdefault(key, []).append((case, inputs))
    groups = []
    for members in keyed.values():
        if len(members) >= least:
            groups.append(Group(tuple(c for c, _ in members), tuple(i for _, i in members)))
        else:
            rest.extend(c for c, _ in members)
    return groups, rest


def _run_group(group: Group) -> list[SimulationResult]:
    controller = group.inputs[0].controller
    if not isinstance(controller, VectorisedController):  # checked by _candidate
        msg = f"controller {controller!r} has no vectorised form"
        raise TypeError(msg)
    return simulate_cases(
        [i.excitation for i in group.inputs], [i.plant for i in group.inputs],
        controller.batch_controller(len(group.cases)), group.inputs[0].config,
        controller_names=[i.controller.name for i in group.inputs])


def run_groups(cases: Sequence[Case], *,
               row_of: Callable[[Case, SimulationResult], dict[str, object]],
               single: Callable[[Case], dict[str, object]],
               min_group: int = MIN_GROUP_CASES) -> Rows:
    """The rows of a task's cases: groups on the batch engine, the rest one at a time.

    ``row_of(case, result)`` makes a batched case's row from its ``SimulationResult``
    without ``run_time_s`` (it may raise: that case then runs alone); ``single(case)`` is
    the one-case path; ``min_group``: see :func:`plan_groups`. Rows come back in
    ``case_index`` order.
    """
    candidates, singles = plan_groups(cases, min_group)
    rows: Rows = []
    alone = list(singles)
    for members in candidates:
        start = time.perf_counter()
        groups, rest = _split(members, max(2, int(min_group)))
        alone.extend(rest)
        batched: Rows = []
        for group in groups:
            try:
                results = _run_group(group)
            except Exception as err:  # a batched run that fails: its cases run (and fail) alone
                logger.debug("batch of %d cases failed (%s); they run one at a time",
                             len(group.cases), err)
                alone.extend(group.cases)
                continue
            logger.debug("batch path: %d cases of %s run together", len(group.cases),
                         group.inputs[0].controller.name)
            for case, result in zip(group.cases, results, strict=True):
                try:
                    batched.append(row_of(case, result))
                except Exception:  # its metrics fail: the one-case path records that
                    alone.append(case)
        share = (time.perf_counter() - start) / max(1, len(batched))
        for row in batched:
            row["run_time_s"] = share
        rows.extend(batched)
    rows.extend(single(case) for case in alone)
    rows.sort(key=lambda r: int(r["case_index"]))  # type: ignore[call-overload]
    return rows
