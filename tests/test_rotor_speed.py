"""Following the rotor speed (mreseat_control.rotor_speed, clipped-optimal's tracking).

References: phasors that turn at a known relative rate (the closed form of a line at
``(1 + e) w_i`` fitted at ``w_i``); the continuity of a re-phased fit (same value, same
phasor); the clipped-optimal law told the true frequencies (what tracking should reach);
the law without tracking (bit for bit where the rotor is nominal); the LQ gain's seat-state
part, which the floor model cannot change (the harmonics are not controllable).
"""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_control.clipped_optimal import ClippedOptimalController
from mreseat_control.harmonic_predictor import HarmonicPredictor
from mreseat_control.rotor_speed import RotorSpeedTracker
from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import BELL412_FREQS_HZ, bell412, make_excitation
from mreseat_plant.simulation import simulate
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.metrics import compute_metrics

DT = 1e-3
AMPLITUDES = np.array([0.29, 0.29, 0.1, 0.29, 0.1, 0.1, 0.1, 0.29])


def _turning(error: float, steps: int) -> np.ndarray:
    """``c_i(t) = A_i exp(j e w_i t)``: a floor at ``(1 + e)`` times the fitted speed."""
    omega = 2 * np.pi * np.asarray(BELL412_FREQS_HZ)
    t = np.arange(steps)[:, None] * DT
    return AMPLITUDES * np.exp(1j * error * omega * t)


def test_a_common_drift_of_the_lines_moves_the_scale_to_the_rotor_speed() -> None:
    """The fitted phasors of a floor at 0.97 x the nominal speed, as the fit at the
    tracker's present scale sees them: line i turns at (0.97 - scale) w_i."""
    tracker = RotorSpeedTracker(BELL412_FREQS_HZ, DT)
    omega = 2 * np.pi * np.asarray(BELL412_FREQS_HZ)
    phase = np.zeros(omega.size)
    switched = []
    for k in range(8000):
        phase += (0.97 - tracker.scale) * omega * DT
        if (index := tracker.update(AMPLITUDES * np.exp(1j * phase))) is not None:
            switched.append((k, index))
            tracker.rebase(AMPLITUDES * np.exp(1j * phase))
    assert len(switched) == 1, switched
    assert switched[0][0] >= 2999  # not before the fit has converged (3 memory_s)
    assert tracker.scale == pytest.approx(0.97)
    assert tracker.estimate == pytest.approx(0.0, abs=1e-9)  # no drift left


def test_lines_that_disagree_or_a_speed_out_of_range_do_not_move_it() -> None:
    rng = np.random.default_rng(3)
    tracker = RotorSpeedTracker(BELL412_FREQS_HZ, DT)
    errors = rng.uniform(-0.03, 0.03, len(BELL412_FREQS_HZ))  # each line its own drift
    omega = 2 * np.pi * np.asarray(BELL412_FREQS_HZ)
    for k in range(10000):
        assert tracker.update(AMPLITUDES * np.exp(1j * errors * omega * k * DT)) is None
    beyond = RotorSpeedTracker(BELL412_FREQS_HZ, DT)  # a 10 % drift: beyond 0.94..1.06
    assert all(beyond.update(c) is None for c in _turning(0.10, 8000))
    assert beyond.scale == 1.0


def test_a_retuned_fit_keeps_its_value_and_then_fits_the_new_line() -> None:
    pred = HarmonicPredictor((10.0,), DT, 20)
    t = np.arange(7000) * DT
    a = 0.3 * np.cos(2 * np.pi * 9.7 * t + 0.2)  # the line is at 9.7 Hz, fitted at 10
    for k in range(2000):
        pred.update(float(t[k]), float(a[k]))
    before = (pred.harmonic_phasors().copy(), pred.predict()[0])
    pred.retune((9.7,), float(t[1999]))
    np.testing.assert_allclose(pred.harmonic_phasors(), before[0], rtol=1e-12)
    assert abs(pred.predict()[0] - before[1]) < 0.3 * 2 * np.pi * 0.3 * DT + 1e-12
    for k in range(2000, 7000):  # 5 memory_s: the old fit's error decays to e^-5
        pred.update(float(t[k]), float(a[k]))
    np.testing.assert_allclose(pred.predict(), 0.3 * np.cos(
        2 * np.pi * 9.7 * (t[-1] + DT * np.arange(1, 21)) + 0.2), atol=3e-3)
    with pytest.raises(ParameterError, match=r"freqs_hz=\[9.7, 1.0\]"):
        pred.retune((9.7, 1.0), 0.0)


def test_only_the_feedforward_moves_with_the_rotor_speed() -> None:
    law = ClippedOptimalController()
    law.prewarm_gains()
    assert law.tracker is not None
    nominal = law._gains[law.tracker.nominal_index]
    n = law.seat.n_state
    for index in (0, law.tracker.scales.size - 1):
        gain = law._gains[index]
        np.testing.assert_allclose(gain[:n], nominal[:n], rtol=1e-8, atol=1e-12)
        assert np.max(np.abs(gain[n:] - nominal[n:])) > 1e-3 * np.max(np.abs(nominal[n:]))


def test_tracking_recovers_what_the_true_frequencies_give_and_changes_nothing_else() -> None:
    config = SimulationConfig()

    def aw(ex: object, law: ClippedOptimalController) -> float:
        return compute_metrics(simulate(ex, law, config, progress=False)).head_aw_m_s2  # type: ignore[arg-type]

    slow = bell412(10.0, 1000.0, rotor_speed_scale=0.97)
    passive_aw = compute_metrics(simulate(slow, ClippedOptimalController(force_weight=1e9),
                                          config, progress=False)).head_aw_m_s2
    fixed = aw(slow, ClippedOptimalController(track_rotor_speed=False))
    told = aw(slow, ClippedOptimalController(
        track_rotor_speed=False, harmonics_hz=tuple(0.97 * f for f in BELL412_FREQS_HZ)))
    tracking = ClippedOptimalController()
    tracked = aw(slow, tracking)
    assert tracking.tracker is not None
    assert tracking.tracker.scale == pytest.approx(0.97)
    gain, possible = fixed - tracked, fixed - told
    assert possible > 0.05 * passive_aw  # the mismatch costs (about 10 points)
    assert gain > 0.6 * possible, (fixed, tracked, told)
    tracking.reset()
    assert tracking.tracker.scale == 1.0
    assert tracking.predictor is not None
    np.testing.assert_array_equal(tracking.predictor.freqs_hz, BELL412_FREQS_HZ)
    for name, seed in (("bell412-noise", 4), ("noise", 3)):
        ex = make_excitation(name, 6.0, 1000.0, seed)
        on = simulate(ex, ClippedOptimalController(), config, progress=False)
        off = simulate(ex, ClippedOptimalController(track_rotor_speed=False), config,
                       progress=False)
        np.testing.assert_array_equal(on.command_current_a, off.command_current_a)
    with pytest.raises(ParameterError, match="track_rotor_speed='yes'"):
        ClippedOptimalController(track_rotor_speed="yes")  # type: ignore[arg-type]
