"""The fast offline closed loop gives the numbers of the per-step reference engine.

Reference: ``simulate(..., engine="step")``, which builds a ``Measurement`` each step and
calls ``controller.step`` (the interface the ROS controller node uses). The fast path is
``engine="lean"`` (what ``"auto"`` picks for an ideal coil and a fixed MRE frequency) with
the controller's ``offline_step`` hook: the unrolled FNN kernels
(``MamdaniFnn.fast_raw_learn``) and the batched frequency estimator
(``DominantFrequencyEstimator.run``). Required agreement (issue 4 performance brief): the
current sequence and head acceleration within 1e-12 (they are in fact bit-for-bit equal
here, since the same floating-point operations run in the same order).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_control.dominant_frequency import DominantFrequencyEstimator
from mreseat_control.fnn.network import MamdaniFnn
from mreseat_control.fnn.parameters import FnnParameters
from mreseat_control.psofnn.controller import PsoFnnController
from mreseat_control.scheduled import ScheduledController
from mreseat_control.skyhook import SkyhookController
from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.interfaces import Measurement, OfflineStepController
from mreseat_plant.excitation.profiles import make_excitation
from mreseat_plant.simulation import SimulationConfig, default_plant_for, simulate
from mreseat_plant.simulation.coil import CoilDriverParameters

ATOL = 1e-12  # brief: the fast path must agree with the step engine within 1e-12


@pytest.fixture(scope="module", autouse=True)
def _warm_levels() -> None:
    """Tabulate every current level once (one stacked expm, as PSO training does), so
    that the runs below do not each pay for discretising the levels they visit."""
    default_plant_for(SimulationConfig(), 1e-3).level_table(SimulationConfig().mre_freq_hz)


@pytest.fixture(scope="module")
def excitations():
    return {name: make_excitation(name, 5.0, 1000.0, 0) for name in ("bell412-noise", "bump")}


@pytest.mark.parametrize("name", ["bell412-noise", "bump"])
@pytest.mark.parametrize("learning", [True, False])
@pytest.mark.parametrize("delay", [0, 1])
def test_psofnn_fast_path_equals_step_engine(excitations, name: str, learning: bool,
                                             delay: int) -> None:
    exc = excitations[name]
    cfg = SimulationConfig(control_delay_steps=delay)
    ctrl = PsoFnnController(learning=learning)
    ref = simulate(exc, ctrl, cfg, engine="step")
    ref_weights = list(ctrl.fnn.weights)
    ref_desired = ctrl.desired_current_a
    fast = simulate(exc, ctrl, cfg)
    assert ref.engine == "step"
    assert fast.engine == "lean"
    # The run is not trivial: the command moves over a wide range, and learning moves
    # the layer-5 weights away from their trained values.
    assert np.ptp(ref.command_current_a) > 0.5
    moved = max(abs(w - w0) for w, w0 in zip(ref_weights, ctrl.params.fnn.output_weights,
                                             strict=True))
    assert (moved > 1e-3) if learning else (moved == 0.0)
    np.testing.assert_allclose(fast.command_current_a, ref.command_current_a, rtol=0,
                               atol=ATOL)
    np.testing.assert_allclose(fast.coil_current_a, ref.coil_current_a, rtol=0, atol=ATOL)
    np.testing.assert_allclose(fast.head_accel_m_per_s2, ref.head_accel_m_per_s2, rtol=0,
                               atol=ATOL)
    np.testing.assert_allclose(fast.states, ref.states, rtol=0, atol=ATOL)
    np.testing.assert_allclose(fast.mre_force_n, ref.mre_force_n, rtol=0, atol=1e-9)
    # The controller ends in the same state (weights, desired current).
    np.testing.assert_allclose(ctrl.fnn.weights, ref_weights, rtol=0, atol=ATOL)
    assert ctrl.desired_current_a == ref_desired


@pytest.mark.parametrize("delay", [0, 2])
def test_lean_engine_without_hook_equals_step_engine(delay: int) -> None:
    """Controllers without ``offline_step`` get a Measurement per step on the lean loop."""
    exc = make_excitation("bell412-noise", 3.0, 1000.0, 1)
    cfg = SimulationConfig(control_delay_steps=delay, initial_current_a=0.7)
    for make in (lambda: ScheduledController(), lambda: _Wobble()):
        ref = simulate(exc, make(), cfg, engine="step")
        fast = simulate(exc, make(), cfg, engine="lean")
        assert np.ptp(ref.coil_current_a) > 0.1
        np.testing.assert_allclose(fast.command_current_a, ref.command_current_a, rtol=0,
                                   atol=ATOL)
        np.testing.assert_allclose(fast.coil_current_a, ref.coil_current_a, rtol=0,
                                   atol=ATOL)
        np.testing.assert_allclose(fast.accel_m_per_s2, ref.accel_m_per_s2, rtol=0,
                                   atol=ATOL)
        np.testing.assert_allclose(fast.mre_freq_hz, ref.mre_freq_hz, rtol=0, atol=0)
    # Skyhook on the lean loop (auto would take the switching engine).
    ref = simulate(exc, SkyhookController(), cfg, engine="step")
    fast = simulate(exc, SkyhookController(), cfg, engine="lean")
    np.testing.assert_allclose(fast.head_accel_m_per_s2, ref.head_accel_m_per_s2, rtol=0,
                               atol=ATOL)


class _Wobble:
    """Command from every Measurement field (so a wrongly passed field changes the run)."""

    name = "wobble"

    def reset(self) -> None:
        self.calls = 0

    def step(self, m: Measurement, dt_s: float) -> float:
        self.calls += 1
        x = (m.time_s + m.head_accel_m_per_s2 + 0.5 * m.seat_accel_m_per_s2
             + 0.3 * m.floor_accel_m_per_s2 + 10.0 * m.seat_velocity_m_per_s
             - 7.0 * m.floor_velocity_m_per_s + 3.0 * m.relative_velocity_m_per_s
             + 100.0 * m.mre_deflection_m + 0.2 * m.coil_current_a)
        return 1.0 + 0.6 * math.sin(x)


def test_offline_hook_is_used_and_protocol() -> None:
    exc = make_excitation("bell412", 0.2, 1000.0, 0)
    ctrl = PsoFnnController()
    assert isinstance(ctrl, OfflineStepController)
    assert not isinstance(SkyhookController(), OfflineStepController)
    calls: list[int] = []
    original = ctrl.step

    def counting_step(measurement: Measurement, dt_s: float) -> float:
        calls.append(1)
        return original(measurement, dt_s)

    ctrl.step = counting_step  # type: ignore[method-assign]
    simulate(exc, ctrl)
    assert calls == []  # the lean engine used offline_step
    simulate(exc, ctrl, engine="step")
    assert len(calls) == exc.n_samples


def test_lean_engine_errors() -> None:
    exc = make_excitation("bell412", 0.1, 1000.0, 0)
    with pytest.raises(ParameterError, match="engine='lean' needs an ideal coil"):
        simulate(exc, PsoFnnController(), SimulationConfig(coil=CoilDriverParameters()),
                 engine="lean")
    with pytest.raises(ParameterError, match="engine='lean' needs an ideal coil"):
        simulate(exc, PsoFnnController(), SimulationConfig(mre_frequency="online"),
                 engine="lean")

    class Bad:
        name = "bad"

        def reset(self) -> None: ...

        def step(self, m: Measurement, dt_s: float) -> float:
            return math.nan if m.time_s > 0.01 else 0.5

    for engine in ("step", "lean"):
        with pytest.raises(SimulationError, match="command nan is not finite"):
            simulate(exc, Bad(), engine=engine)


def test_estimator_run_equals_updates() -> None:
    """The batched estimator gives update()'s estimate after every sample, and its state."""
    exc = make_excitation("bell412-noise", 3.0, 1000.0, 2)
    a0 = exc.accel_m_per_s2
    one = DominantFrequencyEstimator()
    ref = [one.update(float(a), 1e-3) for a in a0]
    batch = DominantFrequencyEstimator()
    got = batch.run(a0, 1e-3)
    assert sum(f is None for f in ref) == 249  # min_window_s = 0.25 s at 1 kHz
    assert len({f for f in ref if f is not None}) > 20
    assert got == ref
    np.testing.assert_array_equal(batch._buffer, one._buffer)
    assert (batch._count, batch._since_update, batch.freq_hz) == (
        one._count, one._since_update, one.freq_hz)
    # Continuing from a used estimator (the per-sample fallback), and a short record.
    more = make_excitation("noise", 0.5, 1000.0, 3).accel_m_per_s2
    assert batch.run(more, 1e-3) == [one.update(float(a), 1e-3) for a in more]
    short = DominantFrequencyEstimator()
    assert short.run(a0[:600], 1e-3) == ref[:600]


def test_fast_fnn_kernels_equal_reference() -> None:
    """Unrolled kernels: the same O^5 and weights as raw_output + learn, far inputs too."""
    rng = np.random.default_rng(5)
    for params in (FnnParameters(), FnnParameters(1.3, 0.02, (1.0, 0.9, 1.1, 1.0, 1.2,
                                                               0.8, 1.05))):
        ref = MamdaniFnn(params)
        fast = MamdaniFnn(params)
        step = fast.fast_raw_learn(0.1)
        a4 = rng.normal(0.0, 2.5, 5000)
        vr = rng.normal(0.0, 0.12, 5000)
        a4[[3, 8]] = [1e6, math.inf]
        vr[[5, 8]] = [-1e5, 40.0]
        for i, (a, v) in enumerate(zip(a4.tolist(), vr.tolist(), strict=True)):
            desired = None if i % 5 == 0 else float(rng.uniform(0.0, 2.0))
            o5 = ref.raw_output(a, v)
            if desired is not None:
                ref.learn(desired, o5, 0.1)
            assert step(a, v, desired) == o5
        assert fast.weights == ref.weights
        assert ref.weights != list(params.output_weights)


def test_fast_raw_then_learn_equals_reference() -> None:
    """fast_raw (the split step's command): same O^5, O^4 and sum as raw_output, so learn()
    after it moves the weights to the same bits; far and non-finite inputs too."""
    rng = np.random.default_rng(11)
    params = FnnParameters(1.3, 0.02, (1.0, 0.9, 1.1, 1.0, 1.2, 0.8, 1.05))
    ref = MamdaniFnn(params)
    fast = MamdaniFnn(params)
    raw = fast.fast_raw()
    a4 = rng.normal(0.0, 2.5, 5000)
    vr = rng.normal(0.0, 0.12, 5000)
    a4[[3, 8]] = [1e6, math.inf]
    vr[[5, 8]] = [-1e5, 40.0]
    for i, (a, v) in enumerate(zip(a4.tolist(), vr.tolist(), strict=True)):
        o5 = ref.raw_output(a, v)
        got = raw(a, v)
        assert got == o5 or (math.isnan(got) and math.isnan(o5))
        assert fast._last_o4 == ref._last_o4
        assert fast._last_sum == ref._last_sum
        if i % 5 and math.isfinite(o5):
            desired = float(rng.uniform(0.0, 2.0))
            ref.learn(desired, o5, 0.1)
            fast.learn(desired, got, 0.1)
    assert fast.weights == ref.weights
    assert ref.weights != list(params.output_weights)
