"""Clipped-optimal control of the variable-stiffness MRE isolator (Dyke et al. 1996, adapted).

The law
-------
1. **An H2/LQ-optimal force** for the occupant's Wk-weighted head acceleration. The seat
   plant at 0 A in floor-relative coordinates (:mod:`mreseat_control.causal_model`), with an
   extra force ``u`` on the connector (the MRE force above its 0 A value), is augmented with
   the discrete Wk filter (the one every aw is computed with) driven by the head
   acceleration: ``X = [xi; w]``, ``X[k+1] = A X[k] + B u[k] + E a0``, ``y_w = C X``, and
   with a floor model (:func:`floor_model`): the Table 5.1 harmonics as oscillators (states
   from a running RLS estimate of their amplitudes and phases) plus a first-order
   Gauss-Markov residual (corner 10 Hz), both measured, so the gain has a feedforward part
   on the floor (the plain design takes the floor as white: no feedforward). The gain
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

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from mreseat_control.causal_model import (
    RelativeSeatModel,
    SeatObserver,
    plant_at_step,
    weighting_state_space,
)
from mreseat_control.harmonic_predictor import HarmonicPredictor
from mreseat_control.occupant_estimate import OccupantEstimator
from mreseat_control.rotor_comb import RotorCombTracker
from mreseat_control.rotor_speed import RotorSpeedTracker
from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.interfaces import Measurement
from mreseat_core.validation import require_positive
from mreseat_plant.excitation.profiles import BELL412_FREQS_HZ
from mreseat_plant.simulation.config import SimulationConfig, default_plant_for
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = [
    "ROTOR_ESTIMATORS",
    "AugmentedSeat",
    "ClippedOptimalController",
    "augmented_seat",
    "current_for_force",
    "floor_model",
    "iterate_riccati",
    "lq_gain",
]

ROTOR_ESTIMATORS = ("comb", "drift")
"""How ``track_rotor_speed`` estimates the speed: ``comb``, harmonic summation on the floor
acceleration (:class:`~mreseat_control.rotor_comb.RotorCombTracker`, the default), or
``drift``, from the turning of the predictor's fitted phasors
(:class:`~mreseat_control.rotor_speed.RotorSpeedTracker`, the law before)."""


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


def floor_model(seat: AugmentedSeat, corner_hz: float | None, harmonics_hz: tuple[float, ...],
                dt_s: float, harmonic_decay_s: float = 10.0
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(A, B, C)`` of the seat with the floor acceleration's model appended to the state.

    No corner and no harmonics: the seat alone (white floor acceleration). Otherwise the
    state gains ``r`` (``r[k+1] = alpha r[k] + w``, ``alpha = exp(-2 pi f_c dt)``, 0 without a
    corner) and per harmonic ``h = [Re, Im]`` of ``A exp(j w t)`` (``h[k+1] = rho R(w dt) h``,
    ``rho = exp(-dt / harmonic_decay_s)``); ``a0 = r + sum Re h`` drives the seat through its
    first-order hold (``e0 a0[k] + e1 a0[k+1]``).
    """
    if corner_hz is None and not harmonics_hz:
        return seat.a, seat.b, seat.c
    ns = seat.n_state
    nh = len(harmonics_hz)
    size = ns + 1 + 2 * nh
    a = np.zeros((size, size))
    a[:ns, :ns] = seat.a
    alpha = 0.0 if corner_hz is None else float(np.exp(-2.0 * np.pi * corner_hz * dt_s))
    a[:ns, ns] = seat.e0 + alpha * seat.e1
    a[ns, ns] = alpha
    rho = float(np.exp(-dt_s / harmonic_decay_s))
    for i, f in enumerate(harmonics_hz):
        th = 2.0 * np.pi * f * dt_s
        rot = rho * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        j = ns + 1 + 2 * i
        a[j:j + 2, j:j + 2] = rot
        a[:ns, j] = seat.e0 + rot[0, 0] * seat.e1
        a[:ns, j + 1] = rot[0, 1] * seat.e1
    return a, np.r_[seat.b, np.zeros(size - ns)], np.r_[seat.c, np.zeros(size - ns)]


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


@dataclass(frozen=True, slots=True)
class _LawModel:
    """What the law holds for one occupant: the seat model, its observer, the LQ problem."""

    model: RelativeSeatModel
    observer: SeatObserver
    seat: AugmentedSeat
    floor_a: NDArray[np.float64]
    gains: dict[int, NDArray[np.float64]]
    """LQ gains by the rotor tracker's grid index (filled as needed)."""
    riccati: NDArray[np.float64]


class ClippedOptimalController:
    """Clipped-optimal (LQ force, nearest reachable MRE force) control (module docstring).

    Parameters
    ----------
    force_weight
        ``rho`` [m/s^2 per N] of the LQ cost ``y_w^2 + rho^2 u^2`` (default 0.01, the best
        of 0.005 / 0.01 / 0.02 on the tuning seeds, docs/controllers.md).
    floor_corner_hz
        The floor acceleration (its part beyond the harmonics) is modelled as first-order
        Gauss-Markov noise of this corner [Hz] (``r[k+1] = alpha r[k] + w``; default 10 Hz)
        and enters the gain through its measured value. None with no harmonics: white floor
        acceleration, no feedforward (the plain Dyke design).
    harmonics_hz
        Known floor harmonics [Hz] (default Table 5.1's) added to the floor model as lightly
        damped oscillators (10 s decay), their states from the RLS estimate of
        :class:`~mreseat_control.harmonic_predictor.HarmonicPredictor` (``memory_s``);
        ``()`` for none. The defaults are the best of the variants measured on the tuning
        seeds (docs/controllers.md, "Causal controllers near the limit").
    track_rotor_speed
        Follow the rotor speed: the harmonics' frequencies and the LQ gain's feedforward
        move with the estimated speed scale (on a 0.5 % grid, 0.94..1.06). The seat-state
        part of the gain does not depend on the floor model (the harmonics are not
        controllable), so only the feedforward changes.
    rotor_estimator
        How the speed is estimated (:data:`ROTOR_ESTIMATORS`): ``comb`` (default) or
        ``drift``.
    estimate_occupant
        Follow the seated occupant (:class:`~mreseat_control.occupant_estimate.OccupantEstimator`,
        a grid of Table 2.1 scalings of the config's occupant): the law's model, observer and
        gains move to the candidate whose body explains the head acceleration from the seat
        acceleration. Off with a ``plant`` of the user's own.
    config
        The simulation's config (its MRE frequency and occupant are the model's); default
        the default.
    plant
        The model's plant (default: the thesis seat at ``dt_s``).
    dt_s
        Control step [s] (the model is rebuilt if ``step`` is called with another one).
    """

    name = "clipped-optimal"

    def __init__(self, force_weight: float = 0.01, *, floor_corner_hz: float | None = 10.0,
                 harmonics_hz: tuple[float, ...] = BELL412_FREQS_HZ, memory_s: float = 1.0,
                 track_rotor_speed: bool = True, rotor_estimator: str = "comb",
                 estimate_occupant: bool = True,
                 config: SimulationConfig | None = None,
                 plant: DiscretePlant | None = None, dt_s: float = 1e-3) -> None:
        self.force_weight = require_positive("force_weight", force_weight, "m/s^2 per N")
        self.floor_corner_hz = (None if floor_corner_hz is None
                                else require_positive("floor_corner_hz", floor_corner_hz, "Hz"))
        self.harmonics_hz = tuple(float(f) for f in harmonics_hz)
        self.memory_s = require_positive("memory_s", memory_s, "s")
        if not isinstance(track_rotor_speed, bool):
            msg = f"track_rotor_speed={track_rotor_speed!r} is not a bool; expected true/false"
            raise ParameterError(msg)
        self.track_rotor_speed = track_rotor_speed
        if rotor_estimator not in ROTOR_ESTIMATORS:
            msg = (f"rotor_estimator={rotor_estimator!r} is invalid; expected one of "
                   f"{ROTOR_ESTIMATORS}")
            raise ParameterError(msg)
        self.rotor_estimator = rotor_estimator
        if not isinstance(estimate_occupant, bool):
            msg = f"estimate_occupant={estimate_occupant!r} is not a bool; expected true/false"
            raise ParameterError(msg)
        self.estimate_occupant = estimate_occupant
        self._config = config or SimulationConfig()
        self._plant = plant
        self.floor_learning = True
        """False: the floor predictor does not learn from this step's sample (a shock,
        :class:`~mreseat_control.shock_guard.ShockGuardController` sets it)."""
        self._build(require_positive("dt_s", dt_s, "s"))

    def prewarm(self, dt_s: float) -> None:
        """Build the model for the node's step now (not in its first control step)."""
        if abs(dt_s - self.dt_s) > 1e-12:
            self._build(require_positive("dt_s", dt_s, "s"))
        self.prewarm_gains()

    def _build(self, dt_s: float) -> None:
        self.dt_s = dt_s
        self.predictor = (HarmonicPredictor(self.harmonics_hz, dt_s, 1, memory_s=self.memory_s)
                          if self.harmonics_hz else None)
        self.tracker: RotorCombTracker | RotorSpeedTracker | None = None
        if self.track_rotor_speed and self.harmonics_hz:
            self.tracker = (RotorCombTracker(self.harmonics_hz, dt_s)
                            if self.rotor_estimator == "comb"
                            else RotorSpeedTracker(self.harmonics_hz, dt_s,
                                                   memory_s=self.memory_s))
        # a user's own plant: its occupant is not one of Table 2.1's scalings
        self.occupant_estimator = (
            OccupantEstimator(dt_s, base=self._config.occupant)
            if self.estimate_occupant and self._plant is None else None)
        self._variants: dict[int, _LawModel] = {}
        nominal = (0 if self.occupant_estimator is None
                   else self.occupant_estimator.nominal_index)
        self._use(self._variant(nominal))
        self._x = np.zeros(self._law.floor_a.shape[0])
        self.reset()

    def _variant(self, occupant_index: int) -> _LawModel:
        """The law's model with the estimator's candidate ``occupant_index`` (built once)."""
        law = self._variants.get(occupant_index)
        if law is not None:
            return law
        estimator = self.occupant_estimator
        if estimator is None or occupant_index == estimator.nominal_index:
            plant = plant_at_step(self._plant, self._config, self.dt_s)
        else:
            config = replace(self._config, occupant=estimator.occupants[occupant_index])
            plant = default_plant_for(config, self.dt_s)
        model = RelativeSeatModel(plant, self._config.mre_freq_hz)
        seat = augmented_seat(model, 0)
        a, b, c = floor_model(seat, self.floor_corner_hz, self.harmonics_hz, self.dt_s)
        gain, riccati = lq_gain(a, b, np.outer(c, c), self.force_weight**2)
        closed = a - np.outer(b, gain)
        radius = float(np.max(np.abs(np.linalg.eigvals(closed))))
        if radius >= 1.0:
            msg = f"the LQ closed loop is unstable (spectral radius {radius}); expected < 1"
            raise ParameterError(msg)
        nominal_rotor = 0 if self.tracker is None else self.tracker.nominal_index
        law = _LawModel(model=model, observer=SeatObserver(model), seat=seat, floor_a=a,
                        gains={nominal_rotor: gain}, riccati=riccati)
        self._variants[occupant_index] = law
        return law

    def _use(self, law: _LawModel) -> None:
        self._law = law
        self.model = law.model
        self.observer = law.observer
        self.seat = law.seat
        self.riccati = law.riccati
        self._gains = law.gains
        self._floor_states = law.floor_a.shape[0] > law.seat.n_state
        self._wk = law.seat.weighting
        m = law.model
        self._delta_k = m.stiffness_n_per_m - m.stiffness_n_per_m[0]
        self._delta_c = m.damping_n_s_per_m - m.damping_n_s_per_m[0]
        self._rate_index = m.n_dof + m.connector_index
        self._n = m.n_state
        self._n_aug = law.seat.n_state
        self.gain = self._gain_at(0 if self.tracker is None else self.tracker.index)

    def _switch_occupant(self, index: int) -> None:
        """The estimator changed the occupant: the law's model follows, its observer starts
        from the state estimated so far (the same coordinates for every occupant)."""
        previous = self.observer
        self._use(self._variant(index))
        self.observer.take_over(previous)

    def estimates(self) -> dict[str, float]:
        """What the law has estimated so far, for the controller node's ``/diagnostics``: the
        rotor speed scale and the occupant's seated mass its model runs, and how often each
        changed since the reset."""
        out: dict[str, float] = {}
        if self.tracker is not None:
            out["rotor_speed_scale"] = self.tracker.scale
            out["rotor_speed_changes"] = float(self.tracker.switches)
        if self.occupant_estimator is not None:
            out["occupant_mass_kg"] = self.occupant_estimator.occupant.total_mass_kg
            out["occupant_changes"] = float(self.occupant_estimator.switches)
        return out

    @property
    def augmented_state(self) -> NDArray[np.float64]:
        """``X = [xi; w_Wk; r; h]`` after the last step (a view: copy it to keep it)."""
        return self._x

    def _gain_at(self, index: int) -> NDArray[np.float64]:
        """The LQ gain with the harmonics at the tracker's grid scale ``index``."""
        gain = self._gains.get(index)
        if gain is None:
            assert self.tracker is not None
            scale = float(self.tracker.scales[index])
            a, b, c = floor_model(self.seat, self.floor_corner_hz,
                                  tuple(f * scale for f in self.harmonics_hz), self.dt_s)
            gain = lq_gain(a, b, np.outer(c, c), self.force_weight**2)[0]
            self._gains[index] = gain
        return gain

    def prewarm_gains(self) -> None:
        """Build the model of every occupant the estimator may choose and the gain of every
        rotor speed the tracker may choose (6 ms each): a node calls it before its loop, so
        no control step builds a model or solves a Riccati equation."""
        present = self._law
        estimator = self.occupant_estimator
        for occupant in ([None] if estimator is None else range(len(estimator.occupants))):
            if occupant is not None:
                self._use(self._variant(occupant))
            if self.tracker is not None:
                for index in range(self.tracker.scales.size):
                    self._gain_at(index)
        self._use(present)

    def reset(self) -> None:
        """Forget the observer's and the Wk filter's states (and the rotor speed and the
        occupant)."""
        if self.tracker is not None:
            if self.tracker.index != self.tracker.nominal_index and self.predictor is not None:
                self.predictor.retune(self.harmonics_hz, 0.0)
            self.tracker.reset()
        if self.occupant_estimator is not None:
            self.occupant_estimator.reset()
            self._use(self._variant(self.occupant_estimator.nominal_index))
        else:
            self._use(self._law)
        self.observer.reset()
        if self.predictor is not None:
            self.predictor.reset()
        self._x[:] = 0.0
        self.last_desired_force_n = 0.0
        """The LQ force ``-K X`` [N] of the last step."""

    def _track_rotor(self, time_s: float, floor_accel_m_s2: float) -> None:
        tracker, predictor = self.tracker, self.predictor
        assert tracker is not None
        assert predictor is not None
        if isinstance(tracker, RotorCombTracker):
            index = tracker.update(floor_accel_m_s2, learn=self.floor_learning)
        elif not self.floor_learning or not tracker.step():
            return
        else:
            index = tracker.check(predictor.complex_amplitudes())
        if index is not None:
            predictor.retune(tuple(f * tracker.scale for f in self.harmonics_hz), time_s)
            if isinstance(tracker, RotorSpeedTracker):
                tracker.rebase(predictor.complex_amplitudes())
            self.gain = self._gain_at(index)

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """Estimate the state, compute the LQ force, return the nearest-force current [A]."""
        if abs(dt_s - self.dt_s) > 1e-12:
            self._build(require_positive("dt_s", dt_s, "s"))
        head = measurement.head_accel_m_per_s2
        estimator = self.occupant_estimator
        if estimator is not None and (
                index := estimator.update(measurement.seat_accel_m_per_s2, head)) is not None:
            self._switch_occupant(index)
        m = self.model
        xi = self.observer.update(m.level_index(measurement.coil_current_a),
                                  measurement.floor_accel_m_per_s2, measurement.mre_deflection_m,
                                  measurement.relative_velocity_m_per_s, head,
                                  measurement.seat_accel_m_per_s2)
        x = self._x
        n = self._n
        x[:n] = xi
        if self._floor_states:
            floor = measurement.floor_accel_m_per_s2
            na = self._n_aug
            if self.predictor is not None:
                self.predictor.update(measurement.time_s, floor, self.floor_learning)
                if self.tracker is not None:
                    self._track_rotor(measurement.time_s, floor)
                harmonic = self.predictor.harmonic_phasors()
                x[na + 1::2] = harmonic.real
                x[na + 2::2] = harmonic.imag
                floor -= float(harmonic.real.sum())
            x[na] = floor
        desired = float(-self.gain @ x)
        self.last_desired_force_n = desired
        current = current_for_force(desired, measurement.mre_deflection_m,
                                    float(xi[self._rate_index]), m.currents_a,
                                    self._delta_k, self._delta_c)
        wk = self._wk
        x[n:self._n_aug] = wk.a @ x[n:self._n_aug] + wk.b * head
        return current
