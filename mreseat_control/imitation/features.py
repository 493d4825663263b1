"""The causal features of the learned policy: what the controller node can know at step k.

The feature vector at step ``k`` is built from the measurements up to and including step
``k`` only (:class:`mreseat_core.interfaces.Measurement`), through the clipped-optimal law's
own estimator (:class:`~mreseat_control.clipped_optimal.ClippedOptimalController`, default
options), which is run as a feature extractor:

* ``xi`` (12): the steady-state Kalman estimate of the 6-DOF seat + 4-DOF occupant state
  relative to the floor (:class:`~mreseat_control.causal_model.SeatObserver`: displacements
  ``q_<dof>`` and velocities ``dq_<dof>``). docs/controllers.md ("What the optimal current
  does") shows the limit's switching follows the occupant's state, not a sign rule of the
  seat's own signals, so the whole body state is given;
* ``wk_<i>`` (8): the Wk filter's states driven by the measured head acceleration (exact);
* ``floor_residual`` and ``h<i>_re``, ``h<i>_im`` (1 + 16): the floor model's states (the
  residual beyond the RLS-tracked Table 5.1 harmonics, and the harmonics' phasors);
* ``lq_force_n``, ``clipped_current_a``: the LQ force and the clipped-optimal current;
* ``floor_accel``, ``head_accel``, ``seat_accel``: the raw measured accelerations.

The measured coil current is **not** a feature (it drives the observer's prediction only):
the limit's pulses last 10-70 ms, so the previous current predicts the next one on about
nine steps in ten, and a policy given it learns to copy its last action and never when to
start a pulse (the "copycat" failure of behavioural cloning, de Haan, Jayaraman & Levine,
"Causal confusion in imitation learning", NeurIPS 2019).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mreseat_control.clipped_optimal import ClippedOptimalController
from mreseat_core.interfaces import Measurement
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["FEATURE_SET", "ImitationFeatures"]

FEATURE_SET = "clipped-optimal-observer-v1"
"""Name of this feature set (stored with a trained policy, checked when it is loaded)."""


class ImitationFeatures:
    """Causal feature vectors, one per control step (module docstring).

    Parameters
    ----------
    config, plant, dt_s
        As :class:`~mreseat_control.clipped_optimal.ClippedOptimalController` (the coil
        model is hardware the law may know; the occupant is the default one).
    """

    def __init__(self, *, config: SimulationConfig | None = None,
                 plant: DiscretePlant | None = None, dt_s: float = 1e-3) -> None:
        # the features the packaged policy was trained on: the nominal rotor speed and the
        # config's occupant
        self.estimator = ClippedOptimalController(config=config, plant=plant, dt_s=dt_s,
                                                  track_rotor_speed=False,
                                                  estimate_occupant=False)
        self.names = self._names()
        self._out = np.zeros(len(self.names))
        self._n_state = self.estimator.augmented_state.size

    def _names(self) -> tuple[str, ...]:
        est = self.estimator
        dofs = tuple(est.model.plant.dof_names)
        n_wk = est.seat.n_state - est.model.n_state
        n_h = len(est.harmonics_hz)
        return (tuple(f"q_{d}" for d in dofs) + tuple(f"dq_{d}" for d in dofs)
                + tuple(f"wk_{i}" for i in range(n_wk)) + ("floor_residual",)
                + tuple(f"h{i}_{part}" for i in range(n_h) for part in ("re", "im"))
                + ("lq_force_n", "clipped_current_a", "floor_accel", "head_accel",
                   "seat_accel"))

    @property
    def dt_s(self) -> float:
        """The control step the estimator's model is built for [s]."""
        return self.estimator.dt_s

    def prewarm(self, dt_s: float) -> None:
        """Build the estimator's model for the node's step now."""
        self.estimator.prewarm(dt_s)

    def reset(self) -> None:
        """Forget the estimator's states."""
        self.estimator.reset()

    @property
    def last(self) -> NDArray[np.float64]:
        """The feature vector of the last :meth:`update` (a view)."""
        return self._out

    def update(self, measurement: Measurement, dt_s: float) -> NDArray[np.float64]:
        """The feature vector of this step (a view: overwritten by the next call)."""
        est = self.estimator
        current = est.step(measurement, dt_s)
        out = self._out
        n = self._n_state
        out[:n] = est.augmented_state
        out[n] = est.last_desired_force_n
        out[n + 1] = current
        out[n + 2] = measurement.floor_accel_m_per_s2
        out[n + 3] = measurement.head_accel_m_per_s2
        out[n + 4] = measurement.seat_accel_m_per_s2
        return out
