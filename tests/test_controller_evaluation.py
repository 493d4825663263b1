"""The controller evaluation (issue 13, part 3): statistics, pairing, held-out cases, CLI."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from mreseat.cli import main
from mreseat_control.evaluation import cases as cases_module
from mreseat_control.evaluation import controllers as controllers_module
from mreseat_control.evaluation.cases import EvaluationCase, held_out_cases, tuning_cases
from mreseat_control.evaluation.controllers import PASSIVE, EvaluatedController
from mreseat_control.evaluation.run import run_evaluation
from mreseat_control.evaluation.statistics import (
    paired_reductions_pct,
    reduction_stats,
    share_of_limit,
    t_interval,
)
from mreseat_control.evaluation.summary import ROW_KEYS, evaluation_rows
from mreseat_control.passive import PassiveController
from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import BELL412_FREQS_HZ
from mreseat_plant.models.human import HEAD, LOWER_TORSO, UPPER_TORSO, VISCERA, HumanParameters
from mreseat_plant.simulation.config import default_plant_for
from mreseat_plant.simulation.metrics import compute_metrics
from mreseat_plant.simulation.run import simulate

PASSIVE_ROW = EvaluatedController(PASSIVE, "passive", True, {"current_a": 0.0})
FAKE_PASSIVE = EvaluatedController("fake-passive", "passive", True, {"current_a": 0.0})
HIGH = EvaluatedController("passive-1A", "passive", True, {"current_a": 1.0})
SWITCHING = EvaluatedController("stiffness-switching", "stiffness-switching", True)
# The segment bound on a short grid: a real offline optimisation, cheap enough for a test.
SMALL_BOUND = EvaluatedController("bound", "bound", False, {"n_segments": 10, "max_iter": 3},
                                  costly=True)
TINY_BOUND = replace(SMALL_BOUND, options={"n_segments": 2, "max_iter": 2})
SHORT_NOISE = EvaluationCase("noise 1 s", "noise", 1.0, (0, 1, 2), False, "short")


def test_t_interval_against_the_closed_form() -> None:
    # x = 1..5: mean 3, s = sqrt(2.5); t(0.975, 4) = 2.776 (printed t tables, 3 decimals).
    mean, low, high = t_interval([1.0, 2.0, 3.0, 4.0, 5.0])
    half = 2.776 * math.sqrt(2.5) / math.sqrt(5.0)
    assert mean == 3.0
    assert low == pytest.approx(3.0 - half, abs=1e-3)
    assert high == pytest.approx(3.0 + half, abs=1e-3)
    # Two values: t(0.975, 1) = 12.706; one value: the point itself (a deterministic case).
    _, low2, high2 = t_interval([0.0, 2.0])
    assert high2 - 1.0 == pytest.approx(12.706 * math.sqrt(2.0) / math.sqrt(2.0), abs=1e-3)
    assert low2 == pytest.approx(2.0 - high2)
    assert t_interval([4.2]) == (4.2, 4.2, 4.2)


def test_paired_reductions_helps_and_shares_by_hand() -> None:
    passive, ctrl, limit = [0.10, 0.20, 0.40], [0.09, 0.19, 0.30], [0.05, 0.10, 0.20]
    assert paired_reductions_pct(passive, ctrl) == pytest.approx([10.0, 5.0, 25.0])
    stats = reduction_stats(passive, ctrl)
    assert stats.mean_pct == pytest.approx(40.0 / 3.0)
    assert stats.low_pct < 0.0 < stats.mean_pct  # s = 10.4 %: the interval holds 0
    assert not stats.helps
    assert not stats.harms
    assert share_of_limit(passive, ctrl, limit) == pytest.approx(0.12 / 0.35)
    assert share_of_limit(passive, passive, limit) == 0.0
    assert share_of_limit(passive, limit, limit) == 1.0
    assert share_of_limit(passive, ctrl, passive) is None  # the limit gains nothing
    with pytest.raises(ParameterError, match="expected two equal"):
        reduction_stats([0.1, 0.2], [0.1])


def _direct_aw(case: EvaluationCase, seed: int, current_a: float) -> float:
    run = simulate(case.build_excitation(seed), PassiveController(current_a), case.config())
    return float(compute_metrics(run).head_aw_m_s2)


def test_reductions_are_paired_on_the_same_seeds() -> None:
    table = (PASSIVE_ROW, FAKE_PASSIVE, HIGH, SMALL_BOUND)
    runs = run_evaluation([SHORT_NOISE], limit_seeds=1, controllers=table)
    rows = {r["controller"]: r for r in evaluation_rows([SHORT_NOISE], table, runs,
                                                         limit="bound")}
    fake = rows["fake-passive"]
    # A controller equal to passive gives exactly 0 % with a zero-width interval.
    assert fake["reduction_vs_passive_pct"] == 0.0
    assert fake["reduction_ci95_low_pct"] == fake["reduction_ci95_high_pct"] == 0.0
    assert fake["share_of_limit"] == 0.0
    assert not fake["helps"]
    assert not fake["harms"]
    # 1 A against 0 A, recomputed here record by record with simulate().
    direct = [100 * (_direct_aw(SHORT_NOISE, s, 0.0) - _direct_aw(SHORT_NOISE, s, 1.0))
              / _direct_aw(SHORT_NOISE, s, 0.0) for s in SHORT_NOISE.seeds]
    high = rows["passive-1A"]
    assert high["seeds"] == [0, 1, 2]
    assert high["limit_seeds"] == [0]
    assert high["reduction_vs_passive_pct"] == pytest.approx(float(np.mean(direct)), rel=1e-9)
    _, low, up = t_interval(direct)
    assert (high["reduction_ci95_low_pct"], high["reduction_ci95_high_pct"]) == pytest.approx(
        (low, up), rel=1e-9)
    # The limit reference ran on the limit seed only; its share of itself is 1.
    bound = rows["bound"]
    assert bound["seeds"] == [0]
    assert bound["share_of_limit"] == 1.0
    assert bound["causal"] is False
    assert bound["limit_reference"] == "bound"
    assert bound["passive_head_aw_m_s2"] == pytest.approx(_direct_aw(SHORT_NOISE, 0, 0.0),
                                                           rel=1e-9)


def test_process_pool_gives_the_same_runs() -> None:
    table = (PASSIVE_ROW, SWITCHING)
    case = replace(SHORT_NOISE, seeds=(0, 1))
    one = sorted(run_evaluation([case], controllers=table, jobs=1),
                 key=lambda r: (r.seed, r.controller))
    two = sorted(run_evaluation([case], controllers=table, jobs=2),
                 key=lambda r: (r.seed, r.controller))
    assert [(r.seed, r.controller, r.head_aw_m_s2) for r in one] == [
        (r.seed, r.controller, r.head_aw_m_s2) for r in two]


def _peak_freqs_hz(case: EvaluationCase) -> np.ndarray:
    """The largest spectral line within 2 Hz of each Table 5.1 harmonic (0.01 Hz bins)."""
    ex = replace(case, duration_s=100.0).build_excitation(0)
    spectrum = np.abs(np.fft.rfft(ex.accel_m_per_s2))
    freqs = np.fft.rfftfreq(ex.n_samples, ex.dt_s)
    return np.array([freqs[np.argmax(np.where(np.abs(freqs - f) < 2.0, spectrum, 0.0))]
                     for f in BELL412_FREQS_HZ])


def test_held_out_builders_produce_what_they_say() -> None:
    held = {c.name: c for c in held_out_cases()}
    tuning = {c.name: c for c in tuning_cases()}
    base = _peak_freqs_hz(tuning["bell412"])
    assert base == pytest.approx(BELL412_FREQS_HZ, abs=0.01)
    for name, factor in (("bell412 rotor +3 %", 1.03), ("bell412 rotor -3 %", 0.97)):
        assert _peak_freqs_hz(held[name]) / base == pytest.approx(factor, abs=0.01 / 5.4)
    rms = {n: float(np.std(held[n].build_excitation(0).accel_m_per_s2))
           for n in ("bell412 x0.5", "bell412 x2")}
    ref = float(np.std(tuning["bell412"].build_excitation(0).accel_m_per_s2))
    assert rms["bell412 x0.5"] / ref == pytest.approx(0.5)
    assert rms["bell412 x2"] / ref == 2.0
    # The 98 kg occupant: every Table 2.1 mass x 98 / 60.67, in the plant the case simulates.
    plant = default_plant_for(held["bell412-noise 98 kg"].config(), 1e-3)
    table21 = HumanParameters()
    for dof, mass in ((HEAD, table21.m4_kg), (UPPER_TORSO, table21.m3_kg),
                      (VISCERA, table21.m2_kg), (LOWER_TORSO, table21.m1_kg)):
        got = plant.model.mass_kg[plant.model.index(dof)]
        assert got == pytest.approx(mass * 98.0 / 60.67, rel=1e-12)
    assert table21.scaled_to_mass(98.0).total_mass_kg == pytest.approx(98.0, rel=1e-12)
    # Bumps of other durations: the floor moves for 0.4 s and 0.1 s.
    for name, length_s in (("bump 0.4 s", 0.4), ("bump 0.1 s", 0.1)):
        ex = held[name].build_excitation(0)
        moving = np.flatnonzero(ex.displacement_m != 0.0)
        assert (moving[-1] - moving[0] + 2) * ex.dt_s == pytest.approx(length_s, abs=2e-3)
    coil = held["bell412-noise lag"].config().coil
    assert coil is not None
    assert coil.time_constant_s == 0.02
    assert held["noise s100-109"].seeds == tuple(range(100, 110))
    assert all(c.held_out for c in held.values())
    assert not any(c.held_out for c in tuning.values())


def _short(case: EvaluationCase) -> EvaluationCase:
    return replace(case, duration_s=min(case.duration_s, 1.0))


def test_cli_json_is_one_document_with_typed_rows(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    # The real CLI path on shortened tuning cases and three controllers of the table.
    monkeypatch.setattr(cases_module, "tuning_cases",
                        lambda: tuple(_short(c) for c in tuning_cases()))
    monkeypatch.setattr(controllers_module, "EVALUATED_CONTROLLERS",
                        (PASSIVE_ROW, SWITCHING, TINY_BOUND))
    argv = ["compare-thesis", "--controllers", "--cases", "tuning", "--seeds", "2",
            "--limit-seeds", "1", "--jobs", "1"]
    assert main([*argv, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)  # exactly one document
    assert len(rows) == 5 * 3
    types = {"case": str, "controller": str, "causal": bool, "held_out": bool,
             "head_aw_m_s2": float, "reduction_vs_passive_pct": float}
    for row in rows:
        assert tuple(row) == ROW_KEYS
        for key, kind in types.items():
            assert isinstance(row[key], kind), (key, row[key])
        assert row["share_of_limit"] is None or isinstance(row["share_of_limit"], float)
        assert row["held_out"] is False
        assert row["limit_reference"] in ("limit", "bound")
        if row["controller"] == PASSIVE:
            assert row["share_of_limit"] in (0.0, None)
        if row["controller"] == "bound":
            assert row["share_of_limit"] in (1.0, None)
    noise = [r for r in rows if r["case"] == "noise"]
    assert noise[0]["seeds"] == [0, 1]
    assert noise[-1]["seeds"] == [0]
    for bad in (["--seeds", "0"], ["--seeds", "2", "--limit-seeds", "3"],
                ["--only", "no-such-law"]):
        assert main(["compare-thesis", "--controllers", *bad]) == 2
    capsys.readouterr()
    # --only: that row and the references (passive 0 A; the limit, not in this table: no share)
    assert main([*argv, "--only", SWITCHING.name, "--json"]) == 0
    only = json.loads(capsys.readouterr().out)
    assert {r["controller"] for r in only} == {PASSIVE, SWITCHING.name}
    assert [r for r in only if r["controller"] == SWITCHING.name] == [
        {**r, "share_of_limit": None, "share_of_bound": None}
        for r in rows if r["controller"] == SWITCHING.name]


def test_config_occupant_and_a_plant_of_another_occupant_are_refused() -> None:
    from mreseat_plant.simulation.config import SimulationConfig, plant_for

    heavy = SimulationConfig(occupant=HumanParameters().scaled_to_mass(98.0))
    default = default_plant_for(SimulationConfig(), 1e-3)
    with pytest.raises(ParameterError, match="carries another occupant"):
        plant_for(default, heavy, 1e-3)
    own = default_plant_for(heavy, 1e-3)
    assert plant_for(own, heavy, 1e-3) is own
    with pytest.raises(ParameterError, match="total_mass_kg"):
        HumanParameters().scaled_to_mass(0.0)
