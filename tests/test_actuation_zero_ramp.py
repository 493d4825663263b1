"""The ramp to 0 A against hand-computed sequences (mreseat.actuation.zero_ramp, no ROS)."""

from __future__ import annotations

import itertools
import math

import pytest

from mreseat.actuation.zero_ramp import ZeroRamp
from mreseat_core.errors import ParameterError

DT_S = 2.0**-10  # binary: S dt below is exact


def _run(ramp: ZeroRamp, max_steps: int = 1000) -> list[tuple[float, float]]:
    steps = []
    while not ramp.done and len(steps) < max_steps:
        steps.append(ramp.step())
    return steps


def test_ramp_falls_at_the_slew_limit_with_step_means() -> None:
    # S dt = 0.25 A; from 0.625 A: 0.375, 0.125, then 0 part-way, then 0
    ramp = ZeroRamp(256.0, DT_S)
    assert ramp.step_a == 0.25
    ramp.start(0.625, published_a=0.6)
    assert not ramp.done
    steps = _run(ramp)
    assert steps == [
        (0.375, 0.5),  # full step: end I - S dt, mean I - S dt / 2
        (0.125, 0.25),
        (0.0, 0.125**2 / (2 * 0.25)),  # reaches 0 A after t0 = I / S: mean I t0 / (2 dt)
        (0.0, 0.0),  # the first 0 A published
    ]
    assert ramp.done
    assert ramp.steps_to_zero(0.625) == len(steps) == 4
    assert ramp.time_to_zero_s(0.625) == 3 * DT_S
    # slope of the end current = the slew limit on every full step
    ends = [0.625] + [e for e, _ in steps]
    assert all(a - b == 0.25 for a, b in itertools.pairwise(ends[:3]))


def test_default_coil_from_2_a_takes_10_steps_despite_round_off() -> None:
    # 200 A/s at 1 kHz: 0.2 A per step, which is not exact in binary
    ramp = ZeroRamp(200.0, 1e-3)
    ramp.start(2.0)
    steps = _run(ramp)
    assert len(steps) == ramp.steps_to_zero(2.0) == 11
    assert steps[9][0] == 0.0  # the coil is at 0 A after 10 steps = I / S
    assert steps[9][1] == pytest.approx(0.1, abs=1e-12)  # the last step's mean: S dt / 2
    assert steps[10] == (0.0, 0.0)
    assert ramp.time_to_zero_s(2.0) == pytest.approx(0.010, abs=1e-15)
    for k, (end, mean) in enumerate(steps[:9]):
        assert end == pytest.approx(2.0 - 0.2 * (k + 1), abs=1e-12)
        assert mean == pytest.approx(2.0 - 0.2 * k - 0.1, abs=1e-12)


def test_bound_is_the_ramp_time_plus_at_most_one_period() -> None:
    ramp = ZeroRamp(200.0, 1e-3)
    for current_a in (0.0, 1e-9, 0.05, 0.2, 0.21, 1.0, 1.234, 1.8, 2.0):
        ramp.start(current_a, published_a=current_a)
        steps = _run(ramp)
        if current_a == 0.0:
            assert steps == []  # at 0 A and 0 A published: nothing to do
            continue
        assert len(steps) == ramp.steps_to_zero(current_a)
        assert steps[-1] == (0.0, 0.0)
        assert ramp.time_to_zero_s(current_a) <= current_a / 200.0 + 1e-3 + 1e-15
        # the published current never rises and never falls faster than the slew limit
        means = [current_a] + [m for _, m in steps]
        assert all(0.0 <= a - b <= 0.2 + 1e-12 for a, b in itertools.pairwise(means))


def test_ideal_coil_goes_to_zero_at_once() -> None:
    ramp = ZeroRamp(math.inf, 1e-3)
    ramp.start(1.7)
    assert ramp.step() == (0.0, 0.0)
    assert ramp.done
    assert ramp.steps_to_zero(1.7) == 1
    assert ramp.time_to_zero_s(1.7) == 0.0


def test_at_zero_but_nonzero_published_takes_one_step() -> None:
    ramp = ZeroRamp(200.0, 1e-3)
    ramp.start(0.0, published_a=0.05)
    assert not ramp.done
    assert ramp.step() == (0.0, 0.0)
    assert ramp.done


def test_invalid_parameters() -> None:
    with pytest.raises(ParameterError, match="slew_rate_a_per_s"):
        ZeroRamp(0.0, 1e-3)
    with pytest.raises(ParameterError, match="slew_rate_a_per_s"):
        ZeroRamp(math.nan, 1e-3)
    with pytest.raises(ParameterError, match="dt_s"):
        ZeroRamp(200.0, 0.0)
    with pytest.raises(ParameterError, match="current_a"):
        ZeroRamp(200.0, 1e-3).start(-0.1)
