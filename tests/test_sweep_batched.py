"""The sweep's vectorised batch path: the same rows as one case at a time, bit for bit.

``simulate_cases`` steps cases with their own floors (seeds, rotor speeds) and plants
(occupant masses) side by side; it is compared with the lean engine of each case to the last
bit, then ``run_batch`` with and without batching on a small study holding batched cases
(stiffness switching), cases that fall back (skyhook runs on the switching engine, the
scheduled law has no vectorised form) and a case whose metrics fail (a real fault: its
``discard_s`` leaves no sample). The grouping rules are unit-tested on their own.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from mreseat_control.skyhook import SkyhookController
from mreseat_control.stiffness_switching import StiffnessSwitchingController
from mreseat_core.errors import SimulationError
from mreseat_plant.simulation.batch_cases import simulate_cases
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.run import simulate
from mreseat_study.batched import MIN_GROUP_CASES, group_cap, group_hint, plan_groups
from mreseat_study.build import build_excitation, build_plant
from mreseat_study.cases import Case, generate_cases
from mreseat_study.engine import make_batches
from mreseat_study.run_case import run_batch
from mreseat_study.schema import load_study

FIELDS = ("states", "accel_m_per_s2", "mre_strain", "mre_force_n", "command_current_a",
          "coil_current_a", "mre_freq_hz")


def _inputs(values: list[dict[str, object]], config: SimulationConfig) -> tuple[list, list]:
    excitations = [build_excitation(v) for v in values]
    plants = [build_plant(v, config) for v in values]
    return excitations, plants


@pytest.mark.parametrize(("law", "delay"), [
    (StiffnessSwitchingController(), 0),
    (StiffnessSwitchingController(signal="mre", high_current_a=1.3), 1),
    (SkyhookController(), 2)])
def test_simulate_cases_is_the_lean_engine_of_each_case_to_the_last_bit(
        law: StiffnessSwitchingController | SkyhookController, delay: int) -> None:
    config = SimulationConfig(control_delay_steps=delay, initial_current_a=0.4)
    values: list[dict[str, object]] = [
        {"excitation": "bell412-noise", "duration_s": 1.0, "seed": s,
         "rotor_speed_scale": r, "occupant_mass_kg": m}
        for s, r, m in ((0, 1.0, 50.0), (1, 0.95, 100.0), (2, 1.05, 50.0))]
    excitations, plants = _inputs(values, config)
    batched = simulate_cases(excitations, plants, law.batch_controller(3), config,
                             controller_names=[law.name] * 3)
    assert plants[0] is plants[2]
    assert plants[0] is not plants[1]
    for exc, plant, got in zip(excitations, plants, batched, strict=True):
        want = simulate(exc, law, config, plant=plant, engine="lean")
        assert got.engine == want.engine == "lean"
        assert got.controller == want.controller
        for name in ("displacement_m", "velocity_m_per_s", *FIELDS[1:]):
            np.testing.assert_array_equal(getattr(got, name), getattr(want, name), name)
        assert len(np.unique(got.coil_current_a)) >= 2  # it switched


def _study(tmp_path: Path) -> list[Case]:
    doc = {"schema": "mreseat-study", "schema_version": 1, "name": "batched",
           "sampling": "list", "fixed": {"excitation": "bell412-noise", "duration_s": 1.5},
           "cases": [
               {"controller": "stiffness-switching", "occupant_mass_kg": 50.0, "seed": 0},
               {"controller": "skyhook", "occupant_mass_kg": 50.0, "seed": 0},
               {"controller": "stiffness-switching", "occupant_mass_kg": 100.0, "seed": 1,
                "rotor_speed_scale": 1.05},
               {"controller": "scheduled", "occupant_mass_kg": 100.0, "seed": 1},
               {"controller": "stiffness-switching", "occupant_mass_kg": 75.0, "seed": 2,
                "discard_s": 1.5},
               {"controller": "stiffness-switching", "occupant_mass_kg": 75.0, "seed": 2}]}
    path = tmp_path / "batched.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return generate_cases(load_study(path))


def _same(a: object, b: object) -> bool:
    return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a)
                      and math.isnan(b))


def test_batched_table_equals_the_one_case_at_a_time_table_bit_for_bit(
        tmp_path: Path) -> None:
    cases = _study(tmp_path)
    one_by_one = run_batch(cases, "v", "sha", batched=False)
    # groups from 2 cases (the default, MIN_GROUP_CASES, needs 10: where batching is faster)
    batched = run_batch(cases, "v", "sha", batched=True, min_group=2)
    assert [r["case_index"] for r in batched] == list(range(6))
    for want, got in zip(one_by_one, batched, strict=True):
        assert list(got) == list(want)  # every column, in the same order
        for name, value in want.items():
            if name != "run_time_s":
                assert _same(got[name], value), (want["case_index"], name)
    status = [r["status"] for r in batched]
    assert status == ["ok", "ok", "ok", "ok", "failed", "ok"]
    assert "discard_s" in str(batched[4]["error"])
    assert batched[4]["attempts"] == 2
    # the three stiffness-switching cases that ran together share the group's time per case;
    # the fallbacks (skyhook: switching engine; scheduled; the failed case) have their own
    shared = {batched[i]["run_time_s"] for i in (0, 2, 5)}
    assert len(shared) == 1
    assert batched[1]["engine"] == "switching"
    assert batched[1]["run_time_s"] not in shared
    assert {batched[i]["engine"] for i in (0, 2, 5)} == {"lean"}


def test_grouping_keeps_controllers_options_and_lengths_apart(tmp_path: Path) -> None:
    cases = _study(tmp_path)
    ss = group_hint(cases[0])
    assert ss is not None
    assert group_hint(cases[2]) == ss == group_hint(cases[5])
    assert group_hint(cases[3]) is None  # scheduled: no vectorised form
    assert group_hint(cases[1]) not in (None, ss)  # skyhook: its own group
    other = Case(index=9, values={**cases[0].values, "duration_s": 2.0},
                 controller_options={}, case_id="x", input_sha256="x")
    tuned = Case(index=10, values={**cases[0].values}, controller_options={"high_current_a": 1.0},
                 case_id="y", input_sha256="y")
    assert group_hint(other) != ss
    assert group_hint(tuned) != ss
    bound = Case(index=11, values={**cases[0].values, "controller": "bound"},
                 controller_options={}, case_id="z", input_sha256="z")
    assert group_hint(bound) is None  # tunes itself on the case's record
    groups, singles = plan_groups([cases[0], cases[1], cases[3], cases[5], other], 2)
    assert [[c.index for c in g] for g in groups] == [[0, 5]]
    assert sorted(c.index for c in singles) == [1, 3, 9]
    groups, singles = plan_groups(cases, 4)  # 4 stiffness-switching cases, one group
    assert [[c.index for c in g] for g in groups] == [[0, 2, 4, 5]]
    assert plan_groups(cases)[0] == []  # the default needs MIN_GROUP_CASES
    assert MIN_GROUP_CASES > 4
    # make_batches puts a group of >= MIN_GROUP_CASES into tasks of its own, one share per
    # worker (at least batch_size each); the other cases keep study order in batch_size
    many = [Case(index=i, values={**cases[0].values, "seed": i}, controller_options={},
                 case_id=str(i), input_sha256=str(i)) for i in range(12)]
    others = [Case(index=12 + i, values=dict(c.values), controller_options={},
                   case_id=f"o{i}", input_sha256=f"o{i}") for i, c in enumerate(cases[1:4:2])]
    mixed = [others[0], *many[:6], others[1], *many[6:]]
    tasks = [[c.index for c in b.cases]
             for b in make_batches(mixed, 4, batched=True, workers=2)]
    assert tasks == [list(range(6)), list(range(6, 12)), [12, 13]]
    assert [len(b.cases) for b in make_batches(mixed, 4)] == [4, 4, 4, 2]
    assert [len(b.cases) for b in make_batches(many[:8], 4, batched=True)] == [4, 4]
    # long records make smaller groups (memory): 600 s runs never run together
    long = [Case(index=i, values={**c.values, "duration_s": 600.0}, controller_options={},
                 case_id=c.case_id, input_sha256=c.case_id) for i, c in enumerate(many)]
    assert group_cap(many[0]) == 64
    assert group_cap(long[0]) == 1
    assert plan_groups(long, 2) == ([], long)
    assert [len(b.cases) for b in make_batches(long, 4, batched=True, workers=2)] == [4, 4, 4]


class _NanAt:
    """A vectorised law that commands NaN to one plant at one sample (a broken controller)."""

    name = "nan-at"

    def __init__(self, sample: int) -> None:
        self.sample = sample
        self.k = 0

    def reset(self) -> None:
        self.k = 0

    def step(self, measurement: object, dt_s: float) -> np.ndarray:
        command = np.full(2, 0.5)
        if self.k == self.sample:
            command[1] = np.nan
        self.k += 1
        return command


def test_a_non_finite_command_stops_the_batch_with_the_sample_named() -> None:
    config = SimulationConfig()
    values: list[dict[str, object]] = [{"excitation": "noise", "duration_s": 0.2, "seed": s}
                                       for s in (0, 1)]
    excitations, plants = _inputs(values, config)
    with np.errstate(invalid="ignore"), pytest.raises(SimulationError, match="sample 40 is not"):
        simulate_cases(excitations, plants, _NanAt(40), config, controller_names=["x", "x"])
