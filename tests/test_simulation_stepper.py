"""Stepper protocol, lock-step equality with simulate, fast engines, batch path, realism."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_simulation_engines import Replay, lockstep

from mreseat_control.passive import PassiveController
from mreseat_control.skyhook import SkyhookController
from mreseat_core.errors import ParameterError, SimulationError
from mreseat_plant.excitation import FloorSample, harmonic, make_excitation
from mreseat_plant.simulation import (
    CoilDriverParameters,
    PlantStepper,
    RiceFrequencyEstimator,
    SimulationConfig,
    simulate,
    simulate_batch,
)


@pytest.mark.parametrize("config", [
    SimulationConfig(),
    SimulationConfig(control_delay_steps=1, coil=CoilDriverParameters()),
    SimulationConfig(mre_frequency="online", discretisation="zoh"),
])
def test_lockstep_stepper_equals_simulate(config: SimulationConfig) -> None:
    exc = make_excitation("bell412-noise", 1.0, 1000.0, seed=4)
    reference = lockstep(exc, SkyhookController(), config)
    states, coil = reference["states"], reference["coil"]
    res = simulate(exc, SkyhookController(), config, engine="step")
    np.testing.assert_allclose(states, res.states, rtol=0, atol=1e-9 * np.abs(states).max())
    np.testing.assert_array_equal(coil, res.coil_current_a)


def test_stepper_accelerations_and_force_equal_simulate() -> None:
    """The per-step output product (DiscretePlant.output_matrix) gives the accelerations
    and MRE force (Eq. 5-19) of the offline result, at changing current levels."""
    exc = make_excitation("bell412-noise", 0.5, 1000.0, seed=2)
    config = SimulationConfig(coil=CoilDriverParameters())
    stepper = PlantStepper(config=config, dt_s=exc.dt_s)
    controller = SkyhookController()
    controller.reset()
    acc, force, command = [], [], 0.0
    for sample in exc.samples():
        out = stepper.step(sample, command)
        acc.append(out.accel_m_per_s2)
        force.append(out.mre_force_n)
        command = controller.step(out.measurement(), exc.dt_s)
    res = simulate(exc, SkyhookController(), config, engine="step")
    assert len(set(res.coil_current_a.round(3).tolist())) > 10  # many levels visited
    np.testing.assert_allclose(acc, res.accel_m_per_s2, rtol=0,
                               atol=1e-12 * np.abs(res.accel_m_per_s2).max())
    np.testing.assert_allclose(force, res.mre_force_n, rtol=0,
                               atol=1e-12 * np.abs(res.mre_force_n).max())


@pytest.mark.parametrize("name", ["bell412", "noise", "bell412-noise", "bump", "sweep"])
@pytest.mark.parametrize("delay", [0, 1])
def test_switching_engine_equals_step_engine(name: str, delay: int) -> None:
    exc = make_excitation(name, 2.0, 1000.0, seed=2)
    cfg = SimulationConfig(control_delay_steps=delay)
    fast = simulate(exc, SkyhookController(), cfg)
    slow = simulate(exc, SkyhookController(), cfg, engine="step")
    assert fast.engine == "switching"
    np.testing.assert_array_equal(fast.command_current_a, slow.command_current_a)
    np.testing.assert_array_equal(fast.coil_current_a, slow.coil_current_a)
    scale = np.abs(slow.states).max(axis=0)
    np.testing.assert_allclose(fast.states / scale, slow.states / scale, rtol=0, atol=1e-9)


def test_batch_equals_single_runs() -> None:
    exc = make_excitation("bell412-noise", 0.5, 1000.0, seed=5)
    rng = np.random.default_rng(7)
    commands = rng.uniform(-0.5, 2.5, size=(3, exc.n_samples))  # clamped to 0..2 A
    cfg = SimulationConfig(coil=CoilDriverParameters(), control_delay_steps=1)
    batch = simulate_batch(exc, commands, cfg)
    for p in range(3):
        single = simulate(exc, Replay(commands[p]), cfg)
        np.testing.assert_allclose(batch.states[p], single.states, rtol=0,
                                   atol=1e-9 * np.abs(single.states).max())
        np.testing.assert_allclose(batch.coil_current_a[p], single.coil_current_a, atol=1e-12)
        np.testing.assert_allclose(batch.head_accel_m_per_s2[p], single.head_accel_m_per_s2,
                                   rtol=0, atol=1e-9 * np.abs(single.head_accel_m_per_s2).max())


def test_batch_with_scalar_controllers_equals_simulate() -> None:
    exc = make_excitation("noise", 0.3, 1000.0, seed=1)
    batch = simulate_batch(exc, [SkyhookController(), PassiveController(2.0)])
    for p, ctrl in enumerate([SkyhookController(), PassiveController(2.0)]):
        single = simulate(exc, ctrl, engine="step")
        np.testing.assert_allclose(batch.states[p], single.states, rtol=0,
                                   atol=1e-9 * np.abs(single.states).max())
        np.testing.assert_array_equal(batch.command_current_a[p], single.command_current_a)


def test_one_sample_delay_shifts_the_applied_current() -> None:
    exc = make_excitation("bell412", 0.2, 1000.0)
    commands = np.zeros(exc.n_samples)
    commands[50:] = 2.0  # command computed at sample 50
    res0 = simulate(exc, Replay(commands), SimulationConfig())
    res1 = simulate(exc, Replay(commands), SimulationConfig(control_delay_steps=1))
    # Ideal coil: command of sample k is the current over [t_k, t_k+1], read at t_k+1.
    assert res0.coil_current_a[50] == 0.0
    assert res0.coil_current_a[51] == 2.0
    assert res1.coil_current_a[51] == 0.0
    assert res1.coil_current_a[52] == 2.0


def test_stepper_protocol_and_measurement() -> None:
    exc = make_excitation("bell412", 0.05, 1000.0)
    stepper = PlantStepper()
    first = stepper.step(exc.sample(0), 2.0)  # command of the first call is not used
    assert first.coil_current_a == 0.0
    # initial_state="floor": every mass moves with the floor at t = 0
    assert first.displacement_m == pytest.approx((exc.displacement_m[0],) * 6, abs=1e-15)
    out = stepper.step(exc.sample(1), 2.0)
    assert out.coil_current_a == 2.0
    m = out.measurement()
    assert m.seat_velocity_m_per_s == out.velocity_m_per_s[4]
    assert m.relative_velocity_m_per_s == pytest.approx(
        out.velocity_m_per_s[4] - exc.velocity_m_per_s[1], abs=1e-15)
    assert m.mre_deflection_m == pytest.approx(out.displacement_m[5] - exc.displacement_m[1])
    assert out.mre_strain == pytest.approx(abs(out.mre_deflection_m) / 0.025)
    with pytest.raises(SimulationError, match="is not one step"):
        stepper.step(exc.sample(3), 0.0)
    with pytest.raises(SimulationError, match="not finite"):
        stepper.step(exc.sample(2), math.nan)
    with pytest.raises(ParameterError, match="not a FloorSample"):
        stepper.step((0.0, 0.0), 0.0)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="initial_state has shape"):
        stepper.reset(np.zeros(3))
    with pytest.raises(ParameterError, match="not a finite number"):
        FloorSample(0.0, math.inf, 0.0, 0.0)


def test_rice_estimator_on_a_sine() -> None:
    """Rice's formula sqrt(<r^2>/<d^2>)/(2 pi) is exact for a sine once averages settle."""
    dt = 1e-3
    est = RiceFrequencyEstimator(10.0, (0.5, 50.0), 0.5, dt)
    f = 3.7
    t = np.arange(8000) * dt
    for d, r in zip(np.sin(2 * np.pi * f * t), 2 * np.pi * f * np.cos(2 * np.pi * f * t),
                    strict=True):
        value = est.update(d, r)
    assert value == pytest.approx(f, rel=2e-3)
    assert RiceFrequencyEstimator(10.0, (0.5, 50.0), 0.5, dt).update(0.0, 0.0) == 10.0


def test_online_mre_frequency_follows_the_excitation() -> None:
    """With a 4 Hz floor sine the MRE deflection is at 4 Hz; the online estimate finds it."""
    exc = harmonic([4.0], [1.0], 6.0, 1000.0)
    res = simulate(exc, PassiveController(1.0), SimulationConfig(mre_frequency="online"))
    assert res.engine == "step"
    assert np.median(res.mre_freq_hz[-1000:]) == pytest.approx(4.0, abs=0.15)
    fixed = simulate(exc, PassiveController(1.0))
    assert np.all(fixed.mre_freq_hz == 10.0)


def test_config_bad_inputs() -> None:
    with pytest.raises(ParameterError, match="control_delay_steps=-1"):
        SimulationConfig(control_delay_steps=-1)
    with pytest.raises(ParameterError, match="mre_frequency='adaptive' is unknown"):
        SimulationConfig(mre_frequency="adaptive")
    with pytest.raises(ParameterError, match="mre_freq_hz=0"):
        SimulationConfig(mre_freq_hz=0.0)
    with pytest.raises(ParameterError, match="initial_state='moving' is unknown"):
        SimulationConfig(initial_state="moving")
    exc = make_excitation("bell412", 0.1, 1000.0)
    with pytest.raises(ParameterError, match="controls has shape"):
        simulate_batch(exc, np.zeros((2, 5)))
    with pytest.raises(ParameterError, match="needs mre_frequency='fixed'"):
        simulate_batch(exc, np.zeros((2, 100)), SimulationConfig(mre_frequency="online"))
    with pytest.raises(ParameterError, match="engine='switching' needs"):
        simulate(exc, PassiveController(1.0), engine="switching")
