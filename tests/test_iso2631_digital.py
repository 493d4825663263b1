"""Causal digital weightings against the exact analog response and an independent simulation."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal as sig

from mreseat_core.errors import ParameterError
from mreseat_iso2631 import (
    analog_ba,
    apply_weighting,
    digital_error,
    digital_sos,
    minimum_sample_rate_hz,
    weighting_magnitude,
)

BAND_LIMITED = ["Wk", "Wd", "Wc", "We", "Wj"]

# Stated bounds of docs/iso2631.md (measured: 1.42 % / 0.125 dB at 1 kHz, 5.79 % / 0.52 dB
# at 500 Hz, both at 80 Hz; phase 1.3 deg / 5.3 deg).
BOUNDS = {1000.0: (0.015, 0.13, 1.5), 500.0: (0.06, 0.53, 6.0)}


@pytest.mark.parametrize("fs_hz", sorted(BOUNDS))
@pytest.mark.parametrize("name", BAND_LIMITED)
def test_digital_vs_analog_over_0p5_to_80_hz(name: str, fs_hz: float) -> None:
    """Bilinear + per-stage pre-warp stays within the stated bound over 0.5-80 Hz."""
    rel_bound, db_bound, phase_bound = BOUNDS[fs_hz]
    err = digital_error(name, fs_hz, f_low_hz=0.5, f_high_hz=80.0)
    assert abs(err.max_rel_error) < rel_bound
    assert abs(err.max_error_db) < db_bound
    assert err.max_phase_error_deg < phase_bound


@pytest.mark.parametrize("fs_hz", [1000.0, 500.0])
def test_wf_digital_over_its_band(fs_hz: float) -> None:
    """Wf (motion sickness, 0.1-0.5 Hz): stages far below Nyquist, error < 1e-4."""
    err = digital_error("Wf", fs_hz, f_low_hz=0.1, f_high_hz=0.5)
    assert abs(err.max_rel_error) < 1e-4


def test_error_decreases_with_sample_rate() -> None:
    """Warping error falls roughly with (f/fs)^2: halving fs from 1 kHz raises it > 3x."""
    e_1k = abs(digital_error("Wk", 1000.0).max_rel_error)
    e_2k = abs(digital_error("Wk", 2000.0).max_rel_error)
    e_500 = abs(digital_error("Wk", 500.0).max_rel_error)
    assert e_2k < e_1k < e_500
    assert e_500 / e_1k > 3.0


def test_sine_steady_state_matches_analog_gain() -> None:
    """A 6.3 Hz sine through sosfilt settles to amplitude |W_analog(6.3 Hz)| within 0.1 %
    (independent of sosfreqz: measured on the time signal)."""
    fs, f = 1000.0, 6.3
    t = np.arange(int(30 * fs)) / fs
    y = apply_weighting(np.sin(2 * np.pi * f * t), fs, "Wk")
    tail = y[int(20 * fs):]
    amplitude = np.sqrt(2.0) * np.sqrt(np.mean(tail**2))
    assert amplitude == pytest.approx(weighting_magnitude("Wk", [f])[0], rel=1e-3)


def test_time_response_matches_lsim_of_analog_ba() -> None:
    """Digital Wk output of a multi-sine agrees with scipy.signal.lsim of the analog transfer
    function (a second, independent discretisation) to 1 % of the output rms at 1 kHz."""
    fs = 1000.0
    t = np.arange(int(20 * fs)) / fs
    x = np.sin(2 * np.pi * 1.0 * t) + 0.7 * np.sin(2 * np.pi * 5.0 * t + 0.3) \
        + 0.4 * np.sin(2 * np.pi * 20.0 * t + 1.1)
    y_digital = apply_weighting(x, fs, "Wk")
    b, a = analog_ba("Wk")
    _, y_analog, _ = sig.lsim(sig.lti(b, a), x, t)
    settled = slice(int(10 * fs), None)
    diff = y_digital[settled] - y_analog[settled]
    assert np.sqrt(np.mean(diff**2)) < 0.01 * np.sqrt(np.mean(y_analog[settled] ** 2))


def test_sos_shape_and_stability() -> None:
    sos = digital_sos("Wk", 1000.0)
    assert sos.shape == (4, 6)
    for row in sos:
        assert np.all(np.abs(np.roots(row[3:])) < 1.0)
    assert digital_sos("Wd", 1000.0).shape == (3, 6)
    assert digital_sos("Wj", 1000.0).shape == (3, 6)


def test_minimum_sample_rate_rule() -> None:
    """fs >= 5 x the top stage frequency: 500 Hz for f2 = 100 Hz, 3.15 Hz for Wf (f2 0.63)."""
    assert minimum_sample_rate_hz("Wk") == pytest.approx(500.0)
    assert minimum_sample_rate_hz("Wf") == pytest.approx(3.15)
    digital_sos("Wk", 500.0)  # the limit itself is accepted
    with pytest.raises(ParameterError, match=r"fs_hz=499.0 is too low for weighting Wk; "
                                             r"expected fs_hz >= 500 Hz"):
        digital_sos("Wk", 499.0)
    with pytest.raises(ParameterError, match=r"fs_hz=-1.0 is out of range"):
        digital_sos("Wk", -1.0)


def test_apply_weighting_rejects_bad_samples() -> None:
    with pytest.raises(ParameterError, match=r"accel_m_per_s2 contains a non-finite value"):
        apply_weighting([0.0, np.nan, 1.0], 1000.0)
    with pytest.raises(ParameterError, match=r"accel_m_per_s2 is empty"):
        apply_weighting([], 1000.0)
