"""The rotor speed by harmonic summation (mreseat_control.rotor_comb).

References: closed-form floors (the Table 5.1 lines at a known speed, white noise of a
known power); the demodulator's closed form for a tone (``A^2/4`` at its frequency); the
evaluation's noise floors, on which it must never move.
"""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_control.clipped_optimal import ClippedOptimalController
from mreseat_control.rotor_comb import RotorCombTracker
from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import (
    BELL412_AMPLITUDES_G,
    BELL412_FREQS_HZ,
    bell412,
    make_excitation,
)

DT = 1e-3
G = 9.81


def _lines(scale: float, seconds: float, phase_seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(phase_seed)
    t = np.arange(round(seconds / DT)) * DT
    phases = rng.uniform(0.0, 2 * np.pi, len(BELL412_FREQS_HZ))
    return sum(a * G * np.cos(2 * np.pi * scale * f * t + p)  # type: ignore[no-any-return]
               for a, f, p in zip(BELL412_AMPLITUDES_G, BELL412_FREQS_HZ, phases, strict=True))


def _moves(tracker: RotorCombTracker, floor: np.ndarray) -> list[tuple[int, float]]:
    moves = []
    for k, a in enumerate(floor):
        if (index := tracker.update(float(a))) is not None:
            moves.append((k, float(tracker.scales[index])))
    return moves


@pytest.mark.parametrize("scale", [0.95, 0.97, 1.03, 1.05])
def test_the_lines_at_another_speed_move_it_there_once_after_its_window(scale: float) -> None:
    tracker = RotorCombTracker(BELL412_FREQS_HZ, DT)
    moves = _moves(tracker, _lines(scale, 5.0))
    assert len(moves) == 1, moves
    step, found = moves[0]
    assert found == pytest.approx(scale)
    assert 999 <= step <= 1100  # not before two windows (1 s), then at once
    assert tracker.best_index == tracker.index


def test_a_tone_gives_its_closed_form_power_and_the_comb_peaks_at_its_speed() -> None:
    tracker = RotorCombTracker(BELL412_FREQS_HZ, DT)
    t = np.arange(4000) * DT
    amplitude = 0.3
    for a in amplitude * np.cos(2 * np.pi * 0.97 * 21.6 * t + 0.4):
        tracker.update(float(a))
    energy = tracker.comb_power()
    at = int(np.argmin(np.abs(tracker.scales - 0.97)))
    assert int(np.argmax(energy)) == at
    # 2 |X|^2 -> A^2/2 (the tone's power), the other lines' bins add almost nothing
    assert energy[at] == pytest.approx(amplitude**2 / 2, rel=0.02)


def test_white_noise_and_the_evaluation_noise_floors_never_move_it() -> None:
    rng = np.random.default_rng(5)
    tracker = RotorCombTracker(BELL412_FREQS_HZ, DT)
    assert _moves(tracker, rng.normal(0.0, 0.5, 20000)) == []
    assert tracker.explained < 0.5 * tracker.explained_min
    for seed in (0, 3, 100):
        tracker.reset()
        assert _moves(tracker, make_excitation("noise", 10.0, 1000.0, seed).accel_m_per_s2) == []
        tracker.reset()
        floor = make_excitation("bell412-noise", 10.0, 1000.0, seed).accel_m_per_s2
        assert _moves(tracker, floor) == []  # the nominal speed: stays
        assert tracker.explained > 0.8  # the lines are there


def test_a_shock_sample_does_not_enter_the_window() -> None:
    floor = _lines(0.97, 2.0)
    clean, shocked = RotorCombTracker(BELL412_FREQS_HZ, DT), RotorCombTracker(BELL412_FREQS_HZ, DT)
    for k, a in enumerate(floor):
        clean.update(float(a), learn=k % 100 != 50)
        shocked.update(float(a) + (500.0 if k % 100 == 50 else 0.0), learn=k % 100 != 50)
    np.testing.assert_array_equal(clean.comb_power(), shocked.comb_power())
    broken = RotorCombTracker(BELL412_FREQS_HZ, DT)  # NaN samples: skipped, not poisoning
    for k, a in enumerate(floor):
        broken.update(float("nan") if k % 100 == 50 else float(a))
    np.testing.assert_array_equal(clean.comb_power(), broken.comb_power())
    assert broken.scale == pytest.approx(0.97)


def test_clipped_optimal_follows_a_slow_rotor_within_its_first_seconds() -> None:
    law = ClippedOptimalController()
    assert isinstance(law.tracker, RotorCombTracker)
    ex = bell412(3.0, 1000.0, rotor_speed_scale=0.97)
    from mreseat_plant.simulation import simulate
    from mreseat_plant.simulation.config import SimulationConfig

    simulate(ex, law, SimulationConfig(), progress=False)
    assert law.tracker.scale == pytest.approx(0.97)
    assert law.predictor is not None
    np.testing.assert_allclose(law.predictor.freqs_hz, 0.97 * np.asarray(BELL412_FREQS_HZ))
    law.reset()
    assert law.tracker.scale == 1.0


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"explained_min": 1.5}, "explained_min=1.5 is out of range"),
    ({"advantage_min": 0.9}, "advantage_min=0.9 is out of range"),
    ({"scale_range": (1.01, 1.06)}, "scale_range=(1.01, 1.06) is out of range"),
    ({"window_s": 0.0}, "window_s"),
])
def test_bad_settings_are_refused_by_name(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ParameterError, match=message.replace("(", r"\(").replace(")", r"\)")):
        RotorCombTracker(BELL412_FREQS_HZ, DT, **kwargs)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="rotor_estimator='fft'"):
        ClippedOptimalController(rotor_estimator="fft")


def test_one_tone_sweeping_past_the_lines_is_no_rotor_speed() -> None:
    """A 1-40 Hz sweep (the evaluation's) passes every N/rev frequency at every scale: one
    line at a time carries the comb's power, so it never moves."""
    tracker = RotorCombTracker(BELL412_FREQS_HZ, DT)
    assert _moves(tracker, make_excitation("sweep", 20.0, 1000.0, 0).accel_m_per_s2) == []
    loose = RotorCombTracker(BELL412_FREQS_HZ, DT, lines_min=1.0)  # the rule's reason
    assert _moves(loose, make_excitation("sweep", 20.0, 1000.0, 0).accel_m_per_s2) != []
