"""Tests of the PSO-FNN controller: parameter file, online learning (Eqs 5-28..5-31)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from mreseat_control.dominant_frequency import EstimatorParameters
from mreseat_control.fnn.parameters import FnnParameters
from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_control.psofnn.controller import PsoFnnController
from mreseat_control.psofnn.parameters import (
    PSOFNN_SCHEMA_VERSION,
    PsoFnnParameters,
    load_parameters,
    save_parameters,
)
from mreseat_core.errors import ConfigError
from mreseat_core.interfaces import Measurement


class ConstMap:
    def __init__(self, current_a: float) -> None:
        self.value = current_a

    def current_a(self, freq_hz: float) -> float:
        return self.value


def meas(t: float, floor: float, head: float, vr: float) -> Measurement:
    return Measurement(time_s=t, head_accel_m_per_s2=head, seat_accel_m_per_s2=0.0,
                       floor_accel_m_per_s2=floor, seat_velocity_m_per_s=0.0,
                       floor_velocity_m_per_s=0.0, relative_velocity_m_per_s=vr,
                       mre_deflection_m=0.0, coil_current_a=0.0)


def test_save_load_round_trip(tmp_path: Path) -> None:
    params = PsoFnnParameters(
        fnn=FnnParameters(alpha_m_per_s2=1.25, beta_m_per_s=0.0375,
                          output_weights=(1.0, 0.9, 1.1, 1.0, 1.0, 0.8, 1.2)),
        learning_rate=0.1, training={"seed": 3, "excitation": "bell412-noise"})
    path = save_parameters(tmp_path / "p.json", params)
    data = json.loads(path.read_text())
    assert data["schema_version"] == PSOFNN_SCHEMA_VERSION
    assert load_parameters(path) == params


def test_load_rejects_bad_files(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"schema": "mreseat-psofnn", "schema_version": 99}))
    with pytest.raises(ConfigError, match="schema_version=99 is not supported"):
        load_parameters(bad)
    bad.write_text(json.dumps({"schema": "mreseat-psofnn", "schema_version": 1}))
    with pytest.raises(ConfigError, match="missing key 'alpha_m_per_s2'"):
        load_parameters(bad)
    bad.write_text("{not json")
    with pytest.raises(ConfigError, match="not valid JSON"):
        load_parameters(bad)
    with pytest.raises(ConfigError, match="cannot read"):
        load_parameters(tmp_path / "missing.json")


def test_default_parameters_load() -> None:
    params = load_parameters()
    assert params.fnn.alpha_m_per_s2 > 0
    assert params.learning_rate == pytest.approx(0.1)  # eta, thesis section 5.5.1


def test_online_learning_moves_output_to_desired_current() -> None:
    """With a constant desired current d, back-propagation (eta = 0.1) drives the command to d;
    without learning the command is the plain FLC output."""
    dt = 1e-3
    d = 1.6
    params = PsoFnnParameters()
    learner = PsoFnnController(params, ConstMap(d), estimator=EstimatorParameters(weighting=None))
    plain = PsoFnnController(params, ConstMap(d), learning=False,
                             estimator=EstimatorParameters(weighting=None))
    learner.reset()
    plain.reset()
    out_l, out_p = [], []
    for i in range(3000):
        t = i * dt
        m = meas(t, math.sin(2 * math.pi * 6 * t), -0.8 + 0.2 * math.sin(2 * math.pi * 6 * t),
                 -0.05)
        out_l.append(learner.step(m, dt))
        out_p.append(plain.step(m, dt))
    assert learner.desired_current_a == pytest.approx(d)
    assert abs(out_l[-1] - d) < 0.05
    assert abs(out_p[-1] - d) > 0.3  # the FLC alone sits elsewhere
    assert out_l[:100] == out_p[:100]  # no learning before the first frequency estimate
    learner.reset()
    assert learner.fnn.weights == list(params.fnn.output_weights)


def test_packaged_parameters_are_reproduced_by_training() -> None:
    """mreseat_control/data/psofnn_default.json is what `mreseat train psofnn` (seed 0, the
    defaults recorded in the file) produces."""
    from mreseat_control.psofnn.training import TrainingOptions, train_psofnn

    packaged = load_parameters()
    t = packaged.training
    opts = TrainingOptions(excitation=t["excitation"], seed=t["seed"], window_s=t["window_s"],
                           record_duration_s=t["record_duration_s"])
    assert opts.pso.n_particles == t["n_particles"] == 50
    assert opts.pso.n_iterations == t["n_iterations"]
    trained = train_psofnn(opts)
    assert trained.fnn.alpha_m_per_s2 == pytest.approx(packaged.fnn.alpha_m_per_s2, rel=1e-12)
    assert trained.fnn.beta_m_per_s == pytest.approx(packaged.fnn.beta_m_per_s, rel=1e-12)


def _reference_step(ctrl: PsoFnnController, m: Measurement, dt_s: float) -> float:
    """PsoFnnController.step as first written: the layer-by-layer reference ``raw_output``,
    estimator, ``learn`` (what the fast kernel must reproduce bit for bit)."""
    o5 = ctrl.fnn.raw_output(m.head_accel_m_per_s2, m.relative_velocity_m_per_s)
    if ctrl.learning:
        f = ctrl.estimator.update(m.floor_accel_m_per_s2, dt_s)
        if f is not None:
            if f != ctrl._freq_seen:
                ctrl._freq_seen = f
                ctrl._desired_a = float(ctrl.best_current_map.current_a(f))
            ctrl.fnn.learn(ctrl._desired_a, o5, ctrl.params.learning_rate)
    return min(max(o5, 0.0), 2.0)


def _loop_inputs(params: PsoFnnParameters, *, floor_seed: int, seed: int
                 ) -> tuple[list[float], list[float], list[float]]:
    """2 s of Bell-412 + noise floor acceleration and random FNN inputs (a4, v_r) around
    the trained scaling factors: what a closed loop feeds the controller, without a plant."""
    import numpy as np

    from mreseat_plant.excitation.profiles import make_excitation

    floor = make_excitation("bell412-noise", 2.0, 1000.0, floor_seed).accel_m_per_s2.tolist()
    rng = np.random.default_rng(seed)
    a4 = rng.normal(0.0, 0.5 * params.fnn.alpha_m_per_s2, len(floor)).tolist()
    vr = rng.normal(0.0, 0.5 * params.fnn.beta_m_per_s, len(floor)).tolist()
    return floor, a4, vr


@pytest.mark.parametrize("learning", [True, False])
def test_step_equals_reference_raw_output_and_learn(learning: bool) -> None:
    """step() (fast kernels, prewarmed estimator) == raw_output + learn, to the last bit:
    every command, the final weights and the desired current; also across reset(), which
    replaces the weight list the kernels update, and for far-out and numpy inputs."""
    import numpy as np

    dt = 1e-3
    params = PsoFnnParameters()
    floor, a4, vr = _loop_inputs(params, floor_seed=3, seed=7)
    a4[500] = 1e6  # memberships underflow: the reference fallback inside step()
    vr[700] = -40.0
    fast = PsoFnnController(params, learning=learning)
    ref = PsoFnnController(params, fast.best_current_map, learning=learning)
    fast.prewarm(dt)
    for run in range(2):
        fast.reset()
        ref.reset()
        got, want = [], []
        for i, (a0, a, v) in enumerate(zip(floor, a4, vr, strict=True)):
            m = meas(i * dt, a0, np.float64(a) if i % 7 == 0 else a, v)
            got.append(fast.step(m, dt))
            want.append(_reference_step(ref, m, dt))
        assert got == want, f"run {run}"
        assert fast.fnn.weights == ref.fnn.weights
        assert all(type(w) is float for w in fast.fnn.weights)
        assert all(0.0 <= c <= COIL_MAX_CURRENT_A for c in got)
        assert fast.desired_current_a == ref.desired_current_a
    moved = fast.fnn.weights != list(params.fnn.output_weights)
    assert moved is learning  # learning really ran (or really did not)
    assert len(set(got)) > 100  # a non-trivial command sequence


@pytest.mark.parametrize("learning", [True, False])
def test_split_command_then_finish_step_equals_step(learning: bool) -> None:
    """command() + finish_step() (what the controller node runs around its publish) equal
    step() to the last bit: every command, the final weights, the desired current; also
    when finish_step is skipped (the next command finishes the pending step first) and
    across reset()."""
    from mreseat_core.interfaces import SplitStepController

    dt = 1e-3
    params = PsoFnnParameters()
    floor, a4, vr = _loop_inputs(params, floor_seed=5, seed=9)
    a4[300] = 1e6  # memberships underflow
    whole = PsoFnnController(params, learning=learning)
    split = PsoFnnController(params, whole.best_current_map, learning=learning)
    assert isinstance(split, SplitStepController)
    whole.prewarm(dt)
    for run in range(2):
        whole.reset()
        split.reset()
        got, want = [], []
        for i, (a0, a, v) in enumerate(zip(floor, a4, vr, strict=True)):
            m = meas(i * dt, a0, a, v)
            want.append(whole.step(m, dt))
            got.append(split.command(m, dt))
            if i % 11:  # every 11th step the next command() finishes it instead
                split.finish_step()
                split.finish_step()  # a second call is a no-op
        split.finish_step()
        assert got == want, f"run {run}"
        assert split.fnn.weights == whole.fnn.weights
        assert split.desired_current_a == whole.desired_current_a
    assert (split.fnn.weights != list(params.fnn.output_weights)) is learning
