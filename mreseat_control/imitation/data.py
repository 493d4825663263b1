"""Training pairs of the learned policy: the limit's currents beside the causal features.

For one evaluation record (an :class:`~mreseat_control.evaluation.cases.EvaluationCase`
and a seed) the per-step limit (:func:`~mreseat_control.optimal.limit.semi_active_limit`,
read from its disk cache when it was computed before, e.g. by ``mreseat compare-thesis
--controllers``) is replayed through :func:`~mreseat_plant.simulation.run.simulate` with the
case's config, exactly as the evaluation's ``limit`` row runs it; at every step the features
of :class:`~mreseat_control.imitation.features.ImitationFeatures` are computed from that
step's measurement (a causal law's view: the default occupant, the case's coil), and paired
with the limit's current of the same step (the command the step returns).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from mreseat_control.evaluation.cases import EvaluationCase
from mreseat_control.imitation.features import ImitationFeatures
from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_core.interfaces import Measurement

__all__ = ["RecordPairs", "record_pairs"]


@dataclass(frozen=True, slots=True)
class RecordPairs:
    """The (features, limit current) pairs of one record."""

    case: str
    seed: int
    features: NDArray[np.float64]
    """(N, D), one row per control step."""
    currents_a: NDArray[np.float64]
    """The limit's current of each step [A] (N,)."""
    feature_names: tuple[str, ...]
    """The names of the feature columns."""

    @property
    def targets(self) -> NDArray[np.float64]:
        """``I / I_max`` in ``[0, 1]``."""
        return np.clip(self.currents_a / COIL_MAX_CURRENT_A, 0.0, 1.0)


class _ReplayRecorder:
    """Replays the limit's currents and records the features of every step."""

    def __init__(self, currents_a: NDArray[np.float64], features: ImitationFeatures) -> None:
        self.name = "limit-replay"
        self.currents_a = currents_a
        self.features = features
        self.rows: list[NDArray[np.float64]] = []
        self.commands: list[float] = []

    def reset(self) -> None:
        self.features.reset()
        self.rows.clear()
        self.commands.clear()

    def step(self, measurement: Measurement, dt_s: float) -> float:
        k = min(len(self.commands), self.currents_a.size - 1)
        self.rows.append(self.features.update(measurement, dt_s).copy())
        command = float(self.currents_a[k])
        self.commands.append(command)
        return command


def record_pairs(case: EvaluationCase, seed: int, *, cache: bool = True) -> RecordPairs:
    """The pairs of ``case`` on ``seed`` (module docstring); solves the limit if not cached."""
    from mreseat_control.optimal.limit import semi_active_limit
    from mreseat_plant.simulation.run import simulate

    excitation = case.build_excitation(seed)
    config = case.config()
    limit = semi_active_limit(excitation, config, cache=cache)
    features = ImitationFeatures(config=replace(config, occupant=None))
    recorder = _ReplayRecorder(np.asarray(limit.currents_a, dtype=float), features)
    simulate(excitation, recorder, config, engine="step")
    return RecordPairs(case.name, int(seed), np.asarray(recorder.rows, dtype=float),
                       np.asarray(recorder.commands, dtype=float), features.names)
