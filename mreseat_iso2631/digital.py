"""Causal digital ISO 2631-1 weighting filters for sampled signals.

Each analog stage of :mod:`mreseat_iso2631.weighting` (thesis Eqs 3-5..3-8) is mapped
to one second-order section by the bilinear transform with pre-warping at the stage's own
natural frequency ``f0 = sqrt(a2)/(2 pi)`` (the pole-pair frequency f1, f2, f4 or f6), so every
stage is exact at its corner and the cascade is exact at DC. The sections are returned in
scipy's SOS format and applied with :func:`scipy.signal.sosfilt` (causal, zero initial state).

Accuracy (magnitude of the digital cascade against the exact analog response over
0.5-80 Hz, measured by :func:`digital_error`; see ``docs/iso2631.md``): about 1.4 % (0.12 dB)
at fs = 1 kHz and 5.8 % (0.52 dB) at fs = 500 Hz for the 100-Hz band-limited weightings, the
largest error at 80 Hz (frequency warping of the transition and band-limiting stages).

Sample-rate rule: ``fs_hz >= 5 * f_top`` where ``f_top`` is the highest finite stage
frequency of the weighting (the band-limiting low-pass f2 = 100 Hz for Wk, Wd, Wc, We, Wj,
so fs >= 500 Hz; f2 = 0.63 Hz for Wf, so fs >= 3.15 Hz). Below it the bilinear error at
0.8 f_top (80 Hz) grows quickly (2.7 dB at 2.5 f_top) and at fs <= 2 f_top the stage cannot
be represented at all. :func:`minimum_sample_rate_hz` returns the limit.

References
----------
.. [1] ISO 2631-1:1997, Annex A.
.. [2] A. V. Oppenheim, R. W. Schafer, *Discrete-Time Signal Processing*, 3rd ed., 2010,
   section 7.2 (bilinear transformation, frequency pre-warping).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_positive
from mreseat_iso2631.weighting import (
    AnalogStage,
    analog_stages,
    get_weighting,
    weighting_response,
)

__all__ = [
    "SAMPLE_RATE_FACTOR",
    "DigitalDeviation",
    "apply_weighting",
    "digital_error",
    "digital_sos",
    "minimum_sample_rate_hz",
]

#: ``fs_hz`` must be at least this multiple of the highest stage frequency of the weighting.
SAMPLE_RATE_FACTOR = 5.0


def _stage_frequency_hz(stage: AnalogStage) -> float:
    """Natural frequency [Hz] of the stage's pole pair (every Annex A stage has one)."""
    return math.sqrt(stage.a[-1] / stage.a[0]) / (2.0 * math.pi)


def minimum_sample_rate_hz(name: str) -> float:
    """Lowest sample rate [Hz] accepted for weighting ``name`` (5 x its top stage frequency).

    The top stage frequency is the largest of f1, f2, f4, f6 that is finite (f2 = 100 Hz for
    the band-limited weightings, 0.63 Hz for Wf).
    """
    get_weighting(name)
    f_top = max(_stage_frequency_hz(stage) for stage in analog_stages(name))
    return SAMPLE_RATE_FACTOR * f_top


def _check_fs(name: str, fs_hz: float) -> float:
    fs = require_positive("fs_hz", fs_hz, "Hz")
    fs_min = minimum_sample_rate_hz(name)
    if fs < fs_min * (1.0 - 1e-12):
        msg = (f"fs_hz={fs_hz!r} is too low for weighting {name}; expected fs_hz >= "
               f"{fs_min:g} Hz ({SAMPLE_RATE_FACTOR:g} x its highest stage frequency "
               f"{fs_min / SAMPLE_RATE_FACTOR:g} Hz)")
        raise ParameterError(msg)
    return fs


def _bilinear_prewarped(stage: AnalogStage, fs_hz: float) -> NDArray[np.float64]:
    """One SOS row ``[b0, b1, b2, 1, a1, a2]`` of ``stage``, pre-warped at its own f0."""
    omega0 = 2.0 * math.pi * _stage_frequency_hz(stage)
    # Pre-warping: the digital response at omega0 equals the analog one when s is scaled by
    # k = omega0 / (2 fs tan(omega0 / (2 fs))) before the plain bilinear transform.
    k = omega0 / (2.0 * fs_hz * math.tan(omega0 / (2.0 * fs_hz)))
    b = np.asarray(stage.b, dtype=float)
    a = np.asarray(stage.a, dtype=float)
    b = b * k ** np.arange(b.size - 1, -1, -1, dtype=float)
    a = a * k ** np.arange(a.size - 1, -1, -1, dtype=float)
    bz, az = sig.bilinear(b, a, fs=fs_hz)
    bz = np.pad(np.asarray(bz, dtype=float), (3 - len(bz), 0))
    az = np.pad(np.asarray(az, dtype=float), (3 - len(az), 0))
    return np.concatenate([bz / az[0], az / az[0]])


def digital_sos(name: str, fs_hz: float) -> NDArray[np.float64]:
    """Second-order sections of the causal digital weighting ``name`` at ``fs_hz``.

    Parameters
    ----------
    name : str
        Annex A weighting symbol (``"Wk"``, ``"Wd"``, ``"Wc"``, ``"We"``, ``"Wf"``, ``"Wj"``,
        ``"Wk_thesis"``).
    fs_hz : float
        Sample rate [Hz], at least :func:`minimum_sample_rate_hz`.

    Returns
    -------
    ndarray, shape (n_stages, 6)
        scipy.signal SOS rows, one per present analog stage (thesis Eqs 3-5..3-8).

    Raises
    ------
    ParameterError
        Unknown weighting or a sample rate below the limit.
    """
    fs = _check_fs(name, fs_hz)
    return _sos(name, fs).copy()


@lru_cache(maxsize=64)
def _sos(name: str, fs: float) -> NDArray[np.float64]:
    """The design of :func:`digital_sos`, once per weighting and rate (a copy is handed out)."""
    return np.vstack([_bilinear_prewarped(stage, fs) for stage in analog_stages(name)])


def apply_weighting(accel_m_per_s2: ArrayLike, fs_hz: float,
                    weighting: str = "Wk") -> NDArray[np.float64]:
    """Frequency-weighted acceleration ``a_w(t)`` [m/s^2] of a sampled signal (causal).

    Parameters
    ----------
    accel_m_per_s2 : array_like, shape (n,)
        Unweighted acceleration samples [m/s^2], finite.
    fs_hz : float
        Sample rate [Hz].
    weighting : str
        Weighting symbol (default ``"Wk"``, z-axis seat surface, thesis Table 3.3).

    Returns
    -------
    ndarray, shape (n,)
        Weighted acceleration [m/s^2], filtered from a zero initial state.
    """
    accel = require_finite_array("accel_m_per_s2", accel_m_per_s2)
    sos = digital_sos(weighting, fs_hz)
    return np.asarray(sig.sosfilt(sos, accel), dtype=float)


@dataclass(frozen=True, slots=True)
class DigitalDeviation:
    """Worst deviation of the digital weighting from the exact analog one over a band.

    The record :func:`digital_error` returns (a measurement, not an exception):
    ``max_rel_error`` is ``|H_d(f)| / |H_a(f)| - 1`` at ``at_freq_hz`` [Hz], where its
    magnitude is largest in ``[f_low_hz, f_high_hz]``; ``max_error_db`` is the same ratio in
    dB; ``max_phase_error_deg`` [deg] is the largest phase difference in the band.
    """

    weighting: str
    fs_hz: float
    f_low_hz: float
    f_high_hz: float
    max_rel_error: float
    max_error_db: float
    at_freq_hz: float
    max_phase_error_deg: float


def digital_error(name: str, fs_hz: float, *, f_low_hz: float = 0.5, f_high_hz: float = 80.0,
                  n_points: int = 2000) -> DigitalDeviation:
    """Magnitude and phase error of :func:`digital_sos` against :func:`weighting_response`.

    The relative error is ``|H_d(f)| / |H_a(f)| - 1`` on ``n_points`` log-spaced frequencies in
    ``[f_low_hz, f_high_hz]``; the dB error is ``20 log10`` of that ratio at the same point.
    """
    require_positive("f_low_hz", f_low_hz, "Hz")
    if not f_high_hz > f_low_hz or f_high_hz >= fs_hz / 2.0:
        msg = (f"f_high_hz={f_high_hz!r} is out of range; expected f_low_hz={f_low_hz!r} < "
               f"f_high_hz < fs_hz/2={fs_hz / 2.0!r} Hz")
        raise ParameterError(msg)
    freq = np.geomspace(f_low_hz, f_high_hz, n_points)
    _, h_d = sig.sosfreqz(digital_sos(name, fs_hz), worN=freq, fs=fs_hz)
    h_a = weighting_response(name, freq)
    ratio = np.abs(h_d) / np.abs(h_a)
    i = int(np.argmax(np.abs(ratio - 1.0)))
    phase = np.degrees(np.angle(h_d / h_a))
    return DigitalDeviation(weighting=name, fs_hz=float(fs_hz), f_low_hz=float(f_low_hz),
                            f_high_hz=float(f_high_hz), max_rel_error=float(ratio[i] - 1.0),
                            max_error_db=float(20.0 * np.log10(ratio[i])),
                            at_freq_hz=float(freq[i]),
                            max_phase_error_deg=float(np.max(np.abs(phase))))
