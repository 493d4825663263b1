"""``mreseat design mre`` end to end: rows, JSON, figures, isolator file."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mreseat.cli import main
from mreseat_plant.mre.isolator import load_isolator_file

REQUIRED = {"b_per_current_t_per_a", "turns", "k_eq_0a_n_per_m", "k_eq_2a_n_per_m",
            "f_n_0a_hz", "f_n_2a_hz", "k_s1_n_per_m", "k_s2_n_per_m"}


@pytest.mark.slow
def test_design_mre_json_figures_and_isolator(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    iso_path = tmp_path / "iso.yaml"
    code = main(["design", "mre", "--json", "--maxiter", "15", "--seed", "2",
                 "--figures", str(tmp_path / "fig"), "--save-isolator", str(iso_path)])
    assert code == 0
    rows = json.loads(capsys.readouterr().out)
    assert {row["quantity"] for row in rows} >= REQUIRED
    by_key = {(row["table"], row["case"], row["quantity"]): row for row in rows}
    eq423 = by_key[("Eq 4-23", "Table 4.3 geometry, 1838 turns/coil x 2",
                    "b_per_current_t_per_a")]
    assert abs(eq423["rel_diff"]) < 0.01
    for quantity in ("k_eq_0a_n_per_m", "k_eq_2a_n_per_m"):
        row = next(r for r in rows if r["quantity"] == quantity and r["table"] == "4.5")
        assert abs(row["rel_diff"]) < 0.01
    pngs = sorted(p.name for p in (tmp_path / "fig").glob("*.png"))
    assert pngs == ["ch4_b_vs_current.png", "ch4_best_current_map.png", "ch4_moduli_vs_b.png",
                    "ch4_moduli_vs_freq.png", "ch4_transmissibility_family.png"]
    saved = load_isolator_file(iso_path)
    assert saved.isolator.b_per_current_t_per_a == 0.2705
    assert saved.seat.parallel_stiffness_n_per_m == pytest.approx(1006.0, rel=0.01)


def test_design_mre_text_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["design", "mre", "--no-figures", "--maxiter", "5"]) == 0
    out = capsys.readouterr().out
    assert "k_s1_n_per_m" in out
    assert "thesis" in out.splitlines()[0]
