"""ISO 2631-1 evaluation (thesis Eqs 3-1..3-4) against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_core.errors import ParameterError
from mreseat_iso2631 import (
    crest_factor,
    evaluate,
    mtvv,
    running_rms,
    vdv,
    weighted_rms,
    weighting_magnitude,
)

FS = 1000.0


def _sine(amplitude: float, freq_hz: float, duration_s: float, fs: float = FS) -> np.ndarray:
    t = np.arange(round(duration_s * fs)) / fs
    return amplitude * np.sin(2 * np.pi * freq_hz * t)


@pytest.mark.parametrize(("freq_hz", "weighting"), [(1.0, "Wk"), (4.0, "Wk"), (8.0, "Wk"),
                                                    (16.0, "Wk"), (2.0, "Wd"), (10.0, "Wj")])
def test_sine_closed_forms(freq_hz: float, weighting: str) -> None:
    """Pure sine A sin(2 pi f t), integer periods after a 10 s settling discard:
    aw = A|W(f)|/sqrt(2) (Eq 3-1), VDV = A|W|(3T/8)^(1/4) (Eq 3-4), MTVV = aw (Eq 3-3, steady
    state), crest factor sqrt(2). rtol 0.2 % (digital-filter error at f <= 16 Hz, 1 kHz)."""
    amplitude = 1.7
    result = evaluate(_sine(amplitude, freq_hz, 40.0), FS, weighting, discard_s=10.0)
    gain = weighting_magnitude(weighting, [freq_hz])[0]
    assert result.duration_s == pytest.approx(30.0)
    assert result.aw_m_s2 == pytest.approx(amplitude * gain / math.sqrt(2), rel=2e-3)
    assert result.vdv_m_s175 == pytest.approx(amplitude * gain * (3 * 30.0 / 8) ** 0.25,
                                              rel=2e-3)
    assert result.mtvv_m_s2 == pytest.approx(result.aw_m_s2, rel=2e-3)
    assert result.crest_factor == pytest.approx(math.sqrt(2), rel=2e-3)
    # VDV / (aw T^1/4) of a sine = (3/8)^(1/4) sqrt(2) = 1.1067 (below ISO's 1.75 threshold)
    assert result.vdv_ratio == pytest.approx((3 / 8) ** 0.25 * math.sqrt(2), rel=2e-3)


def test_statistics_on_weighted_samples() -> None:
    """Eqs 3-1 and 3-4 as rectangle sums, checked on a hand-built sequence."""
    aw = np.array([1.0, -2.0, 3.0, 0.0])
    assert weighted_rms(aw) == pytest.approx(math.sqrt(14 / 4), rel=1e-15)
    assert vdv(aw, fs_hz=2.0) == pytest.approx((98 / 2.0) ** 0.25, rel=1e-15)
    assert crest_factor(aw) == pytest.approx(3.0 / math.sqrt(14 / 4), rel=1e-15)


def test_mtvv_of_a_burst() -> None:
    """A 1 s burst of constant 2 m/s^2 in 10 s of 0.1 m/s^2: the linear 1 s running rms peaks
    at exactly the burst level (Eq 3-2/3-3), while aw is the record rms."""
    aw = np.full(10_000, 0.1)
    aw[4000:5000] = 2.0
    assert mtvv(aw, FS) == pytest.approx(2.0, rel=1e-12)
    assert weighted_rms(aw) == pytest.approx(math.sqrt((9 * 0.01 + 4.0) / 10), rel=1e-12)
    # a window of tau = 2 s sees half burst, half background
    assert mtvv(aw, FS, tau_s=2.0) == pytest.approx(math.sqrt((4.0 + 0.01) / 2), rel=1e-12)


def test_running_rms_linear_length_and_exponential_step() -> None:
    """Linear: n - m + 1 full windows. Exponential (ISO 8041 form): a unit step of a_w^2 gives
    a_w(t0)^2 = 1 - exp(-t0/tau) (closed form of the first-order averager)."""
    ones = np.ones(3000)
    assert running_rms(ones, FS).shape == (2001,)
    rr = running_rms(ones, FS, running="exponential")
    t0 = np.arange(1, 3001) / FS
    np.testing.assert_allclose(rr**2, 1.0 - np.exp(-t0 / 1.0), rtol=1e-12)
    with pytest.raises(ParameterError, match=r"running='box' is unknown"):
        running_rms(ones, FS, running="box")  # type: ignore[arg-type]


def test_comfort_in_result() -> None:
    """aw = 0.55 m/s^2 lies in the 0.5-0.63 overlap of Table 3.1: both labels reported."""
    gain = weighting_magnitude("Wk", [5.0])[0]
    amplitude = 0.55 * math.sqrt(2) / gain
    result = evaluate(_sine(amplitude, 5.0, 30.0), FS, discard_s=10.0)
    assert result.aw_m_s2 == pytest.approx(0.55, rel=2e-3)
    assert result.comfort == "a little uncomfortable / fairly uncomfortable"
    assert set(result.summary()) == {"aw_m_s2", "mtvv_m_s2", "vdv_m_s175", "crest_factor",
                                     "comfort"}


def test_k_factor_scales_linearly() -> None:
    """Table 3.3 multiplying factor: every level scales by k, the crest factor does not."""
    x = _sine(1.0, 4.0, 20.0)
    base = evaluate(x, FS, discard_s=5.0)
    scaled = evaluate(x, FS, discard_s=5.0, k_factor=0.4)
    assert scaled.aw_m_s2 == pytest.approx(0.4 * base.aw_m_s2, rel=1e-12)
    assert scaled.vdv_m_s175 == pytest.approx(0.4 * base.vdv_m_s175, rel=1e-12)
    assert scaled.crest_factor == pytest.approx(base.crest_factor, rel=1e-12)


def test_bad_input_messages() -> None:
    x = _sine(1.0, 4.0, 5.0)
    with pytest.raises(ParameterError, match=r"accel_m_per_s2 contains a non-finite value "
                                             r"\(.*nan.* at flat index 3\)"):
        evaluate(np.r_[x[:3], np.nan, x[3:]], FS)
    with pytest.raises(ParameterError, match=r"accel_m_per_s2 is empty"):
        evaluate([], FS)
    with pytest.raises(ParameterError, match=r"has 500 samples \(0.5 s at 1000 Hz\); expected "
                                             r"at least 1000"):
        evaluate(x[:500], FS)
    with pytest.raises(ParameterError, match=r"expected at least 3000 \(discard_s=2 s"):
        evaluate(x[:2500], FS, discard_s=2.0)
    with pytest.raises(ParameterError, match=r"fs_hz=200.0 is too low for weighting Wk"):
        evaluate(x, 200.0)
    with pytest.raises(ParameterError, match=r"weighted acceleration is identically zero"):
        evaluate(np.zeros(2000), FS)
    with pytest.raises(ParameterError, match=r"weighting='W9' is unknown"):
        evaluate(x, FS, "W9")
    with pytest.raises(ParameterError, match=r"crest factor \(peak/rms\) is undefined"):
        crest_factor(np.zeros(4))
    with pytest.raises(ParameterError, match=r"too short for a running rms with tau_s=1.0"):
        mtvv(np.ones(10), FS)
