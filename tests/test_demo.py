"""`mreseat demo` (the job of `make demo`) runs its stages and prints one JSON list of rows."""

from __future__ import annotations

import json

import pytest

from mreseat.cli import main


def test_demo_json_rows_of_tables_3_5_and_5_3(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--only", "ch2-3", "--only", "ch5", "--no-figures", "--starts", "2",
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {row["table"] for row in rows} == {"3.5", "5.3", "5.4"}
    for row in rows:
        assert set(row) == {"table", "case", "quantity", "unit", "thesis", "ours", "rel_diff"}
    damping = {row["case"]: row for row in rows if row["quantity"] == "damping_n_s_per_m"}
    # Table 3.5: 1997 damping within 1 %, 1985 within 2 % (issue 2).
    for case, row in damping.items():
        assert abs(row["rel_diff"]) < (0.01 if case.startswith("1997") else 0.02), case
    passive = next(r for r in rows if r["table"] == "5.3" and r["case"] == "Passive"
                   and r["quantity"] == "head_aw_m_s2")
    assert passive["thesis"] == pytest.approx(0.1743)  # thesis Table 5.3
    assert 0.0 < passive["ours"] < 1.0


def test_demo_writes_figures_and_tells_its_story(  # type: ignore[no-untyped-def]
        tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    report = tmp_path / "out" / "report.html"
    assert main(["demo", "--only", "ch2-3", "--starts", "1", "--figures", str(tmp_path),
                 "--report", str(report)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert len(lines) <= 30
    assert "ran: Chapters 2-3" in out
    table_3_5 = next(line for line in lines if "Table 3.5  optimal passive seat, 8 cases" in line)
    assert "c_s within" in table_3_5
    assert any(line.strip().startswith("- Table 3.5 objective F") for line in lines)
    assert lines[-1].endswith(str(report))
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert "fig3_10_floor_to_head.png" in pngs
    assert "fig2_2_sth.png" in pngs
    assert all((tmp_path / name).stat().st_size > 10_000 for name in pngs)
    html = report.read_text(encoding="utf-8")
    assert html.count("data:image/png;base64,") == len(pngs)  # every figure, embedded
    assert "1997 case 4" in html  # the full Table 3.5 is in the report


# The graph stage (three lock-step runs, recorded, each equal to the offline simulation) is
# tested by tests/test_demo_unchanged.py, which runs the whole demo once.


@pytest.mark.parametrize("value", ["999", "-1", "five"])
def test_a_bad_domain_id_is_a_usage_error_naming_it(value: str,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["demo", "--only", "graph", "--domain-id", value])
    assert exit_info.value.code == 2
    assert f"--domain-id {value!r} is invalid; expected an integer in 0..232" in \
        capsys.readouterr().err
