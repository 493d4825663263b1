"""Plant-free tests of the baseline controllers' logic (scheduled, stiffness switching)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_control.dominant_frequency import (
    DominantFrequencyEstimator,
    EstimatorParameters,
    SpectralTables,
)
from mreseat_control.scheduled import ScheduledController
from mreseat_control.stiffness_switching import StiffnessSwitchingController
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Measurement


def meas(t: float = 0.0, *, floor: float = 0.0, vr: float = 0.0, defl: float = 0.0,
         head: float = 0.0) -> Measurement:
    return Measurement(time_s=t, head_accel_m_per_s2=head, seat_accel_m_per_s2=0.0,
                       floor_accel_m_per_s2=floor, seat_velocity_m_per_s=0.0,
                       floor_velocity_m_per_s=0.0, relative_velocity_m_per_s=vr,
                       mre_deflection_m=defl, coil_current_a=0.0)


class StepMap:
    """Best-current map stand-in: 2 A below 8 Hz, 0.5 A above."""

    def current_a(self, freq_hz: float) -> float:
        return 2.0 if freq_hz < 8.0 else 0.5


@pytest.mark.parametrize("freq_hz", [3.7, 5.4, 12.25])
def test_estimator_finds_a_sine(freq_hz: float) -> None:
    est = DominantFrequencyEstimator(EstimatorParameters(weighting=None))
    dt = 1e-3
    rng = np.random.default_rng(0)
    for i in range(1500):
        f = est.update(math.sin(2 * math.pi * freq_hz * i * dt) + 0.05 * rng.normal(), dt)
    # Parabolic interpolation of a Hann-windowed 1 s FFT: well inside one 1 Hz bin.
    assert f == pytest.approx(freq_hz, abs=0.15)


def test_estimator_is_causal_and_weighting_changes_dominance() -> None:
    dt = 1e-3
    t = np.arange(3000) * dt
    # Equal-amplitude 5.4 Hz and 43.2 Hz (Table 5.1 1/rev and 8/rev). Unweighted the peaks
    # tie; Wk (about 1.0 at 5.4 Hz, about 0.23 at 43.2 Hz) makes 5.4 Hz dominant.
    x = np.sin(2 * np.pi * 5.4 * t) + np.sin(2 * np.pi * 43.2 * t)
    est = DominantFrequencyEstimator(EstimatorParameters(weighting="Wk"))
    values = [est.update(v, dt) for v in x]
    assert values[100] is None  # less than min_window_s of history: no estimate yet
    assert values[-1] == pytest.approx(5.4, abs=0.15)
    # Causality: the estimate at sample k does not change when later samples change.
    y = x.copy()
    y[2000:] = np.sin(2 * np.pi * 17.0 * t[2000:])
    est2 = DominantFrequencyEstimator(EstimatorParameters(weighting="Wk"))
    values2 = [est2.update(v, dt) for v in y]
    assert values2[:2000] == values[:2000]


def test_prewarm_fills_the_shared_tables_and_changes_no_result() -> None:
    """prewarm() builds a throw-away estimator on the same tables: afterwards every history
    length the window fill analyses is ready, and the estimates and state are those of an
    estimator that was never prewarmed."""
    dt = 1e-3
    rng = np.random.default_rng(4)
    x = (np.sin(2 * np.pi * 6.0 * np.arange(2500) * dt) + 0.1 * rng.normal(size=2500)).tolist()
    tables = SpectralTables(EstimatorParameters())
    warm = DominantFrequencyEstimator(tables=tables)
    warm.prewarm(dt)
    lengths = set(tables._tables)
    assert {(n, dt) for n in range(250, 1001, 50)} <= lengths  # 0.25 s .. 1 s, every 50 ms
    assert warm.freq_hz is None
    cold = DominantFrequencyEstimator()
    assert [warm.update(v, dt) for v in x] == [cold.update(v, dt) for v in x]
    assert set(tables._tables) == lengths  # nothing new was needed in the loop
    with pytest.raises(ParameterError, match="tables were made for"):
        DominantFrequencyEstimator(EstimatorParameters(weighting=None), tables=tables)


def test_estimator_after_a_step_change_equals_a_fresh_one() -> None:
    """The spectral tables depend on the step: after a run at 1 ms, a run at 2 ms gives what a
    new estimator gives at 2 ms (history lengths 250..500 occur at both steps)."""
    t = np.arange(3000)
    used = DominantFrequencyEstimator(EstimatorParameters(weighting=None))
    for v in np.sin(2 * np.pi * 5.0 * t * 1e-3).tolist():
        used.update(v, 1e-3)
    used.reset()
    fresh = DominantFrequencyEstimator(EstimatorParameters(weighting=None))
    x = np.sin(2 * np.pi * 7.0 * t * 2e-3).tolist()
    got = [used.update(v, 2e-3) for v in x]
    assert got == [fresh.update(v, 2e-3) for v in x]
    assert got[400] == pytest.approx(7.0, abs=0.3)


def test_scheduled_follows_frequency_change() -> None:
    ctrl = ScheduledController(StepMap(), EstimatorParameters(weighting=None))
    ctrl.reset()
    dt = 1e-3
    out = []
    for i in range(4000):
        f = 5.0 if i < 2000 else 15.0
        out.append(ctrl.step(meas(i * dt, floor=math.sin(2 * math.pi * f * i * dt)), dt))
    assert out[10] == 0.0  # fallback before the first estimate
    assert out[1999] == 2.0
    assert out[-1] == 0.5


def test_stiffness_switching_rule_hand_checked() -> None:
    dt = 1e-3
    ctrl = StiffnessSwitchingController(mode="away-high", signal="mre", high_current_a=2.0)
    ctrl.reset()
    assert ctrl.step(meas(defl=1e-3), dt) == 0.0  # first sample: no rate yet
    assert ctrl.step(meas(defl=2e-3), dt) == 2.0  # x > 0 growing: away, high stiffness
    assert ctrl.step(meas(defl=1.5e-3), dt) == 0.0  # x > 0 shrinking: returning, low
    assert ctrl.step(meas(defl=-1e-3), dt) == 2.0  # x < 0 and moving down: away
    inverse = StiffnessSwitchingController(mode="away-low", signal="mre", high_current_a=2.0)
    inverse.step(meas(defl=1e-3), dt)
    assert inverse.step(meas(defl=2e-3), dt) == 0.0
    seat = StiffnessSwitchingController(mode="away-high", signal="seat", high_current_a=2.0)
    assert seat.step(meas(vr=0.1), dt) == 2.0  # integrated x_rel > 0 and v_r > 0
    assert seat.step(meas(vr=-0.01), dt) == 0.0  # x_rel still > 0, v_r < 0


def test_bad_options_rejected() -> None:
    with pytest.raises(ParameterError, match="mode='sideways' is unknown"):
        StiffnessSwitchingController(mode="sideways")
    with pytest.raises(ParameterError, match=r"max_freq_hz=1\.0 is out of range"):
        EstimatorParameters(min_freq_hz=2.0, max_freq_hz=1.0)
