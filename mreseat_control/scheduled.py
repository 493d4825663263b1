"""Frequency-scheduled controller: the best-current map applied to the dominant floor frequency.

Not in the thesis; a baseline that does, openly, what the PSO-FNN's back-propagation
target does (section 5.5.1 "desired current"): estimate the dominant excitation frequency
from the floor acceleration, causally (:class:`~mreseat_control.dominant_frequency.
DominantFrequencyEstimator`), and command the current that minimises the floor-to-head
transmissibility at that frequency (:class:`~mreseat_plant.mre.suspension.BestCurrentMap`,
thesis Figure 4.14).
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from mreseat_control.dominant_frequency import DominantFrequencyEstimator, EstimatorParameters
from mreseat_core.interfaces import Measurement
from mreseat_core.validation import require_non_negative

if TYPE_CHECKING:
    from mreseat_plant.mre.suspension import BestCurrentMap

__all__ = ["CurrentMap", "ScheduledController", "default_best_current_map"]


class CurrentMap(Protocol):
    """A desired current per excitation frequency, e.g. :class:`~mreseat_plant.mre.
    suspension.BestCurrentMap` (thesis Figure 4.14)."""

    def current_a(self, freq_hz: float, /) -> float | NDArray[np.float64]:
        """The current [A] for the frequency ``freq_hz`` [Hz]."""
        ...


@lru_cache(maxsize=1)
def default_best_current_map() -> BestCurrentMap:
    """The best-current map of the packaged isolator (built once per process).

    Controllers take it at construction, so that no control step (e.g. in a ROS callback)
    pays for building it.
    """
    from mreseat_plant.mre.suspension import best_current_map

    return best_current_map()


class ScheduledController:
    """Command ``best_current_map.current_a(f_dominant)``; ``fallback_current_a`` before the
    first estimate.

    Parameters
    ----------
    best_current_map
        Object with ``current_a(freq_hz) -> A`` (e.g. :func:`mreseat_plant.mre.suspension.
        best_current_map`); default :func:`default_best_current_map`, taken at construction.
    estimator
        Settings of the dominant-frequency estimator.
    fallback_current_a
        Command before an estimate exists [A].
    """

    name = "scheduled"

    def __init__(self, best_current_map: CurrentMap | None = None,
                 estimator: EstimatorParameters | None = None,
                 fallback_current_a: float = 0.0) -> None:
        self.fallback_current_a = require_non_negative("fallback_current_a",
                                                       fallback_current_a, "A")
        self.best_current_map: CurrentMap = (best_current_map if best_current_map is not None
                                             else default_best_current_map())
        self.estimator = DominantFrequencyEstimator(estimator)
        self._freq_seen: float | None = None
        self._current_a = self.fallback_current_a

    def reset(self) -> None:
        """Forget the frequency history."""
        self.estimator.reset()
        self._freq_seen = None
        self._current_a = self.fallback_current_a

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """Update the estimate with the floor acceleration and return the scheduled current."""
        f = self.estimator.update(measurement.floor_accel_m_per_s2, dt_s)
        if f is not None and f != self._freq_seen:
            self._freq_seen = f
            self._current_a = float(self.best_current_map.current_a(f))
        return self._current_a
