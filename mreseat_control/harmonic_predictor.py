"""Causal predictor of the floor acceleration: known rotor harmonics by recursive least squares.

The Bell-412 floor (thesis Table 5.1) is a sum of N/rev harmonics of known frequencies;
their amplitudes and phases are estimated online from the measured floor acceleration by
exponentially weighted recursive least squares on the regressor
``phi(t) = [cos(w_1 t), sin(w_1 t), ..., cos(w_n t), sin(w_n t)]``::

    a0(t) = phi(t)' theta + e(t),
    g = P phi / (lam + phi' P phi),   theta += g (a0 - phi' theta),   P = (P - g phi' P) / lam

(Ljung, *System Identification*, section 11.2), ``lam = exp(-dt / memory_s)``. The
prediction of the next ``H`` samples is the fitted harmonic sum continued,
``a0(t + m dt) = Re(sum_i c_i exp(j w_i (t + m dt)))`` with ``c_i = theta_cos - j theta_sin``;
the rest of the floor motion (the noise) is taken as unpredictable (zero mean), its variance
tracked as the exponential average of the squared one-step residual.

References
----------
.. [1] L. Ljung, *System Identification: Theory for the User*, 2nd ed., 1999, section 11.2.
.. [2] Y. Wang, thesis, Table 5.1 (the harmonic frequencies).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_positive

__all__ = ["HarmonicPredictor"]


class HarmonicPredictor:
    """RLS estimate of harmonic amplitudes and phases, and the prediction ahead.

    Parameters
    ----------
    freqs_hz
        The known harmonic frequencies [Hz] (default: the caller passes Table 5.1's).
    dt_s
        Sample interval [s].
    horizon_steps
        Number of samples predicted ahead by :meth:`predict`.
    memory_s
        Time constant of the exponential forgetting [s].
    initial_covariance
        ``P`` at reset (large: little trust in the zero start) [(m/s^2)^2].
    """

    def __init__(self, freqs_hz: ArrayLike, dt_s: float, horizon_steps: int, *,
                 memory_s: float = 1.0, initial_covariance: float = 100.0) -> None:
        freqs = require_finite_array("freqs_hz", freqs_hz)
        if freqs.ndim != 1 or (freqs <= 0.0).any():
            msg = f"freqs_hz={freqs.tolist()!r} is out of range; expected frequencies > 0 Hz"
            raise ParameterError(msg)
        self.freqs_hz = freqs
        self.dt_s = require_positive("dt_s", dt_s, "s")
        if not isinstance(horizon_steps, int) or horizon_steps < 1:
            msg = f"horizon_steps={horizon_steps!r} is out of range; expected an integer >= 1"
            raise ParameterError(msg)
        self.horizon_steps = horizon_steps
        self.memory_s = require_positive("memory_s", memory_s, "s")
        self.initial_covariance = require_positive("initial_covariance", initial_covariance,
                                                   "(m/s^2)^2")
        self.forgetting = math.exp(-self.dt_s / self.memory_s)
        self._omega = 2.0 * math.pi * freqs
        steps = np.arange(1, horizon_steps + 1) * self.dt_s
        self._ahead = np.exp(1j * np.outer(self._omega, steps))  # (n, H)
        self._rotate = np.exp(1j * self._omega * self.dt_s)
        self.reset()

    def reset(self) -> None:
        """Forget the estimates."""
        n = 2 * self.freqs_hz.size
        self.theta = np.zeros(n)
        self.covariance = np.eye(n) * self.initial_covariance
        self.residual_variance = 0.0
        self._phasor = np.ones(self.freqs_hz.size, dtype=complex)  # exp(j w t_k)
        self._phi = np.zeros(n)
        self._started = False
        self._count = 0

    def update(self, time_s: float, accel_m_s2: float, learn: bool = True) -> None:
        """Add the sample ``a0(time_s)`` [m/s^2].

        ``learn=False`` only advances the harmonics' phase: a sample the caller knows is not
        harmonic vibration (a shock, :mod:`mreseat_control.shock_guard`) changes neither the
        estimate, its covariance nor the residual variance.
        """
        if not self._started or self._count % 1000 == 0:
            # exact phasor now and then (the recursive rotation drifts by rounding)
            self._phasor = np.exp(1j * self._omega * time_s)
            self._started = True
        else:
            self._phasor = self._phasor * self._rotate
        self._count += 1
        if not learn:
            return
        phi = self._phi
        phi[0::2] = self._phasor.real
        phi[1::2] = self._phasor.imag
        p = self.covariance
        pphi = p @ phi
        err = accel_m_s2 - float(phi @ self.theta)
        lam = self.forgetting
        g = pphi / (lam + float(phi @ pphi))
        self.theta += g * err
        p -= np.outer(g, pphi)
        p /= lam
        self.residual_variance += (1.0 - lam) * (err * err - self.residual_variance)

    def complex_amplitudes(self) -> NDArray[np.complex128]:
        """``c_i = theta_cos - j theta_sin``: harmonic ``i`` is ``Re(c_i exp(j w_i t))``."""
        out: NDArray[np.complex128] = self.theta[0::2] - 1j * self.theta[1::2]
        return out

    def retune(self, freqs_hz: ArrayLike, time_s: float) -> None:
        """Move the fitted lines to ``freqs_hz`` at ``time_s`` (the last update's time),
        re-phased so every line's present value and phasor are unchanged:
        ``c_i' = c_i exp(j (w_i - w_i') t)``; the covariance is kept."""
        freqs = require_finite_array("freqs_hz", freqs_hz)
        if freqs.shape != self.freqs_hz.shape or (freqs <= 0.0).any():
            msg = (f"freqs_hz={freqs.tolist()!r} is out of range; expected "
                   f"{self.freqs_hz.size} frequencies > 0 Hz")
            raise ParameterError(msg)
        omega = 2.0 * math.pi * freqs
        c = self.complex_amplitudes() * np.exp(1j * (self._omega - omega) * time_s)
        self.theta[0::2] = c.real
        self.theta[1::2] = -c.imag
        self.freqs_hz = freqs
        self._omega = omega
        steps = np.arange(1, self.horizon_steps + 1) * self.dt_s
        self._ahead = np.exp(1j * np.outer(omega, steps))
        self._rotate = np.exp(1j * omega * self.dt_s)
        self._phasor = np.exp(1j * omega * time_s)

    def amplitudes_phases(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Estimated ``A_i`` [m/s^2] and ``p_i`` [rad] of ``a0 = sum A_i sin(w_i t + p_i)``."""
        a_cos = self.theta[0::2]
        a_sin = self.theta[1::2]
        return np.hypot(a_cos, a_sin), np.arctan2(a_cos, a_sin)

    def harmonic_phasors(self) -> NDArray[np.complex128]:
        """``c_i exp(j w_i t_k)`` per harmonic: the real part is its present acceleration."""
        out: NDArray[np.complex128] = (self.theta[0::2] - 1j * self.theta[1::2]) * self._phasor
        return out

    def predict(self) -> NDArray[np.float64]:
        """Predicted ``a0`` at the next ``horizon_steps`` samples [m/s^2] (the harmonic part)."""
        c = (self.theta[0::2] - 1j * self.theta[1::2]) * self._phasor
        return (c @ self._ahead).real
