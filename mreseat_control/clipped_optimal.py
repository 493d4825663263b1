"""Clipped-optimal control of the variable-stiffness MRE isolator (Dyke et al. 1996, adapted).

The law
-------
1. **An H2/LQ-optimal force** for the occupant's Wk-weighted head acceleration. The seat
   plant at 0 A in floor-relative coordinates (:mod:`mreseat_control.causal_model`), with an
   extra force ``u`` on the connector (the MRE force above its 0 A value), is augmented with
   the discrete Wk filter (the one every aw is computed with) driven by the head
   acceleration: ``X = [xi; w]``, ``X[k+1] = A X[k] + B u[k] + E a0``, ``y_w = C X``. The
   floor acceleration is modelled as white noise (so the gain has no feedforward part; the
   harmonics are not modelled here, see :mod:`mreseat_control.predictive`). The gain
   minimises ``sum(y_w^2 + rho^2 u^2)``: ``u = -K X``, ``K = (R + B'PB)^-1 B'PA`` with ``P``
   the stabilising solution of the discrete algebraic Riccati equation
   (``scipy.linalg.solve_discrete_are``; a test checks it against the iterated Riccati
   recursion, :func:`iterate_riccati`).
2. **The state** is estimated causally by :class:`~mreseat_control.causal_model.SeatObserver`
   (steady-state Kalman observer on the measured deflection, relative velocity, head and seat
   accelerations, with the measured floor acceleration as known input); the Wk states are the
   filter run on the measured head acceleration (exact).
3. **The current whose MRE force comes closest** to the desired one. The device cannot apply
   an arbitrary force: at a current ``I`` its force is Eq. 5-19,
   ``F(I) = k(I) (x0 - xc) + c(I) (x0' - xc')``, so the reachable increments over 0 A are
   ``dF(I) = -(k(I) - k(0)) q_c - (c(I) - c(0)) q_c'`` for ``I`` in ``[0, 2]`` A
   (:func:`current_for_force`). Dyke's clipped-optimal rule (on-off voltage for a damper) is
   replaced by the nearest reachable force on the grid, refined linearly between grid
   levels; where the desired force is out of reach, the nearest end (0 A or 2 A).

``force_weight`` is ``rho`` [m/s^2 per N]: a smaller value asks for larger forces.

References
----------
.. [1] S. J. Dyke, B. F. Spencer Jr, M. K. Sain, J. D. Carlson, "Modeling and control of
   magnetorheological dampers for seismic response reduction", Smart Mater. Struct. 5, 1996.
.. [2] Y. Wang, thesis, Eq. 5-19 (the MRE force).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from mreseat_control.causal_model import RelativeSeatModel, SeatObserver, weighting_state_space
from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.interfaces import Measurement
from mreseat_core.validation import require_positive
from mreseat_plant.simulation.config import SimulationConfig, default_plant_for
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["AugmentedSeat", "ClippedOptimalController", "augmented_seat", "current_for_force",
           "iterate_riccati", "lq_gain"]


class AugmentedSeat:
    """The discrete seat at one grid level with the Wk filter on the head acceleration.

    ``X[k+1] = a X[k] + b u[k] + e0 a0[k] + e1 a0[k+1]`` and ``y_w[k] = c X[k]``
    (``u``: connector force held over the step [N]; ``a0``: floor acceleration, first-order
    hold).
    """

    def __init__(self, model: RelativeSeatModel, level: int) -> None:
        wk = weighting_state_space("Wk", 1.0 / model.dt_s)
        n, m = model.n_state, wk.n_state
        self.n_plant = n
        self.n_state = n + m
        a = np.zeros((n + m, n + m))
        a[:n, :n] = model.phi[level]
        a[n:, :n] = np.outer(wk.b, model.head_row)
        a[n:, n:] = wk.a
        self.a = a
        # Force held over the step (zero-order hold): int_0^h e^{A s} ds f.
        block = np.zeros((n + 1, n + 1))
        block[:n, :n] = model.a[level] * model.dt_s
        block[:n, n] = model.force_column * model.dt_s
        self.b = np.zeros(n + m)
        self.b[:n] = scipy.linalg.expm(block)[:n, n]
        self.e0 = np.zeros(n + m)
        self.e1 = np.zeros(n + m)
        self.e0[:n] = model.gamma0[level]
        self.e1[:n] = model.gamma1[level]
        self.c = np.concatenate([wk.d * model.head_row, wk.c])
        self.weighting = wk


def augmented_seat(model: RelativeSeatModel, level: int = 0) -> AugmentedSeat:
    """:class:`AugmentedSeat` of ``model`` at grid ``level`` (default 0 A)."""
    return AugmentedSeat(model, level)


def lq_gain(a: NDArray[np.float64], b: NDArray[np.float64], q: NDArray[np.float64],
            r: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(K, P)`` of ``min sum x'Qx + r u^2`` for ``x[k+1] = a x + b u`` (one input).

    ``P`` from ``scipy.linalg.solve_discrete_are``; ``K = (r + b'Pb)^-1 b'Pa``, ``u = -K x``.
    """
    bm = b.reshape(-1, 1)
    p = scipy.linalg.solve_discrete_are(a, bm, q, np.array([[r]]))
    k = (bm.T @ p @ a) / (r + float((bm.T @ p @ bm)[0, 0]))
    return k[0], p


def iterate_riccati(a: NDArray[np.float64], b: NDArray[np.float64], q: NDArray[np.float64],
                    r: float, *, tol: float = 1e-12, max_iter: int = 200_000
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64], int]:
    """The same ``(K, P)`` by iterating the Riccati difference equation from ``P = Q``.

    A second method for :func:`lq_gain` (the finite-horizon recursion run backwards until
    ``P`` stops changing, relative change below ``tol``); returns the iterations too.
    """
    p = q.copy()
    for i in range(1, max_iter + 1):
        pb = p @ b
        pa = a.T @ p @ a
        apb = a.T @ pb
        new = pa - np.outer(apb, apb) / (r + float(b @ pb)) + q
        new = 0.5 * (new + new.T)
        if np.max(np.abs(new - p)) <= tol * np.max(np.abs(new)):
            k = (b @ new @ a) / (r + float(b @ new @ b))
            return k, new, i
        p = new
    msg = f"the Riccati recursion did not converge in max_iter={max_iter} iterations"
    raise SimulationError(msg)


def current_for_force(desired_n: float, deflection_m: float, deflection_rate_m_s: float,
                      currents_a: NDArray[np.float64], delta_k_n_per_m: NDArray[np.float64],
                      delta_c_n_s_per_m: NDArray[np.float64]) -> float:
    """The current [A] whose MRE force increment over 0 A is nearest ``desired_n`` [N].

    ``dF(I) = -dk(I) q_c - dc(I) q_c'`` on the grid ``currents_a`` (``dk``, ``dc``: stiffness
    and damping above their 0 A values), minimised over the grid and refined on the two
    segments beside the best grid point (linear interpolation of ``k``, ``c`` in ``I``).
    An unreachable force gives the nearest end of the reachable range.
    """
    forces = -(delta_k_n_per_m * deflection_m + delta_c_n_s_per_m * deflection_rate_m_s)
    err = np.abs(forces - desired_n)
    i = int(np.argmin(err))
    best_current = float(currents_a[i])
    best_err = float(err[i])
    for j in (i - 1, i + 1):
        if 0 <= j < forces.size:
            lo, hi = (j, i) if j < i else (i, j)
            span = forces[hi] - forces[lo]
            if span != 0.0:
                s = min(max((desired_n - forces[lo]) / span, 0.0), 1.0)
                e = abs(forces[lo] + s * span - desired_n)
                if e < best_err:
                    best_err = e
                    best_current = float(currents_a[lo] + s * (currents_a[hi] - currents_a[lo]))
    return best_current


class ClippedOptimalController:
    """Clipped-optimal (LQ force, nearest reachable MRE force) control (module docstring).

    Parameters
    ----------
    force_weight
        ``rho`` [m/s^2 per N] of the LQ cost ``y_w^2 + rho^2 u^2``.
    config
        The simulation's config (its MRE frequency is the model's); default the default.
    plant
        The model's plant (default: the thesis seat at ``dt_s``).
    dt_s
        Control step [s] (the model is rebuilt if ``step`` is called with another one).
    """

    name = "clipped-optimal"

    def __init__(self, force_weight: float = 1e-3, *, config: SimulationConfig | None = None,
                 plant: DiscretePlant | None = None, dt_s: float = 1e-3) -> None:
        self.force_weight = require_positive("force_weight", force_weight, "m/s^2 per N")
        self._config = config or SimulationConfig()
        self._plant = plant
        self._build(require_positive("dt_s", dt_s, "s"))

    def _build(self, dt_s: float) -> None:
        plant = self._plant if self._plant is not None and abs(self._plant.dt_s - dt_s) < 1e-12 \
            else default_plant_for(self._config, dt_s)
        self.dt_s = dt_s
        self.model = RelativeSeatModel(plant, self._config.mre_freq_hz)
        self.observer = SeatObserver(self.model)
        seat = augmented_seat(self.model, 0)
        self.seat = seat
        q = np.outer(seat.c, seat.c)
        self.gain, self.riccati = lq_gain(seat.a, seat.b, q, self.force_weight**2)
        closed = seat.a - np.outer(seat.b, self.gain)
        radius = float(np.max(np.abs(np.linalg.eigvals(closed))))
        if radius >= 1.0:
            msg = f"the LQ closed loop is unstable (spectral radius {radius}); expected < 1"
            raise ParameterError(msg)
        self._wk = seat.weighting
        m = self.model
        self._delta_k = m.stiffness_n_per_m - m.stiffness_n_per_m[0]
        self._delta_c = m.damping_n_s_per_m - m.damping_n_s_per_m[0]
        self._rate_index = m.n_dof + m.connector_index
        self._n = m.n_state
        self._x = np.zeros(seat.n_state)
        self.reset()

    def reset(self) -> None:
        """Forget the observer's and the Wk filter's states."""
        self.observer.reset()
        self._x[:] = 0.0
        self.last_desired_force_n = 0.0
        """The LQ force ``-K X`` [N] of the last step."""

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """Estimate the state, compute the LQ force, return the nearest-force current [A]."""
        if abs(dt_s - self.dt_s) > 1e-12:
            self._build(require_positive("dt_s", dt_s, "s"))
        m = self.model
        head = measurement.head_accel_m_per_s2
        xi = self.observer.update(m.level_index(measurement.coil_current_a),
                                  measurement.floor_accel_m_per_s2, measurement.mre_deflection_m,
                                  measurement.relative_velocity_m_per_s, head,
                                  measurement.seat_accel_m_per_s2)
        x = self._x
        n = self._n
        x[:n] = xi
        desired = float(-self.gain @ x)
        self.last_desired_force_n = desired
        current = current_for_force(desired, measurement.mre_deflection_m,
                                    float(xi[self._rate_index]), m.currents_a,
                                    self._delta_k, self._delta_c)
        wk = self._wk
        x[n:] = wk.a @ x[n:] + wk.b * head
        return current
