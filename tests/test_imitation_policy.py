"""The learned policy (``imitation``): its fit, its file, its causality.

The fit is checked on a policy whose answer is known (stiffness switching's own closed-loop
commands, learned from the same causal features the imitation of the limit reads); the file
round trip against the fitted network; the controller against the batch evaluation of the
policy; causality by changing the floor's future.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from mreseat_control.imitation.controller import ImitationController
from mreseat_control.imitation.features import ImitationFeatures
from mreseat_control.imitation.network import fit_network
from mreseat_control.imitation.policy import (
    ImitationPolicy,
    default_policy_path,
    load_policy,
    save_policy,
)
from mreseat_control.registry import make_controller
from mreseat_core.errors import ConfigError, ParameterError
from mreseat_core.interfaces import Measurement
from mreseat_plant.excitation.profiles import FloorExcitation, make_excitation
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.run import simulate


class _Labelled:
    """Runs ``inner`` in the loop and records the features beside its commands."""

    def __init__(self, inner: object, features: ImitationFeatures) -> None:
        self.name = "labelled"
        self.inner = inner
        self.features = features
        self.rows: list[np.ndarray] = []
        self.commands: list[float] = []

    def reset(self) -> None:
        self.inner.reset()  # type: ignore[attr-defined]
        self.features.reset()

    def step(self, m: Measurement, dt_s: float) -> float:
        self.rows.append(self.features.update(m, dt_s).copy())
        command = float(self.inner.step(m, dt_s))  # type: ignore[attr-defined]
        self.commands.append(command)
        return command


@pytest.fixture(scope="module")
def features() -> ImitationFeatures:
    return ImitationFeatures()


def _switching_pairs(features: ImitationFeatures, seed: int, duration_s: float
                     ) -> tuple[np.ndarray, np.ndarray]:
    inner = make_controller("stiffness-switching", signal="mre", high_current_a=2.0)
    rec = _Labelled(inner, features)
    simulate(make_excitation("noise", duration_s, 1000.0, seed), rec, SimulationConfig(),
             engine="step")
    return np.asarray(rec.rows), np.asarray(rec.commands) / 2.0


def _seat_rule(features: ImitationFeatures, rows: np.ndarray) -> np.ndarray:
    """Stiffness switching's rule on the observer's seat-floor deflection: on while
    ``q_seat dq_seat > 0`` (1), else off (0)."""
    q, dq = features.names.index("q_seat"), features.names.index("dq_seat")
    return (rows[:, q] * rows[:, dq] > 0.0).astype(float)


def _observer_columns(features: ImitationFeatures) -> list[int]:
    return [i for i, n in enumerate(features.names) if n.startswith(("q_", "dq_"))]


@pytest.fixture(scope="module")
def switching_fit(features: ImitationFeatures) -> tuple[ImitationPolicy, np.ndarray]:
    """A network fitted to the seat rule on the 12 observer states of a 3 s closed loop."""
    x, _ = _switching_pairs(features, 0, 3.0)
    cols = _observer_columns(features)
    fit = fit_network(x[50:, cols], _seat_rule(features, x[50:]), hidden=8, l2=1e-3, seed=0,
                      max_iter=300)
    names = tuple(features.names[i] for i in cols)
    return ImitationPolicy(fit.network, names, output="on-off"), x


def test_fit_reproduces_a_known_policy_on_a_new_record(
        features: ImitationFeatures, switching_fit: tuple[ImitationPolicy, np.ndarray]) -> None:
    """A nonlinear rule of the features (the sign of a product of two of them, which no
    single feature gives) relearnt from its own pairs: > 95 % agreement on another seed's
    record the fit never saw."""
    policy, _ = switching_fit
    x_new, _ = _switching_pairs(features, 7, 1.5)
    labels = _seat_rule(features, x_new[50:])
    agree = np.mean((policy.currents_a(x_new[50:, _observer_columns(features)]) > 1.0)
                    == (labels > 0.5))
    assert 0.3 < np.mean(labels) < 0.7  # both decisions occur
    assert agree > 0.95


def test_fit_is_reproducible_from_its_seed(switching_fit: tuple[ImitationPolicy, np.ndarray]
                                           ) -> None:
    _, x = switching_fit
    y = (x[:, 0] > 0).astype(float)
    a = fit_network(x[:400], y[:400], hidden=3, seed=4, max_iter=30).network
    b = fit_network(x[:400], y[:400], hidden=3, seed=4, max_iter=30).network
    c = fit_network(x[:400], y[:400], hidden=3, seed=5, max_iter=30).network
    assert np.array_equal(a.w1, b.w1)
    assert a.b_out == b.b_out
    assert not np.array_equal(a.w1, c.w1)


def _recording(update: Callable[[Measurement, float], np.ndarray], rows: list[np.ndarray]
               ) -> Callable[[Measurement, float], np.ndarray]:
    def recorded(m: Measurement, dt_s: float) -> np.ndarray:
        row = update(m, dt_s)
        rows.append(row.copy())
        return row

    return recorded


def test_saved_file_gives_the_fitted_model_and_the_controller_its_output(
        tmp_path: Path, features: ImitationFeatures,
        switching_fit: tuple[ImitationPolicy, np.ndarray]) -> None:
    fitted, x = switching_fit
    cols = _observer_columns(features)
    path = save_policy(tmp_path / "p.json", fitted)
    loaded = load_policy(path)
    assert loaded.feature_names == fitted.feature_names
    assert np.array_equal(loaded.network.share(x[:, cols]), fitted.network.share(x[:, cols]))
    # The controller, step by step in a closed loop, equals the batch policy on its features.
    for output in ("on-off", "continuous"):
        ctrl = ImitationController(path, output=output, features=features)
        rows: list[np.ndarray] = []
        features.update = _recording(features.update, rows)  # type: ignore[method-assign]
        try:
            result = simulate(make_excitation("bell412-noise", 0.3, 1000.0, 2), ctrl,
                              SimulationConfig(), engine="step")
        finally:
            del features.update
        batch = ImitationPolicy(loaded.network, loaded.feature_names,
                                output=output).currents_a(np.asarray(rows)[:, cols])
        assert np.allclose(result.command_current_a[:batch.size], batch, rtol=0.0, atol=1e-12)
        assert np.ptp(batch) > 0.0


def test_packaged_policy_runs_in_simulate_within_range(features: ImitationFeatures) -> None:
    policy = load_policy()
    assert default_policy_path().is_file()
    assert policy.training["records"]
    assert policy.training["fit_held_out"]
    controller = make_controller("imitation", features=features)  # through the registry
    result = simulate(make_excitation("noise", 0.5, 1000.0, 3), controller, SimulationConfig())
    commands = result.command_current_a[1:]
    assert np.all((commands >= 0.0) & (commands <= 2.0))
    assert policy.output == "continuous"  # the packaged recipe (docs/controllers.md)
    assert np.ptp(commands) > 1.0  # it pulses


def _with_future_changed(ex: FloorExcitation, k0: int) -> FloorExcitation:
    rng = np.random.default_rng(1)
    acc = ex.accel_m_per_s2.copy()
    acc[k0:] += rng.normal(0.0, 2.0, acc.size - k0)
    vel, disp = ex.velocity_m_per_s.copy(), ex.displacement_m.copy()
    vel[k0:] += 0.01
    disp[k0:] += 0.001
    return FloorExcitation(ex.name, ex.fs_hz, acc, vel, disp, ex.time_s)


def test_the_command_at_step_k_ignores_the_future_floor(features: ImitationFeatures) -> None:
    ex = make_excitation("bell412-noise", 0.4, 1000.0, 5)
    k0 = 250
    ctrl = ImitationController(output="continuous", features=features)
    a = simulate(ex, ctrl, SimulationConfig())
    b = simulate(_with_future_changed(ex, k0), ctrl, SimulationConfig())
    assert np.array_equal(a.command_current_a[:k0], b.command_current_a[:k0])
    assert not np.allclose(a.command_current_a[k0 + 1:], b.command_current_a[k0 + 1:])


def test_bad_files_are_refused_with_the_reason(tmp_path: Path) -> None:
    good = json.loads(default_policy_path().read_text(encoding="utf-8"))
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(ConfigError, match="not valid JSON"):
        load_policy(bad)
    with pytest.raises(ConfigError, match="cannot read"):
        load_policy(tmp_path / "missing.json")
    cases: list[tuple[str, object, str]] = [
        ("schema", "mreseat-psofnn", "schema='mreseat-psofnn'"),
        ("schema_version", 9, "schema_version=9"),
        ("feature_set", "other", "feature_set='other'"),
        ("output", "sometimes", "output='sometimes' is unknown"),
        ("feature_mean", [0.0, 1.0], "shapes"),
        ("output_bias", None, "output_bias|float"),
        ("feature_names", ["a"], "feature names"),
    ]
    for key, value, message in cases:
        doc = dict(good)
        doc[key] = value
        bad.write_text(json.dumps(doc), encoding="utf-8")
        with pytest.raises(ConfigError, match=message):
            load_policy(bad)
    doc = dict(good)
    del doc["hidden_weights"]
    bad.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(ConfigError, match="'hidden_weights' is missing"):
        load_policy(bad)
    doc = dict(good)
    doc["feature_scale"] = [0.0] * len(good["feature_scale"])
    bad.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(ConfigError, match="scales must be positive"):
        load_policy(bad)
    with pytest.raises(ParameterError, match="output='half'"):
        ImitationController(output="half")
    with pytest.raises(ParameterError, match="targets range"):
        fit_network(np.zeros((3, 2)), np.array([0.0, 2.0, 1.0]))


def test_fnn_design_matrix_is_the_reference_fnn_and_its_fit_recovers_known_weights() -> None:
    """The thesis FNN's output is linear in its layer-5 weights: the design matrix times the
    weights equals the layer-by-layer reference (Eq. 5-27), and the least-squares fit
    recovers weights from that FNN's own outputs."""
    from mreseat_control.fnn.parameters import FnnParameters, MembershipSets
    from mreseat_control.fnn.reference import evaluate_layers
    from mreseat_control.imitation.fnn_fit import fit_fnn_weights, fnn_design_matrix

    rng = np.random.default_rng(0)
    weights = (0.0, 0.3, 1.2, 0.5, 1.7, 0.9, 0.4)
    params = FnnParameters(0.3, 0.02, weights)
    a4 = np.r_[rng.normal(0.0, 0.5, 300), 1e3]  # the last one underflows every membership
    v_r = np.r_[rng.normal(0.0, 0.03, 300), -1e3]
    design = fnn_design_matrix(params, a4, v_r)
    sets = MembershipSets.from_parameters(params)
    reference = [evaluate_layers(sets, weights, x, y).output_a for x, y in zip(a4, v_r,
                                                                                 strict=True)]
    assert np.allclose(design @ np.array(weights), reference, rtol=0.0, atol=1e-12)
    fit = fit_fnn_weights(0.3, 0.02, a4, v_r, design @ np.array(weights))
    identifiable = [0, 1, 2, 4, 5, 6]  # ZO's centre is 0 A: its weight never acts
    assert np.allclose(np.array(fit.params.output_weights)[identifiable],
                       np.array(weights)[identifiable], rtol=0.0, atol=1e-4)


def test_train_cli_refuses_bad_usage_with_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    from mreseat.cli import main

    assert main(["train", "imitation", "--jobs", "0"]) == 2
    assert "--jobs=0" in capsys.readouterr().err
    assert main(["train", "imitation", "--dagger-rounds", "-1"]) == 2
    assert "dagger_rounds=-1" in capsys.readouterr().err


def test_dagger_relabels_with_an_optimum_from_the_policys_own_state(
        features: ImitationFeatures) -> None:
    """One re-solve over a whole 0.3 s record from the state the policy starts in: the
    labels, replayed through ``simulate``, beat the policy's own closed loop (the re-solve
    optimises the real objective from the real state), and label every step in 0-2 A."""
    from mreseat_control.bound import TrajectoryController
    from mreseat_control.evaluation.cases import EvaluationCase
    from mreseat_control.imitation.dagger import dagger_pairs
    from mreseat_iso2631.digital import apply_weighting

    def head_aw(controller: object) -> float:
        run = simulate(ex, controller, SimulationConfig())  # type: ignore[arg-type]
        return float(np.sqrt(np.mean(apply_weighting(run.head_accel_m_per_s2, 1000.0) ** 2)))

    case = EvaluationCase("noise short", "noise", 0.3, (4,), False)
    pairs = dagger_pairs(case, 4, load_policy(), resolve_every_s=0.3, horizon_s=0.3,
                         max_iter=25)
    ex = case.build_excitation(4)
    assert pairs.features.shape == (ex.n_samples - 1, 42)
    assert np.all((pairs.currents_a >= 0.0) & (pairs.currents_a <= 2.0))
    own = ImitationController(features=features)
    assert head_aw(TrajectoryController(pairs.currents_a)) < head_aw(own)
