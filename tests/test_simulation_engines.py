"""Every offline engine against the per-step stepper, the engine choice, and its record.

Reference: :class:`~mreseat_plant.simulation.stepper.PlantStepper` driven through its public
protocol (``reset``, then ``step(floor_sample, command)`` per sample and the controller's
``step`` on ``StepOutputs.measurement()``), i.e. what the ROS plant node and controller node
do in lock-step. The step engine calls the same recursion (``PlantStepper.advance``) and
must be bit-for-bit equal; the lean engine runs the same products in the same order and
must be bit-for-bit equal too; the constant and switching engines are modal
reformulations, equal to rounding (1e-9 of each state's peak).
"""

from __future__ import annotations

import ast
import logging
import math
from pathlib import Path

import numpy as np
import pytest

from mreseat_control.registry import make_controller
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Controller, Measurement
from mreseat_plant.excitation import FloorExcitation, make_excitation
from mreseat_plant.simulation import (
    CoilDriverParameters,
    PlantStepper,
    SimulationConfig,
    choose_engine,
    default_plant_for,
    simulate,
    simulate_batch,
)

SIMULATION = Path(__file__).resolve().parents[1] / "mreseat_plant" / "simulation"


class Replay:
    """Open-loop controller returning a fixed command sequence (one per call)."""

    name = "replay"

    def __init__(self, commands: np.ndarray) -> None:
        self.commands = commands
        self.k = 0

    def reset(self) -> None:
        self.k = 0

    def step(self, measurement: Measurement, dt_s: float) -> float:
        value = float(self.commands[self.k])
        self.k += 1
        return value


class Wobble:
    """Command from every Measurement field (so a wrongly passed field changes the run)."""

    name = "wobble"

    def reset(self) -> None:
        pass

    def step(self, m: Measurement, dt_s: float) -> float:
        x = (m.time_s + m.head_accel_m_per_s2 + 0.5 * m.seat_accel_m_per_s2
             + 0.3 * m.floor_accel_m_per_s2 + 10.0 * m.seat_velocity_m_per_s
             - 7.0 * m.floor_velocity_m_per_s + 3.0 * m.relative_velocity_m_per_s
             + 100.0 * m.mre_deflection_m + 0.2 * m.coil_current_a)
        return 1.0 + 1.4 * math.sin(x)  # also below 0 A and above 2 A: clamped


def lockstep(exc: FloorExcitation, controller: Controller,
             config: SimulationConfig) -> dict[str, np.ndarray]:
    """The reference: one ``PlantStepper.step`` per sample, command from the last outputs."""
    stepper = PlantStepper(config=config, dt_s=exc.dt_s)
    stepper.reset()
    controller.reset()
    rows: dict[str, list[object]] = {"states": [], "coil": [], "command": [], "accel": [],
                                     "force": [], "freq": []}
    command = 0.0
    for sample in exc.samples():
        out = stepper.step(sample, command)
        command = float(controller.step(out.measurement(), exc.dt_s))
        rows["states"].append(out.displacement_m + out.velocity_m_per_s)
        rows["coil"].append(out.coil_current_a)
        rows["command"].append(command)
        rows["accel"].append(out.accel_m_per_s2)
        rows["force"].append(out.mre_force_n)
        rows["freq"].append(out.mre_freq_hz)
    return {key: np.asarray(value, dtype=float) for key, value in rows.items()}


@pytest.fixture(scope="module")
def exc() -> FloorExcitation:
    return make_excitation("bell412-noise", 1.5, 1000.0, seed=6)


def _scaled(a: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    scale = np.maximum(np.abs(ref).max(axis=0), 1e-300)
    return a / scale, ref / scale


STEP_CONFIGS = [
    SimulationConfig(),
    SimulationConfig(control_delay_steps=2, initial_current_a=0.7),
    SimulationConfig(coil=CoilDriverParameters(), control_delay_steps=1),
    SimulationConfig(mre_frequency="online", discretisation="zoh", initial_state="rest"),
]


@pytest.mark.parametrize("config", STEP_CONFIGS)
@pytest.mark.parametrize("name", ["skyhook", "wobble"])
def test_step_engine_is_the_stepper_bit_for_bit(exc: FloorExcitation, config: SimulationConfig,
                                                name: str) -> None:
    make = (lambda: make_controller("skyhook")) if name == "skyhook" else Wobble
    ref = lockstep(exc, make(), config)
    res = simulate(exc, make(), config, engine="step")
    assert res.engine == "step"
    assert np.ptp(ref["coil"]) > 0.1  # the current moves
    np.testing.assert_array_equal(res.states, ref["states"])
    np.testing.assert_array_equal(res.coil_current_a, ref["coil"])
    np.testing.assert_array_equal(res.command_current_a, ref["command"])
    np.testing.assert_array_equal(res.mre_freq_hz, ref["freq"])
    # Accelerations and MRE force: the stepper's output product vs the result's batch
    # product of the same matrices (summation order differs: rounding only).
    np.testing.assert_allclose(res.accel_m_per_s2, ref["accel"], rtol=0,
                               atol=1e-12 * np.abs(ref["accel"]).max())
    np.testing.assert_allclose(res.mre_force_n, ref["force"], rtol=0,
                               atol=1e-12 * np.abs(ref["force"]).max())


@pytest.mark.parametrize("delay", [0, 2])
@pytest.mark.parametrize("name", ["skyhook", "psofnn", "scheduled", "wobble"])
def test_lean_engine_equals_the_stepper_bit_for_bit(exc: FloorExcitation, delay: int,
                                                    name: str) -> None:
    """Controllers with (psofnn) and without the offline_step hook."""
    config = SimulationConfig(control_delay_steps=delay, initial_current_a=0.4)
    make = (lambda: make_controller(name)) if name != "wobble" else Wobble
    ref = lockstep(exc, make(), config)
    res = simulate(exc, make(), config, engine="lean")
    assert res.engine == "lean"
    np.testing.assert_array_equal(res.states, ref["states"])
    np.testing.assert_array_equal(res.coil_current_a, ref["coil"])
    np.testing.assert_array_equal(res.command_current_a, ref["command"])
    np.testing.assert_array_equal(res.mre_freq_hz, ref["freq"])


@pytest.mark.parametrize("config", [
    SimulationConfig(),
    SimulationConfig(coil=CoilDriverParameters(), initial_current_a=1.3, control_delay_steps=1),
    SimulationConfig(discretisation="zoh", initial_state="rest"),
])
def test_constant_engine_equals_the_stepper(exc: FloorExcitation,
                                            config: SimulationConfig) -> None:
    ref = lockstep(exc, make_controller("passive", current_a=1.3), config)
    res = simulate(exc, make_controller("passive", current_a=1.3), config)
    assert res.engine == "constant"
    np.testing.assert_array_equal(res.coil_current_a, ref["coil"])
    np.testing.assert_array_equal(res.command_current_a, ref["command"])
    got, want = _scaled(res.states, ref["states"])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.accel_m_per_s2, ref["accel"], rtol=0,
                               atol=1e-9 * np.abs(ref["accel"]).max())


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_switching_engine_equals_the_stepper(exc: FloorExcitation, delay: int) -> None:
    config = SimulationConfig(control_delay_steps=delay, initial_current_a=0.5)
    ref = lockstep(exc, make_controller("skyhook"), config)
    res = simulate(exc, make_controller("skyhook"), config)
    assert res.engine == "switching"
    np.testing.assert_array_equal(res.command_current_a, ref["command"])
    np.testing.assert_array_equal(res.coil_current_a, ref["coil"])
    got, want = _scaled(res.states, ref["states"])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


def test_batch_equals_the_stepper(exc: FloorExcitation) -> None:
    rng = np.random.default_rng(3)
    commands = rng.uniform(-0.5, 2.5, size=(2, exc.n_samples))
    config = SimulationConfig(coil=CoilDriverParameters(), control_delay_steps=1)
    batch = simulate_batch(exc, commands, config)
    for p in range(2):
        ref = lockstep(exc, Replay(commands[p]), config)
        got, want = _scaled(batch.states[p], ref["states"])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
        np.testing.assert_allclose(batch.coil_current_a[p], ref["coil"], rtol=0, atol=1e-12)


def test_advance_is_the_recursion_of_step(exc: FloorExcitation) -> None:
    """``advance`` gives ``step``'s state and accelerations and the public bookkeeping."""
    config = SimulationConfig(coil=CoilDriverParameters(), control_delay_steps=1)
    by_step = PlantStepper(config=config, dt_s=exc.dt_s)
    by_advance = PlantStepper(config=config, dt_s=exc.dt_s)
    plant = by_advance.plant
    for k, sample in enumerate(exc.samples()[:300]):
        command = 2.0 if (k // 40) % 2 else 0.3
        out = by_step.step(sample, command)
        values = by_advance.advance(sample.displacement_m, sample.velocity_m_per_s, command)
        assert values.tolist() == [*out.displacement_m, *out.velocity_m_per_s,
                                   out.head_accel_m_per_s2, out.seat_accel_m_per_s2]
        assert by_advance.coil_current_a == out.coil_current_a
        assert by_advance.level is by_step.level
        assert by_advance.level_key == plant.level_key(by_advance.level.current_a,
                                                       by_advance.level.freq_hz)
    assert by_advance.steps_taken == by_step.steps_taken == 300


def test_auto_choice_and_its_record(exc: FloorExcitation,
                                    caplog: pytest.LogCaptureFixture) -> None:
    plant = default_plant_for(SimulationConfig(), exc.dt_s)
    coil = SimulationConfig(coil=CoilDriverParameters())
    online = SimulationConfig(mre_frequency="online")
    cases = [
        (make_controller("passive", current_a=1.0), SimulationConfig(), "constant"),
        (make_controller("skyhook"), SimulationConfig(), "switching"),
        (make_controller("psofnn"), SimulationConfig(), "lean"),
        (Wobble(), SimulationConfig(control_delay_steps=1), "lean"),
        (make_controller("skyhook"), coil, "step"),
        (make_controller("passive", current_a=1.0), online, "step"),
    ]
    for controller, config, expected in cases:
        choice = choose_engine("auto", controller, config,
                               default_plant_for(config, exc.dt_s))
        assert choice.engine == expected, (controller.name, config)
        caplog.clear()
        with caplog.at_level(logging.DEBUG, logger="mreseat_plant.simulation.run"):
            res = simulate(exc.head(200), controller, config)
        assert res.engine == expected
        records = [r for r in caplog.records if r.name == "mreseat_plant.simulation.run"]
        assert len(records) == 1
        assert records[0].levelno == logging.DEBUG
        assert f"{expected} engine ({choice.reason})" in records[0].getMessage()
    assert "coil model" in choose_engine("auto", make_controller("skyhook"), coil, plant).reason
    assert "online MRE frequency" in choose_engine("auto", Wobble(), online, plant).reason
    assert choose_engine("step", make_controller("skyhook"), SimulationConfig(),
                         plant).engine == "step"


def test_no_engine_reads_private_attributes_of_other_objects() -> None:
    """The engines use the stepper's public API (no ``stepper._x``), and only the stepper
    owns the recursion's state."""
    offenders = []
    for path in sorted(SIMULATION.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                    and not node.attr.startswith("__")
                    and not (isinstance(node.value, ast.Name)
                             and node.value.id in ("self", "cls"))):
                offenders.append(f"{path.name}:{node.lineno} .{node.attr}")
    assert not offenders, offenders


def test_a_run_names_a_bad_excitation_with_or_without_a_plant() -> None:
    plant = default_plant_for(SimulationConfig(), 1e-3)
    for given in (None, plant):
        with pytest.raises(ParameterError, match="is not a FloorExcitation"):
            simulate((0.0, 1.0), make_controller("skyhook"), plant=given)  # type: ignore[arg-type]
        with pytest.raises(ParameterError, match="is not a FloorExcitation"):
            simulate_batch([0.0], np.zeros((1, 1)), plant=given)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="differs from the plant step"):
        simulate(make_excitation("bump", 0.1, 500.0), make_controller("skyhook"), plant=plant)
