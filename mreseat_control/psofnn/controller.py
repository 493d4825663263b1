"""The PSO-FNN controller of the MRE seat (thesis sections 5.4-5.5, Figure 5.2).

The memberships are fixed at the PSO-trained ``alpha``, ``beta``
(:mod:`mreseat_control.psofnn.training`); at every step the layer-5 weights are moved toward
the *desired current* ``d`` (Eqs 5-28..5-31, ``eta = 0.1``), ``d`` being the best-current
map (thesis Figure 4.14) at the dominant floor frequency, which is estimated causally from
the floor acceleration (:class:`~mreseat_control.dominant_frequency.
DominantFrequencyEstimator`).

Every per-step path (:meth:`~PsoFnnController.step`, the split
:meth:`~PsoFnnController.command` / :meth:`~PsoFnnController.finish_step` of the controller
node, the offline :meth:`~PsoFnnController.offline_step`) evaluates the FNN with the one
fast kernel of :mod:`mreseat_control.fnn.kernel`, so all three give the same numbers to the
last bit, and the same as the reference evaluation followed by its learning step.

References
----------
.. [1] Thesis ch. 5, sections 5.4-5.5, Eqs 5-21..5-31, Figures 5.2-5.5.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mreseat_control.dominant_frequency import DominantFrequencyEstimator, EstimatorParameters
from mreseat_control.fnn.network import MamdaniFnn
from mreseat_control.limits import limit_current
from mreseat_control.psofnn.parameters import PsoFnnParameters, load_parameters
from mreseat_control.scheduled import CurrentMap, default_best_current_map
from mreseat_core.interfaces import Measurement, StepValues

__all__ = ["PsoFnnController", "make_psofnn_controller"]


class PsoFnnController:
    """The PSO-FNN controller: Mamdani FNN with online layer-5 back-propagation.

    Parameters
    ----------
    params
        Trained parameters (default: :func:`~mreseat_control.psofnn.parameters.
        load_parameters`).
    best_current_map
        The desired current of section 5.5.1 per frequency (default
        :func:`mreseat_control.scheduled.default_best_current_map`, taken at construction so
        that no control step pays for building it).
    learning
        Enable the back-propagation of Eqs 5-28..5-31 (False: the plain PSO-FLC).
    estimator
        Settings of the dominant-frequency estimator that feeds the desired current.

    Notes
    -----
    Inputs: ``a4`` = measured head acceleration [m/s^2] (section 5.4; section 5.5.1 calls it
    "frequency weighted", which a causal controller would need a filter for; we use the
    measured value, see docs/controllers.md), ``v_r`` = seat minus floor velocity [m/s].
    Learning starts once the estimator has a frequency; the update uses the unclamped
    ``O^5`` as in Eq. 5-28. The command is ``O^5`` limited to ``[0, COIL_MAX_CURRENT_A]``
    (section 5.4).
    """

    name = "psofnn"

    def __init__(self, params: PsoFnnParameters | None = None,
                 best_current_map: CurrentMap | None = None, *, learning: bool = True,
                 estimator: EstimatorParameters | None = None) -> None:
        self.params = params or load_parameters()
        self.fnn = MamdaniFnn(self.params.fnn)
        self.learning = bool(learning)
        self.best_current_map: CurrentMap = (best_current_map if best_current_map is not None
                                             else default_best_current_map())
        self.estimator = DominantFrequencyEstimator(estimator)
        self._kernel = self.fnn.fast_raw_learn(self.params.learning_rate)
        self._freq_seen: float | None = None
        self._desired_a: float | None = None
        # command() -> finish_step(): (floor acceleration [m/s^2], dt_s [s], O^5 [A])
        self._pending: tuple[float, float, float] | None = None

    @property
    def desired_current_a(self) -> float | None:
        """Latest desired current ``d`` [A], None before the first frequency estimate."""
        return self._desired_a

    def reset(self) -> None:
        """Restore the trained layer-5 weights and forget the frequency history."""
        self.fnn.reset_weights()
        self.estimator.reset()
        self._freq_seen = None
        self._desired_a = None
        self._pending = None

    def command(self, measurement: Measurement, dt_s: float) -> float:
        """The command of :meth:`step` [A], before its learning (:meth:`finish_step`).

        The kernel keeps ``O^4`` for the later learning step; the frequency estimate and the
        weight update, which only the next command depends on, wait for
        :meth:`finish_step`. ``command`` + ``finish_step`` equal :meth:`step` to the last bit
        (``tests/test_psofnn.py``): the controller node publishes in between, keeping the
        estimator's periodic spectrum refresh off the sensor-to-command path.
        """
        if self._pending is not None:
            self.finish_step()
        # float(): numpy scalars would make the kernel's arithmetic much slower
        o5 = self._kernel(float(measurement.head_accel_m_per_s2),
                          float(measurement.relative_velocity_m_per_s))
        self._pending = (measurement.floor_accel_m_per_s2, dt_s, o5)
        return limit_current(o5)

    def finish_step(self) -> None:
        """The online learning of the step :meth:`command` began (Eqs 5-28..5-31)."""
        pending = self._pending
        if pending is None:
            return
        self._pending = None
        floor_accel, dt_s, o5 = pending
        desired = self._desired_after(floor_accel, dt_s)
        if desired is not None:
            self.fnn.learn(desired, o5, self.params.learning_rate)

    def _desired_after(self, floor_accel_m_per_s2: float, dt_s: float) -> float | None:
        """Desired current ``d`` [A] after the estimator took this floor sample; None while
        it has no frequency, or without learning."""
        if not self.learning:
            return None
        f = self.estimator.update(floor_accel_m_per_s2, dt_s)
        if f is None:
            return None
        if f != self._freq_seen:
            self._freq_seen = f
            self._desired_a = float(self.best_current_map.current_a(f))
        return self._desired_a

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """FNN command [A] for this step, then one back-propagation update.

        The same ``O^5`` and layer-5 weights as the reference ``raw_output`` followed by
        ``learn``, to the last bit
        (``tests/test_psofnn.py::test_step_equals_reference_raw_output_and_learn``).
        """
        if self._pending is not None:
            self.finish_step()
        desired = self._desired_after(measurement.floor_accel_m_per_s2, dt_s)
        o5 = self._kernel(float(measurement.head_accel_m_per_s2),
                          float(measurement.relative_velocity_m_per_s), desired)
        return limit_current(o5)

    def prewarm(self, dt_s: float) -> None:
        """Build, before the loop, what the first steps at ``dt_s`` [s] would build.

        The estimator's spectral tables of every history length it analyses while its window
        fills (:meth:`DominantFrequencyEstimator.prewarm`); changes no result.
        """
        if self.learning:
            self.estimator.prewarm(dt_s)

    def offline_step(self, floor_accel_m_per_s2: NDArray[np.float64],
                     dt_s: float) -> StepValues:
        """The offline fast path (:class:`mreseat_core.interfaces.OfflineStepController`).

        The same commands, weights and end state as calling :meth:`step` once per sample
        of the record, to the last bit (``tests/test_fast_closed_loop.py``). The
        desired-current sequence is computed before the run: the dominant-frequency
        estimate depends only on the floor acceleration, and
        :meth:`DominantFrequencyEstimator.run_changes` gives, for the whole record at once,
        the causal estimate :meth:`step` would have after each sample. Each call then costs
        one kernel evaluation with its learning step.
        """
        size = int(np.asarray(floor_accel_m_per_s2).size)
        desired = (self._desired_sequence(floor_accel_m_per_s2, dt_s, size) if self.learning
                   else [None] * size)
        kernel = self._kernel
        next_desired = iter(desired).__next__

        def step_values(time_s: float, head_accel_m_per_s2: float,
                        seat_accel_m_per_s2: float, floor_accel_m_per_s2: float,
                        seat_velocity_m_per_s: float, floor_velocity_m_per_s: float,
                        relative_velocity_m_per_s: float, mre_deflection_m: float,
                        coil_current_a: float) -> float:
            o5 = kernel(head_accel_m_per_s2, relative_velocity_m_per_s, next_desired())
            return limit_current(o5)

        return step_values

    def _desired_sequence(self, floor_accel_m_per_s2: NDArray[np.float64], dt_s: float,
                          size: int) -> list[float | None]:
        """The desired current :meth:`step` would use at each sample of the record."""
        before, changes = self.estimator.run_changes(floor_accel_m_per_s2, dt_s)
        seen = self._freq_seen
        current = self._desired_a
        current_a = self.best_current_map.current_a
        # What step() does with each estimate f: d = map(f), recomputed when f changes.
        desired: list[float | None] = []
        value: float | None = None
        if before is not None:
            if before != seen:
                seen, current = before, float(current_a(before))
            value = current
        last = 0
        for index, f in changes:
            desired.extend([value] * (index - last))
            last = index
            if f is None:
                value = None
                continue
            if f != seen:
                seen, current = f, float(current_a(f))
            value = current
        desired.extend([value] * (size - last))
        self._freq_seen = seen
        self._desired_a = current
        return desired


def make_psofnn_controller(parameters_path: str | Path | None = None, *,
                           learning: bool = True) -> PsoFnnController:
    """Registry factory: a :class:`PsoFnnController` from a parameter file (default packaged)."""
    return PsoFnnController(load_parameters(parameters_path), learning=learning)
