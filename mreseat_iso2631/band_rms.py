"""One-third-octave band rms of sampled acceleration (thesis Figs 3.3 and 3.5 procedure).

The bands are the IEC 61260-1 base-10 bands (``"base10_exact"`` of
:mod:`mreseat_iso2631.bands`): exact mid-band frequency ``f_m = 10^(n/10)`` Hz, edges
``f_m 10^(-1/20)`` and ``f_m 10^(+1/20)``, labelled with the nominal centre frequencies
0.1, 0.125, 0.16, ... 80, 100 Hz.

Method: FFT band integration. The one-sided power spectrum of the (unwindowed, mean kept)
record is summed over the FFT bins whose frequency lies in ``[f_lower, f_upper)`` (Parseval),
so the band mean squares add up to the record's mean square when the bands cover all its
content. This is exact for periodic records (integer number of periods) and has leakage
otherwise; it is not the causal filter bank of IEC 61260. A band narrower than the FFT bin
spacing ``fs/n`` would hold no bin, so the lowest band must be at least one bin wide
(record duration >= 1 / bandwidth).

The weighted band rms ``W(f_m) a_i`` and the band-sum ``a_w = [sum (W_i a_i)^2]^(1/2)`` use
the analog weighting factor at the nominal centre frequency, as the thesis's procedure
(section 3.2.2.1, Figure 3.5 text) describes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_positive
from mreseat_iso2631.bands import third_octave_bands
from mreseat_iso2631.weighting import weighting_magnitude

__all__ = ["BandSpectrum", "band_sum_rms", "third_octave_rms"]


@dataclass(frozen=True, slots=True)
class BandSpectrum:
    """One-third-octave band rms of a record.

    Attributes
    ----------
    centre_freq_hz : ndarray
        Nominal centre frequencies [Hz].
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
    bands = third_octave_bands(f_low_hz, f_high_hz, convention="base10_exact")
    top_edge_hz = float(bands.upper_hz[-1])
    if top_edge_hz >= fs / 2.0:
        msg = (f"f_high_hz={f_high_hz!r}: the band's upper edge {top_edge_hz:.4g} Hz is at or "
               f"above Nyquist {fs / 2.0:g} Hz; expected a lower f_high_hz or a higher fs_hz")
        raise ParameterError(msg)
    n = accel.size
    bin_hz = fs / n
    width0 = float(bands.width_hz[0])
    if bin_hz > width0:
        msg = (f"record of {n / fs:g} s is too short for the {bands.nominal_centre_hz[0]:g} Hz "
               f"band (width {width0:.4g} Hz < FFT bin {bin_hz:.4g} Hz); expected a duration "
               f">= {1.0 / width0:.4g} s or a higher f_low_hz")
        raise ParameterError(msg)
    spectrum = np.fft.rfft(accel)
    power = np.abs(spectrum) ** 2 / n**2
    power[1:] *= 2.0
    if n % 2 == 0:
        power[-1] /= 2.0  # the Nyquist bin appears once
    freq = np.fft.rfftfreq(n, d=1.0 / fs)
    rms = np.array([math.sqrt(float(np.sum(power[(freq >= lo) & (freq < hi)])))
                    for lo, hi in zip(bands.lower_hz, bands.upper_hz, strict=True)])
    return BandSpectrum(centre_freq_hz=bands.nominal_centre_hz, lower_freq_hz=bands.lower_hz,
                        upper_freq_hz=bands.upper_hz, rms_m_s2=rms)


def band_sum_rms(band_rms_m_s2: ArrayLike, centre_freq_hz: ArrayLike,
                 weighting: str = "Wk") -> float:
    """Overall weighted rms ``[sum (W(f_i) a_i)^2]^(1/2)`` [m/s^2] from band rms values."""
    a = require_finite_array("band_rms_m_s2", band_rms_m_s2)
    f = require_finite_array("centre_freq_hz", centre_freq_hz)
    if a.shape != f.shape:
        msg = f"band_rms_m_s2 has shape {a.shape} but centre_freq_hz {f.shape}; expected equal"
        raise ParameterError(msg)
    return float(np.sqrt(np.sum((weighting_magnitude(weighting, f) * a) ** 2)))
