"""mreseat sweep: the same table whatever runs it, failed rows, resume after a kill, reproduction.

The smoke study (12 runs of 2 s) runs once in this process (the reference), then on the
process pool and on a 2-worker Dask LocalCluster: every column but the run time is equal, bit
for bit. A sweep killed with SIGKILL mid-study resumes from its part files and ends with the
reference table. The worst case's ``mreseat simulate`` command reproduces its row.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

from mreseat.cli import main
from mreseat_study.report import simulate_command, write_report
from mreseat_study.schema import load_study
from mreseat_study.sweep import run_study
from mreseat_study.table import TIMING_COLUMNS

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "studies" / "smoke.yaml"


def _rows(path: Path) -> list[dict[str, object]]:
    rows = pq.read_table(path).to_pylist()
    for row in rows:
        for name in TIMING_COLUMNS:
            row.pop(name)
    return rows


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("serial")
    outcome = run_study(load_study(SMOKE), out, executor="serial", workers=1)
    assert outcome.n_cases == outcome.n_run == 12
    assert outcome.n_failed == 0
    return outcome.results_path


def test_pool_and_local_dask_cluster_give_the_same_table_bit_for_bit(
        reference: Path, tmp_path: Path) -> None:
    ref = _rows(reference)
    assert len(ref) == 12
    assert all(r["status"] == "ok" and r["head_aw_m_s2"] > 0.0 for r in ref)
    pool = run_study(load_study(SMOKE), tmp_path / "pool", executor="pool", workers=2,
                     batch_size=2)
    assert _rows(pool.results_path) == ref
    dask = run_study(load_study(SMOKE), tmp_path / "dask", executor="dask", workers=2,
                     batch_size=3)
    assert dask.executor == "dask"
    assert _rows(dask.results_path) == ref
    # the summary names each controller with its share of cases worse than passive 0 A
    summary = (tmp_path / "dask" / "summary.md").read_text()
    assert "| skyhook | 4 |" in summary
    assert "worse than passive 0 A" in summary


def test_a_killed_sweep_resumes_without_losing_or_recomputing_rows(
        reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "mreseat", "sweep", str(SMOKE), "--out",
                             str(out), "--processes", "1", "--batch-size", "1", "--json"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline:
            parts = list((out / "parts").glob("part-*.parquet")) if (out / "parts").is_dir() else []
            if len(parts) >= 3:
                break
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=10)
    written = len(list((out / "parts").glob("part-*.parquet")))
    assert 3 <= written < 12, "the kill must land mid-study"
    assert not (out / "results.parquet").exists()
    # without --resume the directory is refused (exit 2), nothing runs
    assert main(["sweep", str(SMOKE), "--out", str(out), "--json"]) == 2
    outcome = run_study(load_study(SMOKE), out, executor="serial", workers=1, resume=True)
    assert outcome.n_kept == written
    assert outcome.n_run == 12 - written
    assert _rows(outcome.results_path) == _rows(reference)
    assert not (out / "parts").exists()


def test_a_failing_case_is_retried_once_then_a_failed_row(tmp_path: Path) -> None:
    study = tmp_path / "bad.yaml"
    study.write_text(yaml.safe_dump({
        "schema": "mreseat-study", "schema_version": 1, "sampling": "list",
        "fixed": {"duration_s": 1.5, "excitation": "bump"},
        "cases": [{"amplitude_scale": 1.0}, {"amplitude_scale": 0.0}]}))
    outcome = run_study(load_study(study), tmp_path / "out", executor="serial", workers=1,
                        fmt="csv")
    assert outcome.n_failed == 1
    rows = {r["case_index"]: r for r in _csv_rows(outcome.results_path)}
    assert rows[0]["status"] == "ok"
    assert rows[1]["status"] == "failed"
    assert rows[1]["attempts"] == "2"
    assert "height_m=0.0" in rows[1]["error"]
    assert rows[1]["head_aw_m_s2"] == ""
    assert "1 failed" in (tmp_path / "out" / "summary.md").read_text()


def _csv_rows(path: Path) -> list[dict[str, object]]:
    import csv

    with path.open(newline="") as handle:
        return [{k: (int(v) if k == "case_index" else v) for k, v in row.items()}
                for row in csv.DictReader(handle)]


def test_the_worst_cases_command_reproduces_its_row(reference: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    report = write_report(load_study(SMOKE), reference.parent, reference)
    text = report.read_text()
    assert "mreseat simulate" in text
    for name in ("aw_vs_mass.png", "heatmap.png", "reductions.png"):
        assert (reference.parent / name).stat().st_size > 5000
    rows = pq.read_table(reference).to_pylist()
    worst = max((r for r in rows if r["controller"] == "skyhook"),
                key=lambda r: r["head_aw_m_s2"])
    command = simulate_command(worst)
    assert " ".join(command) in text
    assert main(command[1:]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["controller"] == "skyhook"
    for name in ("head_aw_m_s2", "head_mtvv_m_s2", "head_vdv_m_s175", "mre_strain_peak",
                 "mean_current_a", "head_peak_m_s2"):
        assert doc["metrics"][name] == pytest.approx(worst[name], rel=1e-12, abs=0.0), name


DYING_WORKER = """
import os
from pathlib import Path

import mreseat_study.run_case as run_case

real = run_case._attempt
marker = Path({marker!r})


def dying(case):
    if case.index == 1 and not marker.exists():
        marker.write_text("x")
        os._exit(3)
    if case.index == 2:
        os._exit(3)
    return real(case)


run_case._attempt = dying
"""

SWEEP_WITH_DYING_WORKERS = """
import sys
from pathlib import Path

import mreseat_study.engine as engine
from mreseat_study.schema import load_study
from mreseat_study.sweep import run_study

engine.PRELOAD = (*engine.PRELOAD, "dying_worker")  # imported by the forkserver only
study, out = sys.argv[1:3]
run_study(load_study(Path(study)), Path(out), executor="pool", workers=2, batch_size=1)
"""


def test_a_dying_pool_worker_is_retried_once_then_its_cases_are_failed_rows(
        tmp_path: Path) -> None:
    """A worker process that dies (os._exit) breaks the pool: its batch runs on a new pool.

    The fault is in the workers only: the forkserver they come from preloads a module that
    makes case 1 kill its first worker and case 2 every worker, in a sweep run by a process
    of its own (a fresh forkserver with that preload)."""
    marker = tmp_path / "died-once"
    (tmp_path / "dying_worker.py").write_text(DYING_WORKER.format(marker=str(marker)))
    study = tmp_path / "three.yaml"
    study.write_text(yaml.safe_dump({
        "schema": "mreseat-study", "schema_version": 1, "sampling": "list",
        "fixed": {"duration_s": 1.5, "excitation": "bump"},
        "cases": [{"amplitude_scale": 1.0}, {"amplitude_scale": 0.5},
                  {"amplitude_scale": 0.25}]}))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(tmp_path), str(ROOT), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", SWEEP_WITH_DYING_WORKERS, str(study),
                           str(tmp_path / "out")], env=env, cwd=tmp_path, capture_output=True,
                          text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    rows = {r["case_index"]: r for r in pq.read_table(
        tmp_path / "out" / "results.parquet").to_pylist()}
    assert marker.exists()
    assert rows[0]["status"] == rows[1]["status"] == "ok"
    assert rows[2]["status"] == "failed"
    assert "worker failed twice" in rows[2]["error"]
