"""The seat model the causal model-based controllers run inside themselves.

What the clipped-optimal and the model-predictive laws share: the 6-DOF seat plant of
:mod:`mreseat_plant.simulation.plant` written in coordinates **relative to the floor**, the
ISO 2631-1 Wk filter as a discrete state space, and a steady-state Kalman observer of the
relative state from the signals a rig measures (:class:`mreseat_core.interfaces.Measurement`).

Relative coordinates
--------------------
With ``q = x - 1 x0`` (every DOF's displacement relative to the floor) and
``xi = [q, q']``, the plant of thesis Eqs 5-1..5-11 (``z' = A(k, c) z + B(k, c) [x0, x0']``)
becomes ::

    xi' = A(k, c) xi + e a0,     e = [0; -1],

because every spring and damper force depends on relative motion only
(``A T + B = [1 x0'; 0]`` for the rigid-body map ``T``; checked by a test). The floor
acceleration ``a0`` is measured, so it is a known input, and no floor displacement is
needed. Every absolute acceleration is then ``C xi`` plus the MRE force on the connector:
the head and seat accelerations are ``C_head xi`` and ``C_seat xi`` (the MRE touches
neither), and the MRE force is Eq. 5-19, ``F = k(I) (x0 - xc) + c(I) (x0' - xc') =
-k(I) q_c - c(I) q_c'``.

Each current level is discretised exactly with a first-order hold of ``a0`` (the same
hold as the simulation's ``"foh"`` plant, :func:`discretise_relative`), on a grid of
``level_step_a`` (10 mA by default; the plant itself quantises to 1 mA).

Observer
--------
Measured: the MRE deflection ``q_c``, the seat-floor relative velocity ``q_s'``, the head
and seat accelerations. The observer predicts with the level of the measured coil current
and corrects with one steady-state Kalman gain ``L`` (from the discrete Riccati equation at
0 A; process noise: an unmodelled floor acceleration of ``process_noise_m_s2`` rms;
measurement noise: ``measurement_noise`` rms per channel). The same gain is used at every
level; that the error dynamics ``(I - L H) Phi(I)`` are stable at every level is checked
when the observer is built.

References
----------
.. [1] Y. Wang, thesis, Eqs 5-1..5-11 and 5-19 (plant and MRE force).
.. [2] G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*,
   3rd ed., sections 6.3 (hold equivalents) and 9.5 (Kalman filter, steady state).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.signal
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_positive
from mreseat_iso2631.digital import digital_sos
from mreseat_plant.simulation.config import SimulationConfig, default_plant_for
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["DEFAULT_MEASUREMENT_NOISE", "RelativeSeatModel", "SeatObserver",
           "WeightingStateSpace", "discretise_relative", "plant_at_step",
           "weighting_state_space"]

def plant_at_step(plant: DiscretePlant | None, config: SimulationConfig,
                  dt_s: float) -> DiscretePlant:
    """The model a causal law runs inside itself: ``plant`` where it steps at ``dt_s``, else
    the config's default plant at ``dt_s`` (the node's control step may differ)."""
    if plant is not None and abs(plant.dt_s - dt_s) < 1e-12:
        return plant
    return default_plant_for(config, dt_s)


DEFAULT_MEASUREMENT_NOISE = (1e-5, 1e-4, 1e-2, 1e-2)
"""Rms sensor noise assumed by the observer: MRE deflection [m], relative velocity [m/s],
head and seat acceleration [m/s^2] (a LVDT, a velocity pick-up, two accelerometers)."""


@dataclass(frozen=True, slots=True)
class WeightingStateSpace:
    """A discrete weighting filter ``w[k+1] = a w[k] + b u[k]``, ``y[k] = c w[k] + d u[k]``."""

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    """Shape (n,)."""
    c: NDArray[np.float64]
    """Shape (n,)."""
    d: float

    @property
    def n_state(self) -> int:
        """Number of filter states."""
        return int(self.a.shape[0])

    def filter(self, signal: NDArray[np.float64]) -> NDArray[np.float64]:
        """The filtered signal from a zero state (equals ``scipy.signal.sosfilt``)."""
        w = np.zeros(self.n_state)
        out = np.empty(signal.size)
        for k, u in enumerate(np.asarray(signal, dtype=float)):
            out[k] = self.c @ w + self.d * u
            w = self.a @ w + self.b * u
        return out


def weighting_state_space(name: str, fs_hz: float) -> WeightingStateSpace:
    """The causal digital weighting ``name`` of :mod:`mreseat_iso2631.digital` as a state space.

    The second-order sections of :func:`mreseat_iso2631.digital.digital_sos` (the filters
    every aw of this project is computed with) are realised one by one
    (``scipy.signal.tf2ss``) and cascaded, so the output equals ``apply_weighting``.
    """
    sos = digital_sos(name, fs_hz)
    a = np.zeros((0, 0))
    b = np.zeros(0)
    c = np.zeros(0)
    d = 1.0
    for row in sos:
        sa, sb, sc, sd = scipy.signal.tf2ss(row[:3], row[3:])
        sb, sc, sdf = sb[:, 0], sc[0], float(sd[0, 0])
        n, m = a.shape[0], sa.shape[0]
        # x_new = [x; s]: s[k+1] = sa s + sb (c x + d u); y = sc s + sd (c x + d u)
        a_new = np.zeros((n + m, n + m))
        a_new[:n, :n] = a
        a_new[n:, :n] = np.outer(sb, c)
        a_new[n:, n:] = sa
        b = np.concatenate([b, sb * d])
        c = np.concatenate([sdf * c, sc])
        a, d = a_new, sdf * d
    return WeightingStateSpace(a=a, b=b, c=c, d=d)


def discretise_relative(a: NDArray[np.float64], e: NDArray[np.float64], dt_s: float
                        ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(phi, gamma0, gamma1)`` of ``x' = a x + e u`` with a first-order hold of ``u``.

    ``x[k+1] = phi x[k] + gamma0 u[k] + gamma1 u[k+1]`` (Franklin, Powell & Workman 6.3.2),
    exact for a piecewise-linear scalar input ``u``; ``a`` may be stacked (..., n, n).
    """
    a = np.asarray(a, dtype=float)
    n = a.shape[-1]
    lead = a.shape[:-2]
    block = np.zeros((*lead, n + 2, n + 2))
    block[..., :n, :n] = a * dt_s
    block[..., :n, n] = e * dt_s
    block[..., n, n + 1] = 1.0
    ex = scipy.linalg.expm(block)
    phi = ex[..., :n, :n]
    g1 = ex[..., :n, n]
    g2 = ex[..., :n, n + 1]
    return phi, g1 - g2, g2


class RelativeSeatModel:
    """The seat plant relative to the floor, at a grid of coil currents (module docstring).

    Parameters
    ----------
    plant : DiscretePlant
        The plant whose model and MRE law are used (its step is the controller's step).
    mre_freq_hz : float
        Frequency at which ``G'``, ``G''`` are evaluated (the simulation's fixed frequency).
    level_step_a : float
        Current grid of the discretised levels [A].
    """

    def __init__(self, plant: DiscretePlant, mre_freq_hz: float = 10.0,
                 level_step_a: float = 0.01) -> None:
        self.plant = plant
        self.dt_s = plant.dt_s
        self.mre_freq_hz = require_positive("mre_freq_hz", mre_freq_hz, "Hz")
        self.level_step_a = require_positive("level_step_a", level_step_a, "A")
        n_levels = round(plant.max_current_a / self.level_step_a) + 1
        if n_levels < 2:
            msg = (f"level_step_a={level_step_a!r} is out of range; expected a step below the "
                   f"coil's {plant.max_current_a} A")
            raise ParameterError(msg)
        self.currents_a = np.minimum(np.arange(n_levels) * self.level_step_a,
                                     plant.max_current_a)
        self.stiffness_n_per_m = np.asarray(
            plant.mre.stiffness_n_per_m(self.currents_a, self.mre_freq_hz), dtype=float)
        self.damping_n_s_per_m = np.asarray(
            plant.mre.damping_n_s_per_m(self.currents_a, self.mre_freq_hz), dtype=float)
        n_dof = plant.n_dof
        self.n_dof = n_dof
        self.n_state = plant.n_state
        self.connector_index = plant.connector_index
        self.seat_index = plant.seat_index
        self.e = np.zeros(self.n_state)
        self.e[n_dof:] = -1.0
        self.a = np.stack([plant.continuous(k, c)[0] for k, c in
                           zip(self.stiffness_n_per_m, self.damping_n_s_per_m, strict=True)])
        self.phi, self.gamma0, self.gamma1 = discretise_relative(self.a, self.e, self.dt_s)
        self.head_row = np.ascontiguousarray(plant.accel_from_state[plant.head_index])
        self.seat_row = np.ascontiguousarray(plant.accel_from_state[plant.seat_index])
        # Force input on the connector (for the LQ design): xi_c'' += F / m_c.
        self.force_column = np.zeros(self.n_state)
        self.force_column[n_dof + self.connector_index] = 1.0 / plant.connector_mass_kg
        # Measured channels: q_c, q_s', a_head, a_seat.
        h = np.zeros((4, self.n_state))
        h[0, self.connector_index] = 1.0
        h[1, n_dof + self.seat_index] = 1.0
        h[2] = self.head_row
        h[3] = self.seat_row
        self.measurement_matrix = h

    @property
    def n_levels(self) -> int:
        """Number of current levels of the grid."""
        return int(self.currents_a.size)

    def level_index(self, current_a: float) -> int:
        """Index of the grid level nearest ``current_a`` [A] (clamped to the grid)."""
        i = round(current_a / self.level_step_a)
        return min(max(i, 0), self.n_levels - 1)

    def mre_force_n(self, level: int, deflection_m: float, deflection_rate_m_s: float) -> float:
        """Eq. 5-19 at a grid level: ``F = -k q_c - c q_c'`` [N] (``q_c = xc - x0``)."""
        return float(-self.stiffness_n_per_m[level] * deflection_m
                     - self.damping_n_s_per_m[level] * deflection_rate_m_s)


class SeatObserver:
    """Steady-state Kalman observer of the relative seat state (module docstring).

    Parameters
    ----------
    model : RelativeSeatModel
    process_noise_m_s2 : float
        Rms of the floor acceleration the model misses (enters like ``a0``) [m/s^2].
    measurement_noise : (float, float, float, float)
        Rms noise of deflection [m], relative velocity [m/s], head and seat accel [m/s^2].
    """

    def __init__(self, model: RelativeSeatModel, *, process_noise_m_s2: float = 0.05,
                 measurement_noise: tuple[float, float, float, float] = DEFAULT_MEASUREMENT_NOISE
                 ) -> None:
        self.model = model
        q_std = require_positive("process_noise_m_s2", process_noise_m_s2, "m/s^2")
        r_std = np.asarray(measurement_noise, dtype=float)
        if r_std.shape != (4,) or not np.all(np.isfinite(r_std)) or np.any(r_std <= 0.0):
            msg = (f"measurement_noise={measurement_noise!r} is out of range; expected four "
                   "positive rms values (m, m/s, m/s^2, m/s^2)")
            raise ParameterError(msg)
        h = model.measurement_matrix
        phi0 = model.phi[0]
        g = model.gamma0[0] + model.gamma1[0]
        q = np.outer(g, g) * q_std**2 + np.eye(model.n_state) * 1e-16
        r = np.diag(r_std**2)
        p = scipy.linalg.solve_discrete_are(phi0.T, h.T, q, r)
        # Filter (measurement-update) gain of the predicted covariance p.
        self.gain = p @ h.T @ np.linalg.inv(h @ p @ h.T + r)
        correct = np.eye(model.n_state) - self.gain @ h
        radius = max(float(np.max(np.abs(np.linalg.eigvals(correct @ model.phi[i]))))
                     for i in range(model.n_levels))
        if radius >= 1.0:
            msg = (f"the observer's error dynamics are unstable at some current level "
                   f"(spectral radius {radius:.6f}); expected < 1")
            raise ParameterError(msg)
        self.error_spectral_radius = radius
        n = model.n_state
        # One product per step: xi = M_i @ [xi_prev, a0_prev, a0, y].
        self._update = np.concatenate(
            [correct @ model.phi, (correct @ model.gamma0[..., None]),
             (correct @ model.gamma1[..., None]),
             np.broadcast_to(self.gain, (model.n_levels, n, 4))], axis=2)
        self._w = np.zeros(n + 6)
        self.reset()

    def reset(self) -> None:
        """Start from the floor's rest (every mass moving with the floor)."""
        self.state = np.zeros(self.model.n_state)
        self._started = False

    def take_over(self, other: SeatObserver) -> None:
        """Continue from ``other``'s estimate (the same state, of a model of another
        occupant): its state and its last floor sample."""
        self.state = other.state.copy()
        self._w[:] = other._w
        self._started = other._started

    def update(self, level: int, floor_accel_m_s2: float, deflection_m: float,
               relative_velocity_m_s: float, head_accel_m_s2: float,
               seat_accel_m_s2: float) -> NDArray[np.float64]:
        """Advance one step with the level applied over it and correct; the estimate ``xi``."""
        w = self._w
        n = self.model.n_state
        if not self._started:
            w[n] = floor_accel_m_s2
            self._started = True
        w[:n] = self.state
        w[n + 1] = floor_accel_m_s2
        w[n + 2] = deflection_m
        w[n + 3] = relative_velocity_m_s
        w[n + 4] = head_accel_m_s2
        w[n + 5] = seat_accel_m_s2
        self.state = self._update[level] @ w
        w[n] = floor_accel_m_s2
        return self.state
