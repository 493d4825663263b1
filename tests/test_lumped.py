"""The lumped-chain builder against closed forms and a second method (scipy.signal)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from mreseat_core.errors import ConfigError, ParameterError
from mreseat_plant.models.human import HumanParameters, human_model
from mreseat_plant.models.lumped import BASE, Element, LumpedModel
from mreseat_plant.models.seat import mre_seat_model, passive_seat_model


def one_dof(mass_kg: float = 10.0, k: float = 4000.0, c: float = 60.0) -> LumpedModel:
    return LumpedModel(("m",), (mass_kg,), (Element("kc", BASE, "m", k, c),))


def test_one_dof_base_excitation_closed_form() -> None:
    """|X/X0| = sqrt(k^2 + (c w)^2) / sqrt((k - m w^2)^2 + (c w)^2) (any vibration textbook)."""
    m, k, c = 10.0, 4000.0, 60.0
    freq = np.linspace(0.1, 20.0, 50)
    w = 2 * np.pi * freq
    expected = (k + 1j * w * c) / (k - m * w**2 + 1j * w * c)
    got = one_dof(m, k, c).frequency_response(freq)[:, 0]
    np.testing.assert_allclose(got, expected, rtol=1e-12)


def test_two_dof_matrices_by_hand() -> None:
    """Chain base -k1- a -k2- b: K = [[k1+k2, -k2], [-k2, k2]], K_b = [k1, 0]."""
    model = LumpedModel(
        ("a", "b"), (1.0, 2.0),
        (Element("k1", BASE, "a", 100.0, 1.0), Element("k2", "a", "b", 30.0, 3.0)),
    )
    mats = model.matrices()
    np.testing.assert_array_equal(mats.stiffness, [[130.0, -30.0], [-30.0, 30.0]])
    np.testing.assert_array_equal(mats.damping, [[4.0, -3.0], [-3.0, 3.0]])
    np.testing.assert_array_equal(mats.base_stiffness, [100.0, 0.0])
    np.testing.assert_array_equal(mats.base_damping, [1.0, 0.0])


def test_human_matrices_equal_thesis_eq_2_7_and_2_8() -> None:
    p = HumanParameters()
    mats = human_model(p).matrices()
    k_expected = np.array([
        [p.k4_n_per_m, -p.k4_n_per_m, 0, 0],
        [-p.k4_n_per_m, p.k2p_n_per_m + p.k3_n_per_m + p.k4_n_per_m, -p.k3_n_per_m,
         -p.k2p_n_per_m],
        [0, -p.k3_n_per_m, p.k2_n_per_m + p.k3_n_per_m, -p.k2_n_per_m],
        [0, -p.k2p_n_per_m, -p.k2_n_per_m, p.k1_n_per_m + p.k2p_n_per_m + p.k2_n_per_m],
    ])
    np.testing.assert_allclose(mats.stiffness, k_expected)
    c_row4 = p.c1_n_s_per_m + p.c2p_n_s_per_m + p.c2_n_s_per_m
    np.testing.assert_allclose(mats.damping[3, 3], c_row4)
    np.testing.assert_allclose(mats.base_stiffness, [0, 0, 0, p.k1_n_per_m])  # Eq 2-9
    np.testing.assert_allclose(mats.base_damping, [0, 0, 0, p.c1_n_s_per_m])


def test_six_dof_matrices_equal_thesis_eq_5_2_and_5_3() -> None:
    """Rows of the seat and connector in Eq 5-2 / Eq 5-3."""
    k_mre, c_mre = 9000.0, 120.0
    model = mre_seat_model(k_mre, c_mre)
    mats = model.matrices()
    p = HumanParameters()
    ks1, ks2 = 1006.0, 50000.0
    np.testing.assert_allclose(mats.stiffness[4], [0, 0, 0, -p.k1_n_per_m,
                                                   ks1 + ks2 + p.k1_n_per_m, -ks2])
    np.testing.assert_allclose(mats.stiffness[5], [0, 0, 0, 0, -ks2, k_mre + ks2])
    np.testing.assert_allclose(mats.damping[4], [0, 0, 0, -p.c1_n_s_per_m, p.c1_n_s_per_m, 0])
    np.testing.assert_allclose(mats.damping[5], [0, 0, 0, 0, 0, c_mre])
    # Eq 5-11: base forces k_s1 x0 on the seat, k_mre x0 + c_mre x0' on the connector.
    np.testing.assert_allclose(mats.base_stiffness, [0, 0, 0, 0, ks1, k_mre])
    np.testing.assert_allclose(mats.base_damping, [0, 0, 0, 0, 0, c_mre])


@pytest.mark.parametrize(
    "model",
    [human_model(), passive_seat_model(30.0, 5000.0, 400.0), mre_seat_model(9000.0, 150.0)],
    ids=["4dof", "5dof", "6dof"],
)
def test_state_space_matches_frequency_response(model: LumpedModel) -> None:
    """The state-space resolvent C (jwI - A)^-1 B + D equals the direct M, C, K solve."""
    freq = np.array([0.3, 1.0, 3.7, 8.0, 25.0])
    ss = model.state_space()
    mats = model.matrices()
    assert np.allclose(mats.stiffness, mats.stiffness.T)
    assert np.allclose(mats.damping, mats.damping.T)
    direct = model.frequency_response(freq)
    for i, w in enumerate(2 * np.pi * freq):
        resolvent = np.linalg.solve(1j * w * np.eye(ss.a.shape[0]) - ss.a, ss.b)
        accel_per_u = ss.c @ resolvent + ss.d  # shape (n_dof, 2): per x0 and per x0'
        # u = [x0, x0'] = [1, j w] x0 and X / X0 = accel / (-w^2 X0).
        transmissibility = (accel_per_u[:, 0] + 1j * w * accel_per_u[:, 1]) / (-(w**2))
        np.testing.assert_allclose(transmissibility, direct[i], rtol=1e-9)


def test_rigid_seat_limit_recovers_human_sth() -> None:
    """A very stiff, heavy-damped seat passes the floor through: head equals STH of ch. 2."""
    freq = np.array([1.0, 4.0, 10.0])
    rigid = passive_seat_model(30.0, 1e11, 1e6)
    head = rigid.frequency_response(freq)[:, rigid.index("head")]
    human = human_model().frequency_response(freq)[:, 0]
    np.testing.assert_allclose(head, human, rtol=1e-5)


def test_dynamic_stiffness_override_equals_element_values() -> None:
    freq = np.array([2.0, 5.0])
    model = mre_seat_model(9000.0, 150.0)
    k_star = 9000.0 + 1j * 2 * np.pi * freq * 150.0
    zeroed = model.with_element("mre", stiffness_n_per_m=1.0, damping_n_s_per_m=0.0)
    np.testing.assert_allclose(
        zeroed.frequency_response(freq, {"mre": k_star}), model.frequency_response(freq)
    )


def test_bad_inputs_name_the_value() -> None:
    with pytest.raises(ParameterError, match=r"k\.stiffness_n_per_m=-1\.0 is out of range"):
        Element("k", BASE, "m", -1.0)
    with pytest.raises(ParameterError, match=r"mass_kg\[m\]=0\.0"):
        LumpedModel(("m",), (0.0,), ())
    with pytest.raises(ParameterError, match="unknown node 'nowhere'"):
        LumpedModel(("m",), (1.0,), (Element("k", "nowhere", "m", 1.0),))
    with pytest.raises(ParameterError, match="freq_hz contains a non-finite value"):
        one_dof().frequency_response([1.0, float("nan")])
    with pytest.raises(ParameterError, match=r"m4_kg=-4\.0"):
        HumanParameters(m4_kg=-4.0)


def test_occupant_yaml_round_trip(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from importlib.resources import files

    packaged = files("mreseat_plant") / "data" / "occupant_wan_schimmels_1995.yaml"
    assert HumanParameters.from_yaml(str(packaged)) == HumanParameters()
    path = tmp_path / "heavy.yaml"
    path.write_text("m1_kg: 45.0\n")
    assert HumanParameters.from_yaml(path).total_mass_kg == pytest.approx(60.67 + 9.0)
    path.write_text("m1_kg: 45.0\nmass_of_hat: 1\n")
    with pytest.raises(ConfigError, match=r"unknown fields \['mass_of_hat'\]"):
        HumanParameters.from_yaml(path)
    path.write_text("human:\n  m1_kg: 45.0\n")
    assert HumanParameters.from_yaml(path).m1_kg == 45.0
    for text in ("- 45.0\n", "human: [45.0]\n"):
        path.write_text(text)
        with pytest.raises(ConfigError, match="must be a YAML mapping"):
            HumanParameters.from_yaml(path)
    # issue 12: values that are not numbers, or out of range: a ConfigError naming the file
    # and the field (they were a bare ValueError / TypeError traceback)
    for text, shown in (("m1_kg: heavy\n", "m1_kg='heavy'"), ("m1_kg: [36]\n", "m1_kg=[36]"),
                        ("m1_kg: null\n", "m1_kg=None"), ("m1_kg: true\n", "m1_kg=True"),
                        ("m1_kg: '45'\n", "m1_kg='45'")):
        path.write_text(text)
        with pytest.raises(ConfigError, match=rf"heavy.yaml'?: {re.escape(shown)} is not a "
                                              "number"):
            HumanParameters.from_yaml(path)
    path.write_text("m1_kg: -3\n")
    with pytest.raises(ConfigError, match=r"heavy.yaml'?: m1_kg=-3.0 is out of range"):
        HumanParameters.from_yaml(path)


def test_cli_help_lists_every_subcommand(capsys: pytest.CaptureFixture[str]) -> None:
    from mreseat.cli import SUBCOMMAND_MODULES, main

    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for module in SUBCOMMAND_MODULES:
        name = module.rsplit(".", 1)[-1].replace("_", "-")
        assert name.split("-")[0] in out


def test_cli_human_json(capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from mreseat.cli import main

    assert main(["human", "--freq", "0.01", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]["sth_magnitude"] == pytest.approx(1.0, abs=1e-4)
    assert rows[0]["am_magnitude_kg"] == pytest.approx(60.67, rel=1e-4)
