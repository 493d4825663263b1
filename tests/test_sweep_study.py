"""Study files: validation before anything runs, grid / list / Latin-hypercube cases, builders."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from mreseat_core.errors import ConfigError
from mreseat_plant.excitation.profiles import make_excitation
from mreseat_plant.models.human import HumanParameters
from mreseat_plant.simulation.config import SimulationConfig, default_plant_for
from mreseat_study.build import build_excitation, build_plant, occupant_parameters
from mreseat_study.cases import generate_cases
from mreseat_study.schema import load_study, parse_study

ROOT = Path(__file__).resolve().parents[1]
HEAD = {"schema": "mreseat-study", "schema_version": 1}


def _parse(doc: dict[str, object], tmp_path: Path | None = None) -> object:
    if tmp_path is None:
        return parse_study({**HEAD, **doc})
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({**HEAD, **doc}))
    return load_study(path)


@pytest.mark.parametrize(("doc", "message"), [
    ({"axes": {"controller": ["skyhook", "no-such"]}},
     r"axes.controller\[1\]: 'no-such' is unknown; expected one of \['passive'"),
    ({"axes": {"occupant_mass": [60.0]}}, "axes.occupant_mass: 'occupant_mass' is not a study "
     "parameter; expected one of"),
    ({"fixed": {"occupant_mass_kg": -3.0}}, "fixed.occupant_mass_kg: -3.0 is out of range; "
     "expected 10 to 300"),
    ({"fixed": {"seed": "one"}}, "fixed.seed: 'one' is not an integer"),
    ({"sampling": "random"}, r"sampling: 'random' is unknown; expected one of \['grid', "
     r"'list', 'lhs'\]"),
    ({"controller_options": {"skyhook": {"gain": 2}}}, "controller_options.skyhook.gain: "
     "controller 'skyhook' takes no option 'gain'; expected one of"),
    ({"fixed": {"occupant_file": "missing.yaml"}}, "fixed.occupant_file: file .*missing.yaml' "
     "does not exist"),
    ({"fixed": {"excitation": "csv"}}, "excitation: 'csv' needs a floor_csv file"),
    ({"sampling": "lhs", "lhs": {"n": 4, "box": {"controller": [0, 1]}}},
     "lhs.box.controller: 'controller' cannot span a box"),
    ({"colour": "red"}, "colour: unknown key"),
])
def test_invalid_studies_name_the_key_and_the_allowed_values(
        doc: dict[str, object], message: str, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=message):
        _parse(doc, tmp_path)


def test_an_invalid_occupant_file_fails_at_load_time_not_in_a_run(tmp_path: Path) -> None:
    (tmp_path / "heavy.yaml").write_text("human:\n  m1_kg: heavy\n")
    with pytest.raises(ConfigError, match=r"axes\.occupant_file\[0\]: .*m1_kg='heavy' is not a"):
        _parse({"axes": {"occupant_file": ["heavy.yaml"]}}, tmp_path)
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ConfigError, match=r"controller_options\.psofnn"):
        _parse({"axes": {"controller": ["psofnn"]},
                "controller_options": {"psofnn": {"parameters_path": "bad.json"}}}, tmp_path)


def test_grid_adds_the_passive_baseline_and_ids_follow_the_inputs() -> None:
    study = _parse({"axes": {"controller": ["skyhook"], "seed": [0, 1]},
                    "fixed": {"duration_s": 2.0}})
    cases = generate_cases(study)  # type: ignore[arg-type]
    assert [(c.values["controller"], c.values["seed"]) for c in cases] == [
        ("passive", 0), ("passive", 1), ("skyhook", 0), ("skyhook", 1)]
    assert len({c.case_id for c in cases}) == 4
    again = generate_cases(_parse({"axes": {"seed": [1, 0], "controller": ["skyhook"]},
                                   "fixed": {"duration_s": 2.0}}))  # type: ignore[arg-type]
    assert {c.case_id for c in again} == {c.case_id for c in cases}  # order-free identity
    no_base = _parse({"axes": {"controller": ["skyhook"]}, "baseline": False})
    assert [c.values["controller"] for c in generate_cases(no_base)] == ["skyhook"]  # type: ignore[arg-type]


def test_latin_hypercube_is_seeded_and_has_one_point_per_stratum() -> None:
    doc = {"sampling": "lhs", "axes": {"controller": ["passive"]},
           "lhs": {"n": 10, "seed": 7, "box": {"occupant_mass_kg": [50.0, 100.0],
                                               "rotor_speed_scale": [0.95, 1.05]}}}
    cases = generate_cases(_parse(doc))  # type: ignore[arg-type]
    again = generate_cases(_parse(doc))  # type: ignore[arg-type]
    assert [c.case_id for c in cases] == [c.case_id for c in again]
    mass = np.array([c.values["occupant_mass_kg"] for c in cases], dtype=float)
    speed = np.array([c.values["rotor_speed_scale"] for c in cases], dtype=float)
    assert sorted(np.floor((mass - 50.0) / 5.0).astype(int)) == list(range(10))
    assert sorted(np.floor((speed - 0.95) / 0.01).astype(int)) == list(range(10))
    other = generate_cases(_parse({**doc, "lhs": {**doc["lhs"], "seed": 8}}))  # type: ignore[dict-item]
    assert other[0].values["occupant_mass_kg"] != cases[0].values["occupant_mass_kg"]


def test_list_cases_and_the_builders_default_to_what_simulate_ran() -> None:
    study = _parse({"sampling": "list", "fixed": {"duration_s": 2.0},
                    "cases": [{"controller": "skyhook"}, {"occupant_mass_kg": 121.34}]})
    cases = generate_cases(study)  # type: ignore[arg-type]
    exc = build_excitation(cases[0].values)
    ref = make_excitation("bell412-noise", 2.0, 1000.0, 0)
    assert np.array_equal(exc.accel_m_per_s2, ref.accel_m_per_s2)
    config = SimulationConfig()
    assert build_plant(cases[0].values, config) is default_plant_for(config, 1e-3)
    # occupant mass: every mass scaled by mass / 60.67 kg, stiffness and damping kept (the
    # project's one reading, HumanParameters.scaled_to_mass): lower body resonances
    human = occupant_parameters(cases[1].values)
    assert human.total_mass_kg == pytest.approx(121.34)
    base = HumanParameters()
    assert human.m1_kg == pytest.approx(2.0 * base.m1_kg)
    assert human.k1_n_per_m == base.k1_n_per_m
    assert human.c4_n_s_per_m == base.c4_n_s_per_m
    # rotor speed: the 1/rev harmonic moves to 1.05 x 5.4 Hz (spectral peak of the record)
    fast = build_excitation({"excitation": "bell412", "rotor_speed_scale": 1.05,
                             "duration_s": 20.0, "fs_hz": 1000.0})
    spectrum = np.abs(np.fft.rfft(fast.accel_m_per_s2))
    freqs = np.fft.rfftfreq(fast.n_samples, 1e-3)
    low = freqs < 8.0
    assert freqs[low][np.argmax(spectrum[low])] == pytest.approx(5.67, abs=0.05)


def test_the_built_in_studies_load() -> None:
    sizes = {}
    for name in ("smoke", "thesis", "population", "springs"):
        study = load_study(ROOT / "studies" / f"{name}.yaml")
        sizes[name] = len(generate_cases(study))
    assert sizes["smoke"] <= 50
    assert sizes["population"] >= 6 * 3 * 3 * 2


def test_offline_controllers_are_tuned_on_the_case_own_seat() -> None:
    from mreseat_control.best_constant import find_best_constant_current
    from mreseat_study.build import build_inputs

    values = {"excitation": "noise", "duration_s": 1.5, "controller": "best-constant",
              "occupant_mass_kg": 100.0, "parallel_stiffness_n_per_m": 20000.0}
    inputs = build_inputs(values)
    assert inputs.plant is not default_plant_for(inputs.config, 1e-3)
    result = inputs.controller.result  # type: ignore[attr-defined]
    assert inputs.controller.constant_current_a == result.current_a  # type: ignore[attr-defined]
    # its grid (0..2 A, 21 points) was simulated on the case's seat, not on the default one
    own = find_best_constant_current(inputs.excitation, inputs.config, n_grid=5, refine=False,
                                     plant=inputs.plant)
    default = find_best_constant_current(inputs.excitation, inputs.config, n_grid=5,
                                         refine=False)
    assert list(result.grid_value[::5]) == list(own.grid_value)
    assert not np.allclose(own.grid_value, default.grid_value, rtol=1e-3)



def test_a_causal_law_is_not_told_the_cases_occupant_an_offline_one_tunes_on_it(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The population study's occupants are held out from the causal laws, as the
    evaluation's are: the law runs its own (Table 2.1) model and estimates the occupant."""
    from mreseat_control.clipped_optimal import ClippedOptimalController
    from mreseat_study import build
    from mreseat_study.build import build_inputs, law_plant

    heavy = {"excitation": "bell412-noise", "duration_s": 1.0, "occupant_mass_kg": 98.0}
    config = SimulationConfig()
    default = default_plant_for(config, 1e-3)
    assert law_plant(heavy, config) is None  # the default seat: the law builds its own
    law = build_inputs({**heavy, "controller": "clipped-optimal"}).controller
    assert isinstance(law, ClippedOptimalController)
    assert law.occupant_estimator is not None
    assert law.model.plant is default  # Table 2.1, not 98 kg

    def table_2_1_plus_seat(plant: object) -> float:
        return float(sum(plant.model.mass_kg))  # type: ignore[attr-defined]

    given: dict[str, dict[str, object]] = {}
    monkeypatch.setattr(build, "make_controller",
                        lambda name, **opts: given.setdefault(name, opts))
    inputs = build_inputs({**heavy, "controller": "best-constant"})
    assert given["best-constant"]["plant"] is inputs.plant  # offline: the case's own seat
    assert table_2_1_plus_seat(inputs.plant) == pytest.approx(
        table_2_1_plus_seat(default) + 98.0 - HumanParameters().total_mass_kg)
    # another seat: the causal law gets it, with the nominal occupant
    stiff = {**heavy, "series_stiffness_n_per_m": 60000.0, "controller": "clipped-optimal"}
    build_inputs(stiff)
    seat_only = given["clipped-optimal"]["plant"]
    assert table_2_1_plus_seat(seat_only) == pytest.approx(table_2_1_plus_seat(default))
    assert seat_only is not default
