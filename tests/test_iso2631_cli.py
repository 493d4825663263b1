"""``mreseat iso2631`` end to end through ``main(argv)``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from mreseat.cli import main
from mreseat_iso2631 import evaluate, weighting_magnitude


def test_weights_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["iso2631", "weights", "--weighting", "Wk", "--freq", "1", "4", "8",
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["frequency_hz"] for r in rows] == [1.0, 4.0, 8.0]
    assert {r["weighting"] for r in rows} == {"Wk"}
    # ISO 2631-1:1997 Table 3, Wk x 1000 at 1, 4, 8 Hz: 482, 967, 1036
    np.testing.assert_allclose([r["factor"] for r in rows], [0.482, 0.967, 1.036], rtol=0.005)


def test_weights_text_and_unknown(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["iso2631", "weights", "--weighting", "Wd", "--freq", "2"]) == 0
    assert "Wd" in capsys.readouterr().out
    assert main(["iso2631", "weights", "--weighting", "Wq", "--freq", "2"]) == 2
    assert "weighting='Wq' is unknown" in capsys.readouterr().err


def _write_csv(path: Path, fs: float, x: np.ndarray, *, with_time: bool) -> None:
    t = np.arange(x.size) / fs
    with path.open("w") as handle:
        handle.write("# seat acceleration\n")
        handle.write("time_s,accel_m_per_s2,other\n" if with_time else "accel_m_per_s2,other\n")
        for ti, xi in zip(t, x, strict=True):
            handle.write(f"{ti:.6f},{xi:.9g},0\n" if with_time else f"{xi:.9g},0\n")


def test_evaluate_csv_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The CLI reproduces the library on the same samples; the sample rate comes from the
    time column; aw of the 4 Hz sine ~ A|Wk(4)|/sqrt(2)."""
    fs = 1000.0
    x = 1.2 * np.sin(2 * np.pi * 4.0 * np.arange(int(15 * fs)) / fs)
    path = tmp_path / "run.csv"
    _write_csv(path, fs, x, with_time=True)
    assert main(["iso2631", "evaluate", str(path), "--column", "accel_m_per_s2",
                 "--discard", "5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"aw_m_s2", "mtvv_m_s2", "vdv_m_s175", "crest_factor", "comfort"}
    ref = evaluate(np.round(x, 9), fs, discard_s=5.0)
    assert doc["aw_m_s2"] == pytest.approx(ref.aw_m_s2, rel=1e-6)
    assert doc["vdv_m_s175"] == pytest.approx(ref.vdv_m_s175, rel=1e-6)
    assert doc["aw_m_s2"] == pytest.approx(1.2 * weighting_magnitude("Wk", [4.0])[0]
                                           / math.sqrt(2), rel=2e-3)
    assert doc["comfort"] == ref.comfort


def test_evaluate_csv_with_fs_and_text(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fs = 500.0
    x = np.sin(2 * np.pi * 8.0 * np.arange(int(5 * fs)) / fs)
    path = tmp_path / "nofs.csv"
    _write_csv(path, fs, x, with_time=False)
    assert main(["iso2631", "evaluate", str(path), "--column", "accel_m_per_s2"]) == 2
    assert "has no time column" in capsys.readouterr().err
    assert main(["iso2631", "evaluate", str(path), "--column", "accel_m_per_s2",
                 "--fs", "500"]) == 0
    out = capsys.readouterr().out
    for word in ("aw", "MTVV", "VDV", "crest factor", "comfort"):
        assert word in out


def test_evaluate_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["iso2631", "evaluate", str(tmp_path / "missing.csv"), "--fs", "1000"]) == 2
    assert "cannot read CSV file" in capsys.readouterr().err
    path = tmp_path / "run.csv"
    _write_csv(path, 100.0, np.ones(300), with_time=True)
    assert main(["iso2631", "evaluate", str(path)]) == 2
    assert "pass column= (--column)" in capsys.readouterr().err
    assert main(["iso2631", "evaluate", str(path), "--column", "accel_m_per_s2"]) == 2
    assert "fs_hz=100.0 is too low for weighting Wk" in capsys.readouterr().err
    path.write_text("time_s,accel_m_per_s2\n0,1\n0.001,abc\n")
    assert main(["iso2631", "evaluate", str(path), "--column", "accel_m_per_s2"]) == 2
    assert "row 3, column 'accel_m_per_s2': 'abc' is not a number" in capsys.readouterr().err
    path.write_text("time_s,a\n0,1\n0.001,1\n0.003,1\n")
    assert main(["iso2631", "evaluate", str(path), "--column", "a"]) == 2
    assert "not uniformly sampled" in capsys.readouterr().err


def test_parameters_rows(capsys: pytest.CaptureFixture[str]) -> None:
    """Thesis Table 3.2 beside ISO Table A.2: only f6 differs (3.3 vs 3.35 Hz)."""
    assert main(["iso2631", "parameters", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    differing = [r for r in rows if r["rel_diff"] != 0.0]
    assert [r["quantity"] for r in differing] == ["weighting_f6_hz"]
    assert differing[0]["thesis"] == 3.3
    assert differing[0]["ours"] == 3.35
    assert all(r["table"] == "3.2" for r in rows)


def test_filter_error_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["iso2631", "filter-error", "--weighting", "Wk", "--fs", "1000", "500",
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["fs_hz"] for r in rows] == [1000.0, 500.0]
    assert abs(rows[0]["max_rel_error"]) < 0.015
    assert abs(rows[1]["max_rel_error"]) < 0.06


def test_sample_rate_from_time_axis() -> None:
    """Uniform axis -> 1/dt; a non-increasing axis is refused with the offending step."""
    from mreseat_core.errors import ParameterError
    from mreseat_iso2631.sources import sample_rate_from_time

    assert sample_rate_from_time(np.arange(100) / 250.0) == pytest.approx(250.0, rel=1e-12)
    with pytest.raises(ParameterError, match=r"not strictly increasing \(step -0.5 s after "
                                             r"sample 1\)"):
        sample_rate_from_time(np.array([0.0, 1.0, 0.5]))
