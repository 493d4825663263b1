"""One-third-octave bands (each convention against closed forms) and band rms by FFT band
integration: closed forms and Parseval."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_core.errors import ParameterError
from mreseat_iso2631 import (
    PREFERRED_CENTRES_HZ,
    band_sum_rms,
    third_octave_rms,
    weighting_magnitude,
)
from mreseat_iso2631.bands import BAND_CONVENTIONS, BandConvention, third_octave_bands

FS = 200.0


def test_band_table() -> None:
    """Nominal centres 0.1..80 Hz (IEC 61260-1 / ISO 266), base-10 edges f_m 10^(+-1/20)."""
    bands = third_octave_bands(0.1, 80.0, convention="base10_exact")
    assert len(bands) == 30
    assert list(bands.nominal_centre_hz[:4]) == [0.1, 0.125, 0.16, 0.2]
    assert list(bands.nominal_centre_hz[-3:]) == [50.0, 63.0, 80.0]
    np.testing.assert_allclose(bands.upper_hz / bands.lower_hz, 10.0**0.1, rtol=1e-12)
    np.testing.assert_allclose(bands.lower_hz[1:], bands.upper_hz[:-1], rtol=1e-12)  # contiguous
    with pytest.raises(ParameterError, match=r"expected 0.01 Hz <= f_low_hz <= f_high_hz"):
        third_octave_bands(10.0, 1.0, convention="base10_exact")
    with pytest.raises(ParameterError, match=r"convention='base10' is invalid; expected one of"):
        third_octave_bands(1.0, 10.0, convention="base10")  # type: ignore[arg-type]


# ISO 266:1997 Table 1 / IEC 61260-1:2014 Annex E: nominal one-third-octave mid-band
# frequencies 0.1-100 Hz, typed from the standard's table (not computed).
ISO_266_NOMINAL_HZ = [0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8,
                      1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0,
                      10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0]


@pytest.mark.parametrize("convention", BAND_CONVENTIONS)
def test_every_convention_is_what_its_name_says(convention: BandConvention) -> None:
    """Each convention against closed forms written independently of the module.

    IEC 61260-1 clause 5.2 (base 10, fraction b = 3): exact mid-band frequency
    f_m = 1000 Hz 10^(x/10) with x the band number relative to 1 kHz, edges
    f_m 10^(-+1/20). Thesis Eqs 3-27/3-28: f_u = f_c 2^(1/6), f_l = f_c / 2^(1/6) around
    f_c = the nominal centre ("nominal_base2") or the exact one ("exact_base2"). Every
    convention labels its bands with the ISO 266 nominal frequencies.
    """
    bands = third_octave_bands(0.1, 100.0, convention=convention)
    assert bands.convention == convention
    x = np.arange(-40, -9)  # 0.1 Hz = 1000 Hz 10^(-40/10), 100 Hz = 1000 Hz 10^(-10/10)
    exact_hz = 1000.0 * np.power(10.0, x / 10.0)
    assert bands.nominal_centre_hz.tolist() == ISO_266_NOMINAL_HZ
    np.testing.assert_array_equal(bands.band_number, x + 30)
    # the nominal numbers round the exact centres by less than 1.3 % (R10 preferred numbers)
    assert np.max(np.abs(bands.nominal_centre_hz / exact_hz - 1.0)) < 0.013
    if convention == "base10_exact":
        np.testing.assert_allclose(bands.centre_hz, exact_hz, rtol=1e-13)
        np.testing.assert_allclose(bands.lower_hz, exact_hz / 10.0 ** (1 / 20), rtol=1e-13)
        np.testing.assert_allclose(bands.upper_hz, exact_hz * 10.0 ** (1 / 20), rtol=1e-13)
    else:
        centre = np.array(ISO_266_NOMINAL_HZ) if convention == "nominal_base2" else exact_hz
        np.testing.assert_allclose(bands.centre_hz, centre, rtol=1e-13)
        np.testing.assert_allclose(bands.lower_hz, centre / 2.0 ** (1 / 6), rtol=1e-13)
        np.testing.assert_allclose(bands.upper_hz, centre * 2.0 ** (1 / 6), rtol=1e-13)
    np.testing.assert_allclose(np.sqrt(bands.lower_hz * bands.upper_hz), bands.centre_hz,
                               rtol=1e-13)
    np.testing.assert_allclose(bands.width_hz, bands.upper_hz - bands.lower_hz, rtol=0)


def test_nominal_centres_are_the_preferred_numbers_in_every_decade() -> None:
    """PREFERRED_CENTRES_HZ, 0.01-800 Hz: the R10 numbers of ISO 266 times a power of ten,
    each the closest double to its decimal value (0.16 Hz is 0.16, not 1.6 * 0.1)."""
    r10 = ["1", "1.25", "1.6", "2", "2.5", "3.15", "4", "5", "6.3", "8"]
    expected = {10 * d + i: float(f"{value}e{d}") for d in range(-2, 3)
                for i, value in enumerate(r10)}
    assert expected == PREFERRED_CENTRES_HZ
    assert PREFERRED_CENTRES_HZ[-8] == 0.16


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
