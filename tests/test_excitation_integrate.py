"""Drift-free integration of sampled floor accelerations against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_core.errors import ParameterError
from mreseat_plant.excitation import from_acceleration, integrate_acceleration


@pytest.mark.parametrize("freq_hz", [5.0, 5.37, 12.3])
def test_sine_integrates_to_its_analytic_integrals(freq_hz: float) -> None:
    """a = A sin(w t) -> v = -A cos(w t)/w, x = -A sin(w t)/w^2 (thesis Eqs 5-15..5-17).

    Non-integer numbers of periods included; the error is largest in the first/last period
    (docs/simulation.md), so the interior and the whole record are checked separately.
    """
    fs, amp = 1000.0, 0.3
    t = np.arange(10000) / fs
    w = 2 * np.pi * freq_hz
    _, v, x = integrate_acceleration(amp * np.sin(w * t), fs)
    v_ref, x_ref = -amp * np.cos(w * t) / w, -amp * np.sin(w * t) / w**2
    inner = slice(1000, 9000)
    assert np.abs(v - v_ref)[inner].max() < 2e-3 * amp / w
    assert np.abs(x - x_ref)[inner].max() < 5e-3 * amp / w**2
    assert np.abs(v - v_ref).max() < 2e-2 * amp / w
    assert np.abs(x - x_ref).max() < 5e-2 * amp / w**2


def test_biased_noisy_record_does_not_drift() -> None:
    """A 0.01 m/s^2 bias alone would give 0.5 m after 10 s by plain double integration."""
    rng = np.random.default_rng(5)
    fs = 1000.0
    a = 0.2 * rng.standard_normal(10000) + 0.01
    plain = np.cumsum(np.cumsum(a)) / fs**2
    assert abs(plain[-1]) > 0.1
    _, v, x = integrate_acceleration(a, fs)
    # bounded (the first/last 1/highpass_hz carry the largest residual, a few mm)
    assert np.abs(x).max() < 1e-2
    assert np.abs(x[2000:-2000]).max() < 3e-3
    assert abs(v[-1]) < 5e-3
    # x' = v away from the edges, up to the central-difference error of content near 500 Hz
    np.testing.assert_allclose(np.gradient(x, 1 / fs)[2000:-2000], v[2000:-2000], atol=3e-4)


def test_from_acceleration_keeps_the_record() -> None:
    a = np.sin(np.arange(2000) / 1000.0 * 2 * np.pi * 8.0)
    exc = from_acceleration(a, 1000.0, name="rig")
    np.testing.assert_array_equal(exc.accel_m_per_s2, a)
    assert exc.name == "rig"
    assert exc.n_samples == 2000


def test_integrate_bad_inputs() -> None:
    with pytest.raises(ParameterError, match="non-finite"):
        integrate_acceleration([0.0, np.nan] * 10, 1000.0)
    with pytest.raises(ParameterError, match="at least 16"):
        integrate_acceleration([0.0] * 5, 1000.0)
    with pytest.raises(ParameterError, match=r"highpass_hz=600\.0"):
        integrate_acceleration(np.zeros(100), 1000.0, highpass_hz=600.0)
    with pytest.raises(ParameterError, match="fs_hz=0"):
        integrate_acceleration(np.zeros(100), 0.0)
