"""The shock guard (mreseat_control.shock_guard): 0 A while the floor carries a shock.

References: the detector's rule in closed form (the running mean square of a known
sequence, the threshold crest * rms, the hold in samples); the bump of Eq. 5-52, whose onset
and end are known in closed form; the inner law alone (on a floor without shocks the guard
must change nothing, bit for bit); passive 0 A on the same bumps (the guarded law must not be
worse); a harmonic predictor that never saw the shock's samples.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_control.harmonic_predictor import HarmonicPredictor
from mreseat_control.registry import controller_names, make_controller
from mreseat_control.shock_guard import DEFAULT_HOLD_S, ShockDetector, ShockGuardController
from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import BELL412_FREQS_HZ, bump, make_excitation
from mreseat_plant.simulation import simulate
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.metrics import compute_metrics


def test_detector_follows_its_rule_in_closed_form() -> None:
    det = ShockDetector(crest_factor=9.0, hold_s=0.005, rms_time_constant_s=1.0,
                        initial_rms_m_per_s2=0.5, dt_s=1e-3)
    alpha = 1e-3
    for _ in range(100):
        assert not det.update(0.0)
    expected = 0.25 * (1.0 - alpha) ** 100
    assert det.mean_square == pytest.approx(expected, rel=1e-12)
    threshold = 9.0 * math.sqrt(expected)
    assert det.threshold_m_per_s2 == pytest.approx(threshold, rel=1e-12)
    assert not det.update(0.999 * threshold)  # just below: vibration, learnt
    frozen = det.mean_square
    assert frozen == pytest.approx(expected + alpha * ((0.999 * threshold) ** 2 - expected))
    assert det.update(1.001 * frozen**0.5 * 9.0)  # just beyond: a shock
    assert det.shocks == 1
    for _ in range(4):  # four quiet samples: still within the 5-sample hold
        assert det.update(0.0)
    assert det.mean_square == frozen  # frozen during the shock
    assert det.update(-2.0 * threshold)  # extends the same shock
    assert det.shocks == 1
    quiet = [det.update(0.0) for _ in range(5)]
    assert quiet == [True, True, True, True, False]  # released at the 5th quiet sample
    assert det.shock_steps == 1 + 4 + 1 + 4
    assert det.mean_square == pytest.approx(frozen * (1.0 - alpha))  # learning again
    assert det.update(float("nan"))
    assert det.shocks == 2
    det.reset()
    assert (det.shocks, det.shock_steps, det.in_shock) == (0, 0, False)
    assert det.mean_square == 0.25


def test_the_guard_commands_0_a_from_the_bump_onset_to_its_end_plus_the_hold() -> None:
    """The inner law is passive 2 A, so every 0 A is the guard's; Eq. 5-52 with w0 = 10: the
    bump's acceleration jumps to h0/2 (2 pi w0)^2 at t = 6/w0 = 0.6 s and its last sample
    beyond the threshold is its end, 8/w0 = 0.8 s."""
    ex = bump(2.0, 1000.0)
    guard = make_controller("shock-guard", inner="passive", inner_options={"current_a": 2.0})
    result = simulate(ex, guard, SimulationConfig(), progress=False)
    command = result.command_current_a
    zero = np.flatnonzero(command == 0.0)
    t = ex.time_s
    assert t[zero[0]] == pytest.approx(0.6)
    assert t[zero[-1]] == pytest.approx(0.8 + DEFAULT_HOLD_S - 1e-3)
    assert zero.size == zero[-1] - zero[0] + 1  # one shock, no gap
    assert np.all(command[command != 0.0] == 2.0)
    assert isinstance(guard, ShockGuardController)
    assert guard.shocks == 1
    assert guard.shock_steps == zero.size


@pytest.mark.parametrize("inner", ["clipped-optimal", "imitation"])
def test_without_shocks_the_guard_changes_nothing(inner: str) -> None:
    config = SimulationConfig()
    for name, seed in (("noise", 0), ("bell412-noise", 3)):
        ex = make_excitation(name, 4.0, 1000.0, seed)
        alone = simulate(ex, make_controller(inner), config, progress=False)
        guard = make_controller("shock-guard", inner=inner)
        guarded = simulate(ex, guard, config, progress=False)
        assert isinstance(guard, ShockGuardController)
        assert guard.shocks == 0
        np.testing.assert_array_equal(guarded.command_current_a, alone.command_current_a)


@pytest.mark.parametrize("inner", ["clipped-optimal", "imitation"])
def test_guarded_laws_are_not_worse_than_passive_on_the_bumps(inner: str) -> None:
    """The bumps the unguarded laws make 9-31 % worse (docs/controllers.md)."""
    config = SimulationConfig()
    for w0 in (5.0, 10.0, 20.0):
        ex = bump(8.0 / w0 + 1.2, 1000.0, omega0=w0)
        passive = compute_metrics(simulate(ex, make_controller("passive", current_a=0.0),
                                           config, progress=False)).head_aw_m_s2
        guarded = compute_metrics(simulate(ex, make_controller("shock-guard", inner=inner),
                                           config, progress=False)).head_aw_m_s2
        assert guarded <= passive, (w0, guarded, passive)


def test_the_predictor_does_not_learn_what_it_is_told_is_not_vibration() -> None:
    dt = 1e-3
    t = np.arange(3000) * dt
    a = 0.3 * np.sin(2 * np.pi * 10.8 * t + 0.4)
    shock = slice(1500, 1600)
    a_shocked = a.copy()
    a_shocked[shock] += 50.0
    told = HarmonicPredictor(BELL412_FREQS_HZ, dt, 5)
    clean = HarmonicPredictor(BELL412_FREQS_HZ, dt, 5)
    untold = HarmonicPredictor(BELL412_FREQS_HZ, dt, 5)
    for k in range(t.size):
        inside = shock.start <= k < shock.stop
        told.update(float(t[k]), float(a_shocked[k]), learn=not inside)
        clean.update(float(t[k]), float(a[k]), learn=not inside)
        untold.update(float(t[k]), float(a_shocked[k]))
    # the shock's samples left no trace: as if they had been the clean floor
    np.testing.assert_array_equal(told.theta, clean.theta)
    np.testing.assert_array_equal(told.covariance, clean.covariance)
    assert told.residual_variance == clean.residual_variance
    # the phase went on over the shock: the prediction is the true continuation
    expected = 0.3 * np.sin(2 * np.pi * 10.8 * (t[-1] + dt * np.arange(1, 6)) + 0.4)
    np.testing.assert_allclose(told.predict(), expected, atol=0.01)
    assert np.max(np.abs(untold.predict() - expected)) > 0.1  # learnt, the shock lingers


def test_registered_and_bad_options_name_the_value() -> None:
    assert {"shock-guard", "shock-guard-imitation"} <= set(controller_names())
    assert make_controller("shock-guard-imitation").inner_name == "imitation"  # type: ignore[attr-defined]
    with pytest.raises(ParameterError, match=r"crest_factor=-1"):
        make_controller("shock-guard", crest_factor=-1.0)
    with pytest.raises(ParameterError, match=r"hold_s=0"):
        make_controller("shock-guard", hold_s=0.0)
    with pytest.raises(ParameterError, match="inner='shock-guard' would guard itself"):
        make_controller("shock-guard", inner="shock-guard")
    with pytest.raises(ParameterError, match="controller='lqr' is unknown"):
        make_controller("shock-guard", inner="lqr")
    with pytest.raises(ParameterError, match="inner_options=3"):
        make_controller("shock-guard", inner_options=3)
