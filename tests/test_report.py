"""`mreseat report` and `mreseat simulate --save` without a browser (the page: test_report_browser).

References: the model's transmissibility (an exact frequency response of the 6-DOF system)
for the Welch/CSD estimate of a simulated record, with the estimator's own random error
(Bendat & Piersol, Random Data, Eq. 9.90) as the tolerance; ISO 2631-1 6.2.1's crest factor
of 9 for the method; a bag written with rosbags, not by mreseat, for the findings.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from _report_bags import offline_run, write_graph_bag

from mreseat.cli import main
from mreseat.report.analysis import analyse, iso_method, transmissibility
from mreseat.report.data import RunData, load_run, run_from_saved
from mreseat_core.errors import ConfigError
from mreseat_iso2631 import evaluate
from mreseat_plant.simulation.saved import load_saved_run, save_run


def _run(current_a: float, duration_s: float, excitation: str, label: str = "x") -> RunData:
    r = offline_run(current_a, duration_s, excitation)
    return RunData(label, label, "offline", r.fs_hz, r.time_s, r.floor_accel_m_per_s2,
                   r.accel("seat"), r.head_accel_m_per_s2, r.command_current_a,
                   r.coil_current_a, r.mre_strain, r.mre_strain_limit,
                   inputs={"controller": "passive"})


@pytest.mark.parametrize("current_a", [0.0, 2.0])
def test_transmissibility_from_the_data_matches_the_model_within_its_random_error(
        current_a: float) -> None:
    run = _run(current_a, 40.0, "noise")
    tr = transmissibility(run)
    assert tr.model_current_a == pytest.approx(current_a)  # the run's mean current
    n_avg = 2 * run.time_s.size // 4096 - 1  # Welch segments (4096 samples, 50 % overlap)
    band = (tr.freq_hz >= 3.0) & (tr.freq_hz <= 40.0)
    assert band.sum() > 100
    for data, model, coherence in ((tr.seat_data, tr.seat_model, tr.seat_coherence),
                                   (tr.head_data, tr.head_model, tr.head_coherence)):
        good = band & (coherence > 0.9)
        assert good.sum() > 0.9 * band.sum()
        # normalised random error of |H1|: sqrt(1 - g^2) / (|g| sqrt(2 n_d)); 4 sigma + 1 %
        gamma = np.sqrt(coherence[good])
        tolerance = 4 * np.sqrt(1 - gamma**2) / (gamma * math.sqrt(2 * n_avg)) + 0.01
        error = np.abs(data[good] / model[good] - 1)
        assert (error <= tolerance).all(), float(np.max(error / tolerance))
    if current_a > 0:  # the model at another current is far off: the comparison can fail
        other = transmissibility(_run(0.0, 2.0, "noise"))
        f = np.searchsorted(other.freq_hz, 8.0)
        g = np.searchsorted(tr.freq_hz, 8.0)
        assert abs(other.head_model[f] / tr.head_data[g] - 1) > 0.3


def test_iso_method_follows_the_crest_factor_of_9() -> None:
    fs = 1000.0
    t = np.arange(10_000) / fs
    sine = np.sin(2 * np.pi * 5.0 * t)
    smooth = evaluate(sine, fs)
    assert smooth.crest_factor < 9
    assert iso_method(smooth).startswith("basic (a_w)")
    shocks = 0.05 * sine
    shocks[5000] = 40.0  # one shock: crest factor far above 9
    spiky = evaluate(shocks, fs)
    assert spiky.crest_factor > 9
    assert iso_method(spiky).startswith("additional methods")


def test_saved_run_round_trip_and_refusals(tmp_path: Path) -> None:
    result = offline_run(0.5)
    path = save_run(result, tmp_path / "run", {"controller": "passive", "seed": 0})
    assert path.suffix == ".npz"
    saved = load_saved_run(path)
    for name, values in result.columns().items():
        np.testing.assert_array_equal(saved.columns[name], values)  # bit for bit
    assert saved.inputs["engine"] == result.engine
    assert run_from_saved(path).mean_current_a == pytest.approx(0.5)
    text = tmp_path / "notes.npz"
    text.write_text("not a zip archive")
    with pytest.raises(ConfigError, match=r"notes\.npz.*not a saved mreseat run"):
        load_saved_run(text)
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, time_s=np.arange(3.0))
    with pytest.raises(ConfigError, match="no inputs_json"):
        load_saved_run(foreign)
    with pytest.raises(ConfigError, match="is a file; expected a rosbag2 directory"):
        load_run(_touch(tmp_path / "a.csv"))


def test_simulate_save_writes_what_the_json_reports(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "sky.npz"
    assert main(["simulate", "--controller", "skyhook", "--duration", "2", "--save", str(path),
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    run = load_run(path)
    assert run.inputs["controller"] == "skyhook"
    assert run.inputs["engine"] == doc["engine"]
    head = evaluate(run.head_accel_m_per_s2, run.fs_hz)
    assert head.aw_m_s2 == pytest.approx(doc["metrics"]["head_aw_m_s2"], rel=1e-12)
    assert run.mean_current_a == pytest.approx(doc["metrics"]["mean_current_a"], rel=1e-12)


def _touch(path: Path) -> Path:
    path.write_text("t,a\n")
    return path


def test_report_cli_bad_runs_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", str(tmp_path / "missing"), "--out", str(tmp_path / "o")]) == 2
    assert "does not exist" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["report", str(tmp_path / "empty"), "--out", str(tmp_path / "o")]) == 2
    assert "directory without metadata.yaml" in capsys.readouterr().err


def test_findings_of_a_bag_and_the_passive_reference(tmp_path: Path) -> None:
    bag = write_graph_bag(tmp_path / "rig", offline_run(0.0), gap=(1000, 1005))
    saved = save_run(offline_run(2.0), tmp_path / "stiff.npz", {"controller": "passive"})
    rig, stiff = load_run(bag), load_run(saved)
    assert rig.lost_states == 5
    content = analyse([stiff, rig])  # the passive 0 A bag is the reference though second
    assert content.reference == "rig"
    texts = [f.text for f in content.flags]
    assert any("/plant reported WARN (3 late replies)" in t for t in texts), texts
    assert any("late_replies=3" in t for t in texts), texts
    assert any(t.startswith("5 suspension/state messages lost") for t in texts), texts
    assert [f.level for f in content.flags] == sorted(
        (f.level for f in content.flags), key=["ERROR", "WARN", "NOTE"].index)
    by_run = {c.run: c for c in content.comparison}
    assert by_run["rig"].head_aw_change_pct == 0.0
    # the change against the bag's a_w, each evaluated on its own from the signals
    expected = 100 * (evaluate(stiff.head_accel_m_per_s2, 1000.0).aw_m_s2
                      / evaluate(rig.head_accel_m_per_s2, 1000.0).aw_m_s2 - 1)
    assert by_run["stiff"].head_aw_change_pct == pytest.approx(expected, rel=1e-9)
    assert analyse([stiff, rig], reference="first").reference == "stiff"
    plant = next(row for row in content.diagnostics["rig"] if row["node"] == "/plant")
    assert (plant["level"], plant["latency_p99_ms"], plant["late"]) == ("WARN", "0.550", "3")


def test_strain_beyond_the_tested_range_is_flagged() -> None:
    run = _run(0.0, 2.0, "bell412-noise")
    over = replace(run, label="over", mre_strain=np.full_like(run.mre_strain, 0.31))
    texts = [f.text for f in analyse([run, over]).flags if f.run == "over"]
    assert texts == ["MRE strain peaks at 31.0 %, beyond the 30 % tested range"]
