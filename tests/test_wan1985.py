"""The combined ISO 2631-1:1985 + 2631-3:1985 curve of Wan & Schimmels (thesis Figure 3.2 text)."""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_core.errors import ParameterError
from mreseat_iso2631.wan1985 import (
    REFERENCE_ACCEL_M_S2,
    WAN1985,
    boundary_accel_m_s2,
    weighting_factor,
)
from mreseat_iso2631.weighting import available_weightings, weighting_magnitude

# ISO 2631-1:1985 Table 1, fatigue-decreased proficiency boundary, z-axis, 8 h exposure [m/s^2]
# (the standard's rounded R10 values of the straight-line boundary).
FDP_8H_Z = {
    1.0: 0.63, 1.25: 0.56, 1.6: 0.50, 2.0: 0.45, 2.5: 0.40, 3.15: 0.355, 4.0: 0.315,
    5.0: 0.315, 6.3: 0.315, 8.0: 0.315, 10.0: 0.40, 12.5: 0.50, 16.0: 0.63, 20.0: 0.80,
    25.0: 1.0, 31.5: 1.25, 40.0: 1.6, 50.0: 2.0, 63.0: 2.5, 80.0: 3.15,
}


def test_fdp_part_matches_iso_2631_1_1985_table() -> None:
    """1-80 Hz is the inverted 8 h FDP boundary; the standard's table is rounded to R10 (2 %)."""
    freq = np.array(list(FDP_8H_Z))
    np.testing.assert_allclose(boundary_accel_m_s2(freq), list(FDP_8H_Z.values()), rtol=0.02)


def test_severe_discomfort_part_follows_thesis_text() -> None:
    """Thesis 3.2.1: 0.25 m/s^2 from 0.1 to 0.315 Hz, rising to 0.80 m/s^2 at 0.63 Hz."""
    plateau = boundary_accel_m_s2([0.1, 0.125, 0.16, 0.2, 0.25, 0.315])
    np.testing.assert_allclose(plateau, 0.25, rtol=1e-12)
    np.testing.assert_allclose(boundary_accel_m_s2([0.63]), [0.80], rtol=1e-12)
    # Log-log straight line: at the geometric mid-point the level is the geometric mean.
    mid = np.sqrt(0.315 * 0.63)
    np.testing.assert_allclose(boundary_accel_m_s2([mid]), [np.sqrt(0.25 * 0.80)], rtol=1e-12)


def test_weighting_is_inverted_boundary_with_unit_factor_at_4_to_8_hz() -> None:
    """w = 0.315 / a: 1 at 4-8 Hz, 0.5 at 1 Hz, 0.1 at 80 Hz (the ISO 2631-1:1985 factors)."""
    np.testing.assert_allclose(weighting_factor([4.0, 6.3, 8.0]), 1.0, rtol=1e-12)
    np.testing.assert_allclose(weighting_factor([1.0, 80.0]), [0.5, 0.1], rtol=1e-12)
    np.testing.assert_allclose(weighting_factor([0.2]), [REFERENCE_ACCEL_M_S2 / 0.25], rtol=1e-12)


@pytest.mark.parametrize("joint_hz", [0.315, 0.63, 1.0, 4.0, 8.0])
def test_curve_is_continuous_at_its_joints(joint_hz: float) -> None:
    below, above = boundary_accel_m_s2([joint_hz * (1 - 1e-9), joint_hz * (1 + 1e-9)])
    assert below == pytest.approx(above, rel=1e-6)


def test_shape_rises_then_falls_between_0_315_and_1_hz() -> None:
    rise = boundary_accel_m_s2(np.linspace(0.316, 0.63, 20))
    bridge = boundary_accel_m_s2(np.linspace(0.631, 0.999, 20))
    assert np.all(np.diff(rise) > 0)
    assert np.all(np.diff(bridge) < 0)


def test_registered_with_weighting_magnitude() -> None:
    freq = np.array([0.1, 0.5, 1.0, 5.0, 50.0])
    assert WAN1985 in available_weightings()
    np.testing.assert_array_equal(weighting_magnitude(WAN1985, freq), weighting_factor(freq))


@pytest.mark.parametrize("bad", [0.05, 100.0, float("nan")])
def test_out_of_range_frequency_is_rejected(bad: float) -> None:
    with pytest.raises(ParameterError, match=r"freq_hz contains .*0\.1 <= freq_hz <= 80\.0 Hz"):
        weighting_factor([1.0, bad])


def test_empty_frequency_array_is_rejected() -> None:
    with pytest.raises(ParameterError, match="freq_hz is empty"):
        weighting_factor([])
