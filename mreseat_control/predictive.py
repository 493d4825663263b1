"""Model-predictive current selection over a short horizon with the exact level models.

At every step the controller has the estimated floor-relative state ``xi`` (Kalman observer
of :mod:`mreseat_control.causal_model`), the Wk filter's state ``w`` (run on the measured
head acceleration) and a prediction of the floor acceleration over the horizon
(:class:`~mreseat_control.harmonic_predictor.HarmonicPredictor`: the Table 5.1 harmonics
continued, the noise unpredictable). For each of a few candidate levels ``I_i`` held over
the horizon of ``H`` steps it predicts the weighted head acceleration with that level's
exact discrete model (the same first-order hold discretisation as the plant), and applies
the level of least expected cost ::

    J_i = sum_{j=1..H} y_w[k+j]^2 + X[k+H]' P0 X[k+H] + sigma^2 tr(G_i S G_i'),

* ``X = [xi; w]``, ``y_w = C X`` the Wk-weighted head acceleration;
* ``X' P0 X`` the cost-to-go of the passive seat (0 A) from the horizon's end
  (``P0 = A0' P0 A0 + C'C``, a discrete Lyapunov equation; ``A0' P0 A0`` at the end, as
  ``y_w[k+H]`` is in the sum already): the candidates are judged as
  "level ``I_i`` now, then the passive seat", a one-step rollout of the passive policy
  (Bertsekas, *Dynamic Programming and Optimal Control*, vol. 1, section 6.4), which can
  only improve on passive where the prediction is right;
* the last term is the expected cost of the unpredictable floor acceleration over the
  horizon: ``G_i`` maps the future floor samples to the costed outputs, ``S`` is the
  correlation of band-limited white noise over the ISO band 0.5-80 Hz
  (``r(t) = [sin(2 pi f2 t) - sin(2 pi f1 t)] / (2 pi (f2 - f1) t)``; the excitation's
  band, our reading of a helicopter floor's unpredictable part) and ``sigma^2`` the
  predictor's running residual variance.

References
----------
.. [1] D. P. Bertsekas, *Dynamic Programming and Optimal Control*, vol. 1, 4th ed., 2017,
   section 6.4 (rollout).
.. [2] J. M. Maciejowski, *Predictive Control with Constraints*, 2002, ch. 2-3.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from mreseat_control.causal_model import RelativeSeatModel, SeatObserver, plant_at_step
from mreseat_control.clipped_optimal import augmented_seat
from mreseat_control.harmonic_predictor import HarmonicPredictor
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Measurement
from mreseat_core.validation import require_positive
from mreseat_plant.excitation.profiles import BELL412_FREQS_HZ, NOISE_BAND_HZ
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["PredictiveController", "band_noise_correlation", "horizon_matrices"]


def band_noise_correlation(lags_s: NDArray[np.float64],
                           band_hz: tuple[float, float]) -> NDArray[np.float64]:
    """Correlation coefficient of white noise band-limited to ``band_hz`` at ``lags_s``."""
    f1, f2 = band_hz
    t = np.asarray(lags_s, dtype=float)
    out = np.ones_like(t)
    nz = t != 0.0
    tn = t[nz]
    out[nz] = (np.sin(2 * np.pi * f2 * tn) - np.sin(2 * np.pi * f1 * tn)) / (
        2 * np.pi * (f2 - f1) * tn)
    return out


def horizon_matrices(steps: list[tuple[NDArray[np.float64], NDArray[np.float64],
                                       NDArray[np.float64]]],
                     c: NDArray[np.float64], terminal: NDArray[np.float64]
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(O, G)``: costed outputs ``z = O X[k] + G [a0[k], ..., a0[k+H]]``.

    ``z = [y_w[k+1], ..., y_w[k+H], T X[k+H]]`` with ``T = terminal`` (so that
    ``|T X|^2 = X' P0 X``), for ``X[k+j+1] = a_j X + e0_j a0[k+j] + e1_j a0[k+j+1]``
    (``steps[j] = (a_j, e0_j, e1_j)``, ``H = len(steps)``), ``y_w = c X``.
    """
    horizon = len(steps)
    n = steps[0][0].shape[0]
    rows = horizon + terminal.shape[0]
    o = np.zeros((rows, n))
    g = np.zeros((rows, horizon + 1))
    state = np.eye(n)                   # d X[k+j] / d X[k]
    forced = np.zeros((n, horizon + 1))  # d X[k+j] / d a0
    for j, (a, e0, e1) in enumerate(steps, start=1):
        state = a @ state
        forced = a @ forced
        forced[:, j - 1] += e0
        forced[:, j] += e1
        o[j - 1] = c @ state
        g[j - 1] = c @ forced
    o[horizon:] = terminal @ state
    g[horizon:] = terminal @ forced
    return o, g


class PredictiveController:
    """Short-horizon predictive choice among a few current levels (module docstring).

    Parameters
    ----------
    levels_a
        Candidate currents [A] (each rounded to the model's 10 mA grid).
    horizon_s
        Prediction horizon [s].
    hold_s
        How long a candidate level is held before the prediction reverts to 0 A [s]
        (default 20 ms, the better of 1 / 5 / 20 / 50 ms on tuning seeds 0 and 3; None: the
        whole horizon).
    harmonics_hz
        Frequencies the floor predictor fits (default Table 5.1's); ``()`` predicts nothing.
    memory_s
        Forgetting time constant of the floor predictor [s].
    noise_band_hz
        Band of the unpredictable floor acceleration [Hz] (default the ISO 0.5-80 Hz).
    config, plant, dt_s
        As :class:`~mreseat_control.clipped_optimal.ClippedOptimalController`.
    """

    name = "predictive"

    def __init__(self, levels_a: tuple[float, ...] = (0.0, 0.25, 0.5, 1.0, 2.0),
                 horizon_s: float = 0.05, *, hold_s: float | None = 0.02,
                 harmonics_hz: tuple[float, ...] = BELL412_FREQS_HZ, memory_s: float = 1.0,
                 noise_band_hz: tuple[float, float] = NOISE_BAND_HZ,
                 config: SimulationConfig | None = None, plant: DiscretePlant | None = None,
                 dt_s: float = 1e-3) -> None:
        levels = tuple(float(x) for x in levels_a)
        if not levels or any(not (0.0 <= x <= 2.0) for x in levels):
            msg = f"levels_a={levels_a!r} is out of range; expected currents in 0..2 A"
            raise ParameterError(msg)
        self.levels_a = levels
        self.horizon_s = require_positive("horizon_s", horizon_s, "s")
        self.hold_s = self.horizon_s if hold_s is None else require_positive("hold_s", hold_s,
                                                                              "s")
        self.harmonics_hz = tuple(float(f) for f in harmonics_hz)
        self.memory_s = require_positive("memory_s", memory_s, "s")
        self.noise_band_hz = (float(noise_band_hz[0]), float(noise_band_hz[1]))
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

    def _build(self, dt_s: float) -> None:
        plant = plant_at_step(self._plant, self._config, dt_s)
        self.dt_s = dt_s
        horizon = max(1, round(self.horizon_s / dt_s))
        if horizon > 1000:
            msg = f"horizon_s={self.horizon_s!r} gives {horizon} steps; expected at most 1000"
            raise ParameterError(msg)
        self.horizon_steps = horizon
        self.model = model = RelativeSeatModel(plant, self._config.mre_freq_hz)
        self.observer = SeatObserver(model)
        base = augmented_seat(model, 0)
        p0 = scipy.linalg.solve_discrete_lyapunov(base.a.T, np.outer(base.c, base.c))
        # y_w[k+H] is costed in the horizon already: terminal = sum_{j>=1} = A0' P0 A0
        after = base.a.T @ p0 @ base.a
        evals, evecs = np.linalg.eigh(0.5 * (after + after.T))
        terminal = (evecs * np.sqrt(np.clip(evals, 0.0, None))).T
        self.level_indices = tuple(model.level_index(x) for x in self.levels_a)
        lags = np.arange(horizon) * dt_s
        corr = band_noise_correlation(np.subtract.outer(lags, lags), self.noise_band_hz)
        stacked = []
        noise_cost = []
        hold = min(horizon, max(1, round(self.hold_s / dt_s)))
        self.hold_steps = hold
        passive = (base.a, base.e0, base.e1)
        for index in self.level_indices:
            seat = augmented_seat(model, index)
            held = (seat.a, seat.e0, seat.e1)
            o, g = horizon_matrices([held] * hold + [passive] * (horizon - hold), seat.c,
                                    terminal)
            stacked.append(np.hstack([o, g]))
            future = g[:, 1:]
            noise_cost.append(float(np.einsum("ij,jk,ik->", future, corr, future)))
        self._stacked = np.stack(stacked)
        self._noise_cost = np.asarray(noise_cost)
        self._wk = base.weighting
        self._n = model.n_state
        self._v = np.zeros(base.n_state + horizon + 1)
        self.predictor = HarmonicPredictor(self.harmonics_hz or (1.0,), dt_s, horizon,
                                           memory_s=self.memory_s)
        self.reset()

    def reset(self) -> None:
        """Forget the observer's, the Wk filter's and the floor predictor's states."""
        self.observer.reset()
        self.predictor.reset()
        self._v[:] = 0.0
        self.last_costs = np.zeros(len(self.levels_a))
        """Expected cost of each candidate at the last step."""

    def costs(self, state: NDArray[np.float64], floor_now_m_s2: float,
              floor_ahead_m_s2: NDArray[np.float64], noise_variance: float
              ) -> NDArray[np.float64]:
        """``J_i`` of every candidate for an augmented state ``X`` and a floor prediction."""
        v = self._v
        nx = state.size
        v[:nx] = state
        v[nx] = floor_now_m_s2
        v[nx + 1:] = floor_ahead_m_s2
        z = self._stacked @ v
        costs: NDArray[np.float64] = np.einsum("ij,ij->i", z, z) + noise_variance * self._noise_cost
        return costs

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """Estimate, predict, and return the candidate current of least expected cost [A]."""
        if abs(dt_s - self.dt_s) > 1e-12:
            self._build(require_positive("dt_s", dt_s, "s"))
        m = self.model
        head = measurement.head_accel_m_per_s2
        floor = measurement.floor_accel_m_per_s2
        xi = self.observer.update(m.level_index(measurement.coil_current_a), floor,
                                  measurement.mre_deflection_m,
                                  measurement.relative_velocity_m_per_s, head,
                                  measurement.seat_accel_m_per_s2)
        pred = self.predictor
        if self.harmonics_hz:
            pred.update(measurement.time_s, floor, self.floor_learning)
            ahead = pred.predict()
            variance = pred.residual_variance
        else:
            ahead = np.zeros(self.horizon_steps)
            if self.floor_learning:
                    pred.residual_variance += (1.0 - pred.forgetting) * (
                    floor * floor - pred.residual_variance)
            variance = pred.residual_variance
        v = self._v
        n = self._n
        v[:n] = xi
        x = v[:n + self._wk.n_state]
        costs = self.costs(x, floor, ahead, variance)
        self.last_costs = costs
        wk = self._wk
        v[n:n + wk.n_state] = wk.a @ v[n:n + wk.n_state] + wk.b * head
        return self.levels_a[int(np.argmin(costs))]
