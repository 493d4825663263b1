"""Excitations against their closed forms (thesis Table 5.1, Eqs 5-15..5-17, 5-52)."""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_core.errors import ParameterError
from mreseat_plant.excitation import (
    BELL412_AMPLITUDES_G,
    BELL412_FREQS_HZ,
    STANDARD_GRAVITY_M_PER_S2,
    bell412,
    bump,
    make_excitation,
    noise,
    sweep,
)


def test_bell412_harmonics_and_analytic_integrals() -> None:
    exc = bell412(10.0, 1000.0)
    t = exc.time_s
    # Table 5.1 amplitudes via the DFT: 10 s holds an integer number of 5.4 Hz periods.
    spectrum = np.fft.rfft(exc.accel_m_per_s2) * 2 / exc.n_samples
    freqs = np.fft.rfftfreq(exc.n_samples, exc.dt_s)
    for f, amp_g in zip(BELL412_FREQS_HZ, BELL412_AMPLITUDES_G, strict=True):
        i = int(np.argmin(np.abs(freqs - f)))
        assert abs(spectrum[i]) == pytest.approx(amp_g * STANDARD_GRAVITY_M_PER_S2, rel=1e-9)
    # Eqs 5-16/5-17 at one instant, term by term.
    k = 1234
    w = 2 * np.pi * np.asarray(BELL412_FREQS_HZ)
    a = np.asarray(BELL412_AMPLITUDES_G) * STANDARD_GRAVITY_M_PER_S2
    assert exc.displacement_m[k] == pytest.approx(float(np.sum(-a * np.sin(w * t[k]) / w**2)),
                                                  rel=1e-12)
    assert exc.velocity_m_per_s[k] == pytest.approx(float(np.sum(-a * np.cos(w * t[k]) / w)),
                                                    rel=1e-12)
    # derivatives are consistent: central differences, error ~ (w h)^2 / 6 at 43 Hz
    dx = np.gradient(exc.displacement_m, exc.dt_s)[1:-1]
    np.testing.assert_allclose(dx, exc.velocity_m_per_s[1:-1], rtol=0,
                               atol=2e-3 * np.abs(exc.velocity_m_per_s).max())


def test_noise_is_seeded_band_limited_and_0223_rms() -> None:
    a = noise(10.0, 1000.0, seed=11)
    b = noise(10.0, 1000.0, seed=11)
    c = noise(10.0, 1000.0, seed=12)
    np.testing.assert_array_equal(a.accel_m_per_s2, b.accel_m_per_s2)
    assert not np.array_equal(a.accel_m_per_s2, c.accel_m_per_s2)
    # section 5.6.2: 0.223 m/s^2 rms
    assert np.sqrt(np.mean(a.accel_m_per_s2**2)) == pytest.approx(0.223, rel=1e-12)
    spectrum = np.abs(np.fft.rfft(a.accel_m_per_s2))
    freqs = np.fft.rfftfreq(a.n_samples, a.dt_s)
    outside = (freqs < 0.5) | (freqs > 80.0)
    assert spectrum[outside].max() < 1e-9 * spectrum.max()
    # exact integrals of the same Fourier series: no drift, consistent derivatives
    assert abs(a.displacement_m.mean()) < 1e-3 * np.abs(a.displacement_m).max()
    # V = A / (j w), X = -A / w^2 bin by bin (the 10 s record is the whole block)
    w = 2 * np.pi * freqs[~outside]
    acc_f = np.fft.rfft(a.accel_m_per_s2)[~outside]
    np.testing.assert_allclose(np.fft.rfft(a.velocity_m_per_s)[~outside] * 1j * w, acc_f,
                               rtol=1e-9, atol=1e-9 * np.abs(acc_f).max())
    np.testing.assert_allclose(-np.fft.rfft(a.displacement_m)[~outside] * w**2, acc_f,
                               rtol=1e-9, atol=1e-9 * np.abs(acc_f).max())


def test_short_noise_is_a_prefix_of_the_block() -> None:
    """Up to the rms scale, the 0.1 s training window is the start of the 8 s block."""
    short = noise(0.1, 1000.0, seed=3)
    long = noise(5.0, 1000.0, seed=3)
    ratio = short.accel_m_per_s2 / long.accel_m_per_s2[:100]
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-9)


def test_bump_eq_5_52_literal_reading() -> None:
    exc = bump(2.0, 1000.0)
    t = exc.time_s
    # x0 = h0 (1 - cos(2 pi w0 t)) / 2 on 6/w0 <= t <= 8/w0 (0.6..0.8 s), h0 = 0.01 m
    assert np.all(exc.displacement_m[(t < 0.6) | (t > 0.8)] == 0.0)
    assert exc.displacement_m[650] == pytest.approx(0.01, rel=1e-12)  # cos(13 pi) = -1
    assert exc.displacement_m[750] == pytest.approx(0.01, rel=1e-12)
    assert exc.displacement_m[700] == pytest.approx(0.0, abs=1e-15)
    assert exc.displacement_m[600] == pytest.approx(0.0, abs=1e-15)
    assert exc.velocity_m_per_s[625] == pytest.approx(0.01 * np.pi * 10.0, rel=1e-9)
    assert exc.accel_m_per_s2.max() == pytest.approx(2 * 0.01 * (np.pi * 10) ** 2, rel=1e-9)
    # continuous displacement and velocity at both edges
    # steps never exceed v_max dt = h0 pi w0 dt (no jump at the window edges)
    assert np.abs(np.diff(exc.displacement_m)).max() <= 0.01 * np.pi * 10.0 * 1e-3 * 1.0001
    dx = np.gradient(exc.displacement_m, exc.dt_s)
    inside = (exc.time_s > 0.602) & (exc.time_s < 0.798)  # central differences off the kinks
    np.testing.assert_allclose(dx[inside], exc.velocity_m_per_s[inside], atol=2e-3)


def test_sweep_frequency_and_drift() -> None:
    exc = sweep(20.0, 1000.0, f_start_hz=2.0, f_stop_hz=30.0)
    a = exc.accel_m_per_s2
    assert np.abs(a).max() == pytest.approx(0.05 * STANDARD_GRAVITY_M_PER_S2, rel=1e-3)
    zero_crossings = np.flatnonzero(np.diff(np.signbit(a)))
    # instantaneous frequency f1 r^(t/T): ~2 Hz near the start, ~30 Hz near the end
    early = np.diff(zero_crossings[(zero_crossings > 1000) & (zero_crossings < 2000)])
    late = np.diff(zero_crossings[zero_crossings > 18500])
    assert 1000.0 / (2 * early.mean()) == pytest.approx(2.0 * 15.0 ** (1.5 / 20.0), rel=0.05)
    assert 1000.0 / (2 * late.mean()) == pytest.approx(30.0 * 15.0 ** (-0.6 / 20.0), rel=0.05)
    assert abs(exc.displacement_m[-1]) < 1e-2 * np.abs(exc.displacement_m).max()


def test_make_excitation_names_and_errors() -> None:
    for name in ("bell412", "noise", "bell412-noise", "bump", "sweep"):
        exc = make_excitation(name, 1.0, 1000.0, seed=0)
        assert exc.n_samples == 1000
    combo = make_excitation("bell412-noise", 1.0, 1000.0, seed=0)
    parts = make_excitation("bell412", 1.0, 1000.0).accel_m_per_s2 + make_excitation(
        "noise", 1.0, 1000.0, seed=0).accel_m_per_s2
    np.testing.assert_allclose(combo.accel_m_per_s2, parts, rtol=1e-15)
    with pytest.raises(ParameterError, match="excitation='pothole' is unknown"):
        make_excitation("pothole")
    with pytest.raises(ParameterError, match=r"duration_s=-1\.0"):
        make_excitation("bell412", -1.0)
    with pytest.raises(ParameterError, match=r"f_stop_hz=600\.0"):
        sweep(1.0, 1000.0, f_stop_hz=600.0)


def test_floor_sample_accepts_finite_numbers_and_names_a_bad_value() -> None:
    """The validation (its fast path for plain floats included) accepts any finite real
    number, ints and numpy floats too, and rejects non-finite or non-numeric values."""
    import math

    import numpy as np
    import pytest

    from mreseat_core.errors import ParameterError
    from mreseat_plant.excitation.profiles import FloorSample

    for good in ((0.0, 1e-3, -2.0, 9.81), (1, 0, 0, 0), (np.float64(0.5), 0.0, 0.0, 0.0)):
        sample = FloorSample(*good)
        assert sample.time_s == good[0]
    for field, bad in (("time_s", math.inf), ("displacement_m", math.nan),
                       ("velocity_m_per_s", -math.inf), ("accel_m_per_s2", "1.0"),
                       ("accel_m_per_s2", None), ("displacement_m", np.float64("nan"))):
        values = {"time_s": 0.0, "displacement_m": 0.0, "velocity_m_per_s": 0.0,
                  "accel_m_per_s2": 0.0, field: bad}
        with pytest.raises(ParameterError, match=rf"FloorSample\.{field}=.* is not a finite"):
            FloorSample(**values)
