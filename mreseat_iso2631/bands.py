"""One-third-octave band rms of sampled acceleration (thesis Figs 3.3 and 3.5 procedure).

Bands are the base-10 one-third octaves of IEC 61260-1 / ISO 266: exact mid-band frequency
``f_m = 10^(n/10)`` Hz, edges ``f_m 10^(-1/20)`` and ``f_m 10^(+1/20)``, labelled with the
preferred (nominal) centre frequencies 0.1, 0.125, 0.16, ... 80, 100 Hz.

Method: FFT band integration. The one-sided power spectrum of the (unwindowed, mean kept)
record is summed over the FFT bins whose frequency lies in ``[f_lower, f_upper)`` (Parseval),
so the band mean squares add up to the record's mean square when the bands cover all its
content. This is exact for periodic records (integer number of periods) and has leakage
otherwise; it is not the causal filter bank of IEC 61260. A band narrower than the FFT bin
spacing ``fs/n`` would hold no bin, so the lowest band must be at least one bin wide
(record duration >= 1 / bandwidth).

The weighted band rms ``W(f_m) a_i`` and the band-sum ``a_w = [sum (W_i a_i)^2]^(1/2)`` use
the analog weighting factor at the preferred centre frequency, as the thesis's procedure
(section 3.2.2.1, Figure 3.5 text) describes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_positive
from mreseat_iso2631.weighting import weighting_magnitude

__all__ = [
    "PREFERRED_CENTRES_HZ",
    "BandSpectrum",
    "band_sum_rms",
    "third_octave_bands",
    "third_octave_rms",
]

# Preferred one-third-octave centre frequencies (IEC 61260-1 Annex E / ISO 266), 0.01-1000 Hz
# per decade; the band index n gives the exact centre 10^(n/10).
_DECADE = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)
PREFERRED_CENTRES_HZ: dict[int, float] = {
    10 * decade + i: round(value * 10.0**decade, 6)
    for decade in range(-2, 3) for i, value in enumerate(_DECADE)
}


def _band_index(freq_hz: float) -> int:
    return round(10.0 * math.log10(freq_hz))


def third_octave_bands(f_low_hz: float = 0.1, f_high_hz: float = 80.0) -> NDArray[np.float64]:
    """Bands from ``f_low_hz`` to ``f_high_hz`` (preferred centres) as rows
    ``[nominal_centre_hz, exact_centre_hz, lower_edge_hz, upper_edge_hz]``."""
    low = require_positive("f_low_hz", f_low_hz, "Hz")
    high = require_positive("f_high_hz", f_high_hz, "Hz")
    n_low, n_high = _band_index(low), _band_index(high)
    if n_high < n_low or n_low not in PREFERRED_CENTRES_HZ or n_high not in PREFERRED_CENTRES_HZ:
        msg = (f"band range f_low_hz={f_low_hz!r} .. f_high_hz={f_high_hz!r} is out of range; "
               "expected 0.01 Hz <= f_low_hz <= f_high_hz <= 800 Hz")
        raise ParameterError(msg)
    rows = []
    for n in range(n_low, n_high + 1):
        centre = 10.0 ** (n / 10.0)
        rows.append([PREFERRED_CENTRES_HZ[n], centre, centre * 10.0**-0.05,
                     centre * 10.0**0.05])
    return np.asarray(rows, dtype=float)


@dataclass(frozen=True, slots=True)
class BandSpectrum:
    """One-third-octave band rms of a record.

    Attributes
    ----------
    centre_freq_hz : ndarray
        Preferred (nominal) centre frequencies [Hz].
    lower_freq_hz, upper_freq_hz : ndarray
        Exact band edges [Hz].
    rms_m_s2 : ndarray
        Band rms acceleration [m/s^2].
    """

    centre_freq_hz: NDArray[np.float64]
    lower_freq_hz: NDArray[np.float64]
    upper_freq_hz: NDArray[np.float64]
    rms_m_s2: NDArray[np.float64]

    def weighted(self, weighting: str = "Wk") -> NDArray[np.float64]:
        """Band rms times the weighting factor at the nominal centre [m/s^2]."""
        return self.rms_m_s2 * weighting_magnitude(weighting, self.centre_freq_hz)


def third_octave_rms(accel_m_per_s2: ArrayLike, fs_hz: float, *, f_low_hz: float = 0.1,
                     f_high_hz: float = 80.0) -> BandSpectrum:
    """One-third-octave band rms [m/s^2] of ``accel_m_per_s2`` by FFT band integration.

    Parameters
    ----------
    accel_m_per_s2 : array_like, shape (n,)
        Acceleration samples [m/s^2].
    fs_hz : float
        Sample rate [Hz]; the top band edge must be below ``fs_hz / 2``.
    f_low_hz, f_high_hz : float
        Nominal centre frequencies [Hz] of the lowest and highest band.

    Raises
    ------
    ParameterError
        Bad samples, a top band above Nyquist, or a record too short to resolve the lowest
        band (fewer FFT bins than one per band).
    """
    accel = require_finite_array("accel_m_per_s2", accel_m_per_s2)
    fs = require_positive("fs_hz", fs_hz, "Hz")
    bands = third_octave_bands(f_low_hz, f_high_hz)
    if bands[-1, 3] >= fs / 2.0:
        msg = (f"f_high_hz={f_high_hz!r}: the band's upper edge {bands[-1, 3]:.4g} Hz is at or "
               f"above Nyquist {fs / 2.0:g} Hz; expected a lower f_high_hz or a higher fs_hz")
        raise ParameterError(msg)
    n = accel.size
    bin_hz = fs / n
    width0 = bands[0, 3] - bands[0, 2]
    if bin_hz > width0:
        msg = (f"record of {n / fs:g} s is too short for the {bands[0, 0]:g} Hz band "
               f"(width {width0:.4g} Hz < FFT bin {bin_hz:.4g} Hz); expected a duration >= "
               f"{1.0 / width0:.4g} s or a higher f_low_hz")
        raise ParameterError(msg)
    spectrum = np.fft.rfft(accel)
    power = np.abs(spectrum) ** 2 / n**2
    power[1:] *= 2.0
    if n % 2 == 0:
        power[-1] /= 2.0  # the Nyquist bin appears once
    freq = np.fft.rfftfreq(n, d=1.0 / fs)
    rms = np.array([math.sqrt(float(np.sum(power[(freq >= lo) & (freq < hi)])))
                    for lo, hi in bands[:, 2:4]])
    return BandSpectrum(centre_freq_hz=bands[:, 0], lower_freq_hz=bands[:, 2],
                        upper_freq_hz=bands[:, 3], rms_m_s2=rms)


def band_sum_rms(band_rms_m_s2: ArrayLike, centre_freq_hz: ArrayLike,
                 weighting: str = "Wk") -> float:
    """Overall weighted rms ``[sum (W(f_i) a_i)^2]^(1/2)`` [m/s^2] from band rms values."""
    a = require_finite_array("band_rms_m_s2", band_rms_m_s2)
    f = require_finite_array("centre_freq_hz", centre_freq_hz)
    if a.shape != f.shape:
        msg = f"band_rms_m_s2 has shape {a.shape} but centre_freq_hz {f.shape}; expected equal"
        raise ParameterError(msg)
    return float(np.sqrt(np.sum((weighting_magnitude(weighting, f) * a) ** 2)))
