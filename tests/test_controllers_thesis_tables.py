"""Tables 5.3/5.4 reproduction (mreseat compare-thesis) and mreseat train psofnn."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mreseat.cli import main
from mreseat_control.passive import PassiveController
from mreseat_control.psofnn.parameters import load_parameters
from mreseat_control.skyhook import SkyhookController
from mreseat_control.thesis_tables import THESIS_TABLES, format_thesis_layout
from mreseat_core.comparison import ComparisonRow
from mreseat_plant.excitation.profiles import make_excitation
from mreseat_plant.simulation.metrics import compute_metrics
from mreseat_plant.simulation.run import simulate


def test_thesis_values_and_their_own_arithmetic() -> None:
    # Thesis Table 5.3 / 5.4 values; the reductions follow from the weighted rms columns
    # as 100 (passive - x) / passive to the 2 decimals printed (atol 0.01 %).
    assert THESIS_TABLES["5.3"]["values"]["PSO-FNN"] == (0.0652, 62.59)
    assert THESIS_TABLES["5.4"]["values"]["Passive"] == (0.9327, 0.0)
    for spec in THESIS_TABLES.values():
        passive = spec["values"]["Passive"][0]
        for aw, reduction in spec["values"].values():
            assert 100 * (passive - aw) / passive == pytest.approx(reduction, abs=0.01)


def test_compare_thesis_json_matches_independent_runs(capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    assert main(["compare-thesis", "--json"]) == 0
    rows = [ComparisonRow(**{k: v for k, v in d.items() if k != "rel_diff"})
            for d in json.loads(capsys.readouterr().out)]
    cells = {(r.table, r.case, r.quantity): r for r in rows}
    for table, spec in THESIS_TABLES.items():
        ex = make_excitation(spec["excitation"], spec["duration_s"], 1000.0, 0)
        passive = compute_metrics(simulate(ex, PassiveController(0.0))).head_aw_m_s2
        onoff = compute_metrics(simulate(ex, SkyhookController())).head_aw_m_s2
        # No row reports a value other than what an independent run measures.
        assert cells[(table, "Passive", "head_aw_m_s2")].ours == pytest.approx(passive,
                                                                               rel=1e-12)
        assert cells[(table, "ON-OFF", "head_aw_m_s2")].ours == pytest.approx(onoff, rel=1e-9)
        assert cells[(table, "ON-OFF", "reduction_pct")].ours == pytest.approx(
            100 * (passive - onoff) / passive, rel=1e-9)
        for case, (aw, red) in spec["values"].items():
            assert cells[(table, case, "head_aw_m_s2")].thesis == aw
            assert cells[(table, case, "reduction_pct")].thesis == red
    layout = format_thesis_layout(rows)
    assert "0.0652" in layout
    assert "72.69" in layout


def test_train_cli_writes_loadable_file(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "p.json"
    assert main(["train", "psofnn", "--iterations", "2", "--particles", "4", "--seed", "5",
                 "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    params = load_parameters(out)
    assert doc["alpha_m_per_s2"] == params.fnn.alpha_m_per_s2
    assert params.training["seed"] == 5
    assert params.training["n_particles"] == 4


def test_train_cli_rejects_bad_seed(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["train", "psofnn", "--seed", "-1", "--out", "/nonexistent/x.json"]) == 2
    assert "seed=-1 is out of range" in capsys.readouterr().err
