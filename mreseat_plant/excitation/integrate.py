"""Drift-free integration of a sampled floor acceleration to velocity and displacement.

Integrating a measured (or synthetic, non-periodic) acceleration record twice amplifies
any offset and the lowest frequencies without bound: a 1 mm/s^2 bias alone gives 50 mm of
displacement drift after 10 s. The seat model needs the floor displacement and velocity
(``u = [x0, x0']``), so the record is integrated in three documented steps:

1. trapezoid rule twice: ``v_raw``, ``x_raw`` (both start at zero);
2. the unknown initial velocity and displacement and any acceleration bias make
   ``x_raw - x_true = p0 + p1 t + p2 t^2``: the least-squares quadratic is removed from
   the displacement and its derivative ``p1 + 2 p2 t`` from the velocity, so ``x' = v``
   still holds ("detrended trapezoid");
3. both are high-passed with the same zero-phase Butterworth filter (order 2 run forward
   and backward with Gustafsson's edge initialisation, a 4th-order magnitude response,
   -6 dB at ``highpass_hz``), which removes the random-walk part of broadband records.

The default ``highpass_hz = 0.5`` is the lower end of the ISO 2631-1 Wk range
(0.5-80 Hz), so nothing the occupant's weighting sees is removed; below about
``2 * highpass_hz`` the floor motion is attenuated. The returned acceleration is the
record itself. Accuracy on a sine (tests/test_excitation_integrate.py): about 0.1 % of
the amplitude in the interior of a record of 50 periods, a few % at the first and last
period; the error scales like 1 / (number of periods) because a finite sine has a
least-squares quadratic component of its own.

References
----------
.. [1] ISO 2631-1:1997, 6.4.1 (0.5-80 Hz frequency range of the weighted accelerations).
"""

from __future__ import annotations

import numpy as np
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_positive

__all__ = ["DEFAULT_HIGHPASS_HZ", "integrate_acceleration"]

DEFAULT_HIGHPASS_HZ = 0.5
"""High-pass corner [Hz]: the lower limit of the ISO 2631-1 Wk frequency range."""


def _highpass(signal: NDArray[np.float64], ba: tuple[NDArray[np.float64], NDArray[np.float64]],
              ) -> NDArray[np.float64]:
    return scipy.signal.filtfilt(ba[0], ba[1], signal, method="gust")


def _cumtrapz(signal: NDArray[np.float64], dt_s: float) -> NDArray[np.float64]:
    out = np.empty_like(signal)
    out[0] = 0.0
    np.cumsum(0.5 * dt_s * (signal[1:] + signal[:-1]), out=out[1:])
    return out


def integrate_acceleration(
    accel_m_per_s2: ArrayLike,
    fs_hz: float,
    *,
    highpass_hz: float = DEFAULT_HIGHPASS_HZ,
    highpass: bool = True,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """High-passed acceleration, velocity and displacement of a sampled floor acceleration.

    Parameters
    ----------
    accel_m_per_s2 : array_like, shape (n,)
        Floor acceleration [m/s^2] sampled at ``fs_hz``; at least 16 samples.
    fs_hz : float
        Sample rate [Hz], > 0.
    highpass_hz : float
        High-pass corner [Hz], 0 < value < fs_hz / 2 (default 0.5 Hz).
    highpass : bool
        Apply step 3 (default True); False returns the detrended trapezoid only.

    Returns
    -------
    accel_m_per_s2, velocity_m_per_s, displacement_m : ndarray, shape (n,)
        Floor motion [m/s^2, m/s, m] in the band above ``highpass_hz``.

    Raises
    ------
    ParameterError
        Non-finite or too short input, or a corner outside ``(0, fs/2)``.
    """
    accel = require_finite_array("accel_m_per_s2", accel_m_per_s2)
    fs = require_positive("fs_hz", fs_hz, "Hz")
    corner = require_positive("highpass_hz", highpass_hz, "Hz")
    if corner >= 0.5 * fs:
        msg = (f"highpass_hz={highpass_hz!r} is out of range; expected 0 < value < "
               f"fs_hz/2 = {0.5 * fs:g} Hz")
        raise ParameterError(msg)
    if accel.size < 16:
        msg = f"accel_m_per_s2 has {accel.size} samples; expected at least 16"
        raise ParameterError(msg)
    ba = scipy.signal.butter(2, corner, btype="highpass", fs=fs)
    dt = 1.0 / fs
    v_raw = _cumtrapz(accel, dt)
    x_raw = _cumtrapz(v_raw, dt)
    # Unknown initial velocity and displacement, and any acceleration bias, make
    # x_raw - x_true = p0 + p1 t + p2 t^2: remove the least-squares quadratic from the
    # displacement and its derivative from the velocity, so x' = v still holds.
    t = np.arange(accel.size) * dt
    t_scaled = t / max(t[-1], dt)
    p2, p1, p0 = np.polyfit(t_scaled, x_raw, 2)
    x_detrended = x_raw - (p0 + p1 * t_scaled + p2 * t_scaled**2)
    v_detrended = v_raw - (p1 + 2.0 * p2 * t_scaled) / max(t[-1], dt)
    if not highpass:
        return accel.copy(), v_detrended, x_detrended
    return accel.copy(), _highpass(v_detrended, ba), _highpass(x_detrended, ba)
