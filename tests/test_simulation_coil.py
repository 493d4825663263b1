"""Coil driver models against their closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_plant.simulation import CoilDriverParameters, IdealCoilDriver, LagCoilDriver


def test_lag_step_response_is_first_order() -> None:
    """No slew limit: I(t) = I_cmd (1 - exp(-t/tau)), exact at every step."""
    tau, dt = 0.02, 1e-3
    drv = LagCoilDriver(CoilDriverParameters(time_constant_s=tau, slew_rate_a_per_s=math.inf))
    ends, means = [], []
    for _ in range(100):
        step = drv.advance(2.0, dt)
        ends.append(step.end_current_a)
        means.append(step.mean_current_a)
    t = np.arange(1, 101) * dt
    np.testing.assert_allclose(ends, 2.0 * (1 - np.exp(-t / tau)), rtol=1e-12)
    # step mean = integral of the exponential over the step / dt (closed form)
    exact_mean = 2.0 - 2.0 * tau / dt * (np.exp(-(t - dt) / tau) - np.exp(-t / tau))
    np.testing.assert_allclose(means, exact_mean, rtol=1e-12)


def test_slew_and_current_limits() -> None:
    dt = 1e-3
    drv = LagCoilDriver(CoilDriverParameters(time_constant_s=0.0, slew_rate_a_per_s=100.0))
    ends = [drv.advance(5.0, dt).end_current_a for _ in range(30)]
    # ramps at 100 A/s = 0.1 A per step, then holds at the 2 A limit
    np.testing.assert_allclose(ends[:19], 0.1 * np.arange(1, 20), rtol=1e-12)
    assert ends[-1] == 2.0
    assert drv.advance(-3.0, dt).end_current_a == pytest.approx(1.9)
    ideal = IdealCoilDriver(2.0)
    assert ideal.advance(-1.0, dt).end_current_a == 0.0
    assert ideal.advance(7.0, dt).mean_current_a == 2.0


def test_batch_equals_scalar() -> None:
    params = CoilDriverParameters(time_constant_s=0.01, slew_rate_a_per_s=150.0)
    rng = np.random.default_rng(1)
    commands = rng.uniform(-1, 3, size=(50, 4))
    scalar = [LagCoilDriver(params) for _ in range(4)]
    batch = LagCoilDriver(params)
    current = np.zeros(4)
    for row in commands:
        current, mean = batch.advance_batch(row, current, 1e-3)
        for i, drv in enumerate(scalar):
            step = drv.advance(float(row[i]), 1e-3)
            assert current[i] == pytest.approx(step.end_current_a, abs=1e-15)
            assert mean[i] == pytest.approx(step.mean_current_a, abs=1e-15)


def test_coil_bad_inputs() -> None:
    with pytest.raises(ParameterError, match="time_constant_s=-1"):
        CoilDriverParameters(time_constant_s=-1.0)
    with pytest.raises(ParameterError, match=r"slew_rate_a_per_s=0\.0"):
        CoilDriverParameters(slew_rate_a_per_s=0.0)
    with pytest.raises(SimulationError, match="not finite"):
        LagCoilDriver().advance(math.nan, 1e-3)
