"""One-third-octave band rms by FFT band integration: closed forms and Parseval."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_core.errors import ParameterError
from mreseat_iso2631 import (
    band_sum_rms,
    third_octave_bands,
    third_octave_rms,
    weighting_magnitude,
)

FS = 200.0


def test_band_table() -> None:
    """Preferred centres 0.1..80 Hz (IEC 61260-1 / ISO 266), base-10 edges f_m 10^(+-1/20)."""
    bands = third_octave_bands(0.1, 80.0)
    assert bands.shape == (30, 4)
    assert list(bands[:4, 0]) == [0.1, 0.125, 0.16, 0.2]
    assert list(bands[-3:, 0]) == [50.0, 63.0, 80.0]
    np.testing.assert_allclose(bands[:, 3] / bands[:, 2], 10.0**0.1, rtol=1e-12)
    np.testing.assert_allclose(bands[1:, 2], bands[:-1, 3], rtol=1e-12)  # contiguous
    with pytest.raises(ParameterError, match=r"expected 0.01 Hz <= f_low_hz <= f_high_hz"):
        third_octave_bands(10.0, 1.0)


def test_sines_land_in_their_bands() -> None:
    """Two sines at band centres (integer periods, no leakage): band rms = A/sqrt(2) there,
    zero elsewhere (to 1e-9); a DC offset is outside every band."""
    t = np.arange(int(100 * FS)) / FS
    x = 2.0 * np.sin(2 * np.pi * 4.0 * t) + 0.5 * np.sin(2 * np.pi * 12.5 * t + 0.4) + 0.3
    spec = third_octave_rms(x, FS, f_low_hz=0.5, f_high_hz=80.0)
    expected = np.zeros_like(spec.rms_m_s2)
    expected[list(spec.centre_freq_hz).index(4.0)] = 2.0 / math.sqrt(2)
    expected[list(spec.centre_freq_hz).index(12.5)] = 0.5 / math.sqrt(2)
    np.testing.assert_allclose(spec.rms_m_s2, expected, atol=1e-9)


def test_parseval_for_broadband_noise() -> None:
    """Band mean squares sum to the record's mean square over the covered bins (Parseval)."""
    rng = np.random.default_rng(7)
    x = rng.standard_normal(int(200 * FS))
    spec = third_octave_rms(x, FS, f_low_hz=0.1, f_high_hz=80.0)
    spectrum = np.fft.rfft(x)
    freq = np.fft.rfftfreq(x.size, 1 / FS)
    covered = (freq >= spec.lower_freq_hz[0]) & (freq < spec.upper_freq_hz[-1])
    mean_square = 2 * np.sum(np.abs(spectrum[covered]) ** 2) / x.size**2
    assert np.sum(spec.rms_m_s2**2) == pytest.approx(mean_square, rel=1e-10)


def test_band_sum_of_a_sine_equals_weighted_rms() -> None:
    """A 6.3 Hz-band sine: [sum (W_i a_i)^2]^(1/2) = |W(6.3)| A/sqrt(2)."""
    t = np.arange(int(100 * FS)) / FS
    x = np.sin(2 * np.pi * 6.3 * t)
    spec = third_octave_rms(x, FS, f_low_hz=1.0, f_high_hz=80.0)
    assert band_sum_rms(spec.rms_m_s2, spec.centre_freq_hz, "Wk") == pytest.approx(
        weighting_magnitude("Wk", [6.3])[0] / math.sqrt(2), rel=1e-9)
    np.testing.assert_allclose(spec.weighted("Wk"),
                               spec.rms_m_s2 * weighting_magnitude("Wk", spec.centre_freq_hz))


def test_band_errors() -> None:
    x = np.ones(int(10 * FS))
    with pytest.raises(ParameterError, match=r"record of 10 s is too short for the 0.1 Hz band"):
        third_octave_rms(x, FS, f_low_hz=0.1)
    with pytest.raises(ParameterError, match=r"at or above Nyquist 100 Hz"):
        third_octave_rms(x, FS, f_low_hz=1.0, f_high_hz=100.0)
    with pytest.raises(ParameterError, match=r"band_rms_m_s2 has shape \(2,\) but"):
        band_sum_rms([1.0, 2.0], [1.0], "Wk")
