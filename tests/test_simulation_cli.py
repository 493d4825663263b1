"""``mreseat simulate`` end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mreseat.cli import main

KEYS = {"head_aw_m_s2", "head_mtvv_m_s2", "head_vdv_m_s175", "head_rms_m_s2", "head_peak_m_s2",
        "mre_strain_peak", "mean_current_a", "current_sq_mean_a2"}


def test_simulate_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "--excitation", "bell412-noise", "--controller", "skyhook",
                 "--duration", "2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"excitation", "controller", "duration_s", "engine", "metrics"}
    assert doc["excitation"] == "bell412-noise"
    assert doc["controller"] == "skyhook"
    assert doc["duration_s"] == 2.0
    assert doc["engine"] == "switching"  # the engine that ran (auto: skyhook, ideal coil)
    assert set(doc["metrics"]) == KEYS
    assert 0.0 < doc["metrics"]["mean_current_a"] <= 2.0


def test_simulate_passive_current_and_csv(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "run.csv"
    assert main(["simulate", "--excitation", "bump", "--controller", "passive", "--current",
                 "2", "--duration", "1.5", "--json", "--csv", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["engine"] == "constant"
    assert doc["metrics"]["mean_current_a"] == 2.0
    assert doc["metrics"]["current_sq_mean_a2"] == 4.0
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert data.size == 1500
    assert "head_accel_m_per_s2" in data.dtype.names


def test_simulate_json_names_the_step_engine_with_a_coil_model(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "--controller", "skyhook", "--duration", "1.5", "--coil-tau",
                 "0.02", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["engine"] == "step"


def test_simulate_bad_inputs(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "--controller", "passive", "--current", "3"]) == 2
    assert "current_a=3.0 is out of range" in capsys.readouterr().err
    assert main(["simulate", "--controller", "skyhook", "--current", "1"]) == 2
    assert main(["simulate", "--duration", "-1"]) == 2
    with pytest.raises(SystemExit):
        main(["simulate", "--excitation", "pothole"])


@pytest.mark.parametrize(("argv", "message"), [
    (["simulate", "--seed", "-5"], "seed=-5 is invalid; expected an integer >= 0"),
    (["simulate", "--duration", "1e7"],
     "duration_s=10000000.0 at fs_hz=1000.0 gives 10000000000 samples; expected 2 to 36000000"),
], ids=["negative-seed", "huge-duration"])
def test_bad_input_is_a_clear_error_with_exit_2(argv: list[str], message: str,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 12: these ended in a numpy traceback (a negative seed; a 74.5 GiB allocation)."""
    assert main([*argv, "--controller", "passive"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"ERROR: {message}"), err
    assert "Traceback" not in err


def test_a_bad_occupant_file_is_a_clear_error_with_exit_2(
        tmp_path, capsys: pytest.CaptureFixture[str]) -> None:  # type: ignore[no-untyped-def]
    occupant = tmp_path / "occupant.yaml"
    occupant.write_text("m1_kg: heavy\n")
    assert main(["human", "--occupant", str(occupant)]) == 2
    err = capsys.readouterr().err
    assert "m1_kg='heavy' is not a number" in err
    assert "Traceback" not in err
