"""The combined ISO 2631-1:1985 + ISO 2631-3:1985 z-axis weighting of Wan & Schimmels.

Wan & Schimmels (1997) joined two withdrawn boundaries into one "equivalent subjective
sensitivity" curve over 0.1-80 Hz and inverted it into weighting factors (thesis section
3.2.1, Figure 3.2). This module rebuilds that curve from the thesis text:

* 0.1-0.63 Hz (ISO 2631-3:1985, severe discomfort boundary, z-axis, 8 h): the boundary is
  0.25 m/s^2 from 0.1 Hz to 0.315 Hz "and then increases linearly to 0.80 m/s^2 at the
  frequency of 0.63 Hz";
* 0.63-1 Hz: the connecting line of Figure 3.2, "not experimentally obtained";
* 1-80 Hz (ISO 2631-1:1985, fatigue-decreased proficiency boundary, z-axis, 8 h):
  ``a = 0.63/sqrt(f)`` m/s^2 for 1-4 Hz, 0.315 m/s^2 for 4-8 Hz, ``0.315 f/8`` m/s^2 for
  8-80 Hz (the straight lines of ISO 2631-1:1985 Figure 2a / Table 1; the tabulated
  values are these lines rounded to the R10 series).

The weighting factor is the inverted boundary, ``w(f) = a_ref / a(f)`` with
``a_ref = 0.315 m/s^2``, the most sensitive level of the 1-80 Hz boundary. This is the
normalisation ISO 2631-1:1985 uses for its own weighting factors (``w = 1`` at 4-8 Hz,
0.5 at 1 Hz, 0.1 at 80 Hz), applied with one reference over the whole curve so the two
parts keep their relative levels; the 8 h severe-discomfort level 0.25 m/s^2 therefore
maps to ``w = 1.26`` at 0.1-0.315 Hz.

Reading of "increases linearly": Figure 3.2 is drawn on log-log axes like every ISO 2631
boundary, so the rise 0.315 -> 0.63 Hz and the 0.63 -> 1 Hz connector are taken as straight
lines on log-log axes (power laws through the stated end points). A straight line on a
linear frequency axis changes the factor at 0.4 and 0.5 Hz by less than 8 % and moves the
Table 3.5 damping of case 1 from -0.3 % to -1.5 % of the thesis's; see
``docs/passive_design.md``.

References
----------
.. [1] Thesis ``000_4100525da173c66a``, section 3.2.1 and Figure 3.2.
.. [2] Y. Wan and J. M. Schimmels, 1997, as cited by the thesis for Figure 3.2 (the thesis
   gives no reference list; the curve is rebuilt from its text, not from the paper).
.. [3] ISO 2631-1:1985, Evaluation of human exposure to whole-body vibration -- Part 1:
   General requirements (fatigue-decreased proficiency boundary, Table 1, z-axis).
.. [4] ISO 2631-3:1985, Part 3: Evaluation of exposure to whole-body z-axis vertical
   vibration in the frequency range 0.1 to 0.63 Hz (severe discomfort boundary).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError

__all__ = [
    "MAX_FREQ_HZ",
    "MIN_FREQ_HZ",
    "REFERENCE_ACCEL_M_S2",
    "WAN1985",
    "boundary_accel_m_s2",
    "weighting_factor",
]

WAN1985 = "Wan1985"
"""Name under which :func:`weighting_factor` is registered with
:func:`mreseat_iso2631.weighting.weighting_magnitude`."""

MIN_FREQ_HZ = 0.1
"""Lowest frequency of the curve [Hz] (ISO 2631-3:1985 range starts at 0.1 Hz)."""
MAX_FREQ_HZ = 80.0
"""Highest frequency of the curve [Hz] (ISO 2631-1:1985 range ends at 80 Hz)."""

REFERENCE_ACCEL_M_S2 = 0.315
"""``a_ref`` [m/s^2]: 8 h fatigue-decreased proficiency level at 4-8 Hz, where ``w = 1``."""

_SD_PLATEAU_M_S2 = 0.25  # ISO 2631-3:1985 severe discomfort, 8 h, 0.1-0.315 Hz (thesis 3.2.1)
_SD_CORNER_HZ = 0.315
_SD_END_HZ = 0.63
_SD_END_M_S2 = 0.80  # thesis 3.2.1: "increases linearly to 0.80 m/s^2 at 0.63 Hz"
_FDP_1HZ_M_S2 = 0.63  # ISO 2631-1:1985, 8 h FDP at 1 Hz (= 0.315 * sqrt(4))
_FDP_FLAT_LOW_HZ = 4.0
_FDP_FLAT_HIGH_HZ = 8.0
# Frequencies are compared with this relative slack so nominal band centres (0.1, 80 Hz)
# and exact ones (10^(n/10)) both fall inside the curve.
_EDGE_RTOL = 0.02


def _loglog_line(freq_hz: NDArray[np.float64], f_a: float, a_a: float, f_b: float,
                 a_b: float) -> NDArray[np.float64]:
    """Power law through ``(f_a, a_a)`` and ``(f_b, a_b)``: a straight line on log-log axes."""
    slope = math.log(a_b / a_a) / math.log(f_b / f_a)
    return a_a * (freq_hz / f_a) ** slope


def _checked(freq_hz: ArrayLike) -> NDArray[np.float64]:
    freq = np.asarray(freq_hz, dtype=float)
    if freq.size == 0:
        msg = "freq_hz is empty; expected at least one frequency in 0.1-80 Hz"
        raise ParameterError(msg)
    bad = ~np.isfinite(freq) | (freq < MIN_FREQ_HZ * (1 - _EDGE_RTOL)) | (
        freq > MAX_FREQ_HZ * (1 + _EDGE_RTOL))
    if bad.any():
        value = freq[bad].ravel()[0]
        msg = (f"freq_hz contains {value!r}; the Wan & Schimmels 1985 curve is defined for "
               f"{MIN_FREQ_HZ} <= freq_hz <= {MAX_FREQ_HZ} Hz")
        raise ParameterError(msg)
    return freq


def boundary_accel_m_s2(freq_hz: ArrayLike) -> NDArray[np.float64]:
    """The combined 8 h boundary acceleration ``a(f)`` [m/s^2] behind Figure 3.2.

    Parameters
    ----------
    freq_hz : array_like
        Frequencies [Hz] in 0.1-80 Hz (2 % slack at the ends for band centres).

    Returns
    -------
    ndarray
        rms acceleration boundary [m/s^2], same shape as ``freq_hz``.

    Notes
    -----
    Piecewise, see the module docstring: ISO 2631-3:1985 severe discomfort (8 h) below
    0.63 Hz, a log-log connector from 0.63 to 1 Hz, ISO 2631-1:1985 fatigue-decreased
    proficiency (8 h) from 1 to 80 Hz.
    """
    freq = _checked(freq_hz)
    rise = _loglog_line(freq, _SD_CORNER_HZ, _SD_PLATEAU_M_S2, _SD_END_HZ, _SD_END_M_S2)
    bridge = _loglog_line(freq, _SD_END_HZ, _SD_END_M_S2, 1.0, _FDP_1HZ_M_S2)
    fdp_low = _FDP_1HZ_M_S2 / np.sqrt(freq)
    fdp_high = REFERENCE_ACCEL_M_S2 * freq / _FDP_FLAT_HIGH_HZ
    return np.select(
        [
            freq <= _SD_CORNER_HZ,
            freq <= _SD_END_HZ,
            freq < 1.0,
            freq < _FDP_FLAT_LOW_HZ,
            freq <= _FDP_FLAT_HIGH_HZ,
        ],
        [np.full_like(freq, _SD_PLATEAU_M_S2), rise, bridge, fdp_low,
         np.full_like(freq, REFERENCE_ACCEL_M_S2)],
        default=fdp_high,
    )


def weighting_factor(freq_hz: ArrayLike) -> NDArray[np.float64]:
    """Weighting factor ``w(f) = a_ref / a(f)`` [-] of the Wan & Schimmels 1985 curve.

    Parameters
    ----------
    freq_hz : array_like
        Frequencies [Hz] in 0.1-80 Hz.

    Returns
    -------
    ndarray
        Weighting factor [-]: 1.26 at 0.1-0.315 Hz, 0.394 at 0.63 Hz, 0.5 at 1 Hz, 1 at
        4-8 Hz, 0.1 at 80 Hz.

    Notes
    -----
    Thesis section 3.2.1, Figure 3.2; ``a_ref`` = :data:`REFERENCE_ACCEL_M_S2`.
    """
    return REFERENCE_ACCEL_M_S2 / boundary_accel_m_s2(freq_hz)


def _register() -> None:
    from mreseat_iso2631 import weighting

    weighting.register_magnitude_weighting(WAN1985, weighting_factor)


_register()
