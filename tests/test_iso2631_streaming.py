"""The streaming ISO 2631 evaluator equals the in-memory ``evaluate`` (1e-12 relative)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mreseat.cli import main
from mreseat_core.errors import ParameterError
from mreseat_iso2631 import evaluate
from mreseat_iso2631.streaming import StreamingEvaluator, evaluate_chunks

FIELDS = ("aw_m_s2", "mtvv_m_s2", "vdv_m_s175", "crest_factor", "duration_s", "mtvv_ratio",
          "vdv_ratio")


def _record(seconds: float, fs: float = 1000.0, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(round(seconds * fs)) / fs
    # a transient in the middle makes MTVV differ from aw (the peak window is found)
    burst = 3.0 * np.exp(-((t - 0.6 * seconds) / 0.3) ** 2) * np.sin(2 * np.pi * 4.0 * t)
    return rng.standard_normal(t.size) * 0.3 + np.sin(2 * np.pi * 5.4 * t) + burst


@pytest.mark.parametrize("chunk", [7, 1000, 100_000])
@pytest.mark.parametrize(("running", "discard_s"), [("linear", 0.0), ("linear", 1.3),
                                                    ("exponential", 0.5)])
def test_streaming_equals_in_memory(chunk: int, running: str, discard_s: float) -> None:
    accel = _record(6.0)
    ref = evaluate(accel, 1000.0, "Wk", running=running, discard_s=discard_s)  # type: ignore[arg-type]
    got = evaluate_chunks(accel, 1000.0, "Wk", chunk_samples=chunk, running=running,  # type: ignore[arg-type]
                          discard_s=discard_s)
    for name in FIELDS:
        assert getattr(got, name) == pytest.approx(getattr(ref, name), rel=1e-12, abs=0.0), name
    assert got.comfort == ref.comfort
    assert ref.mtvv_ratio > 1.2  # the burst is what MTVV found


def test_uneven_chunks_and_other_weightings() -> None:
    accel = _record(6.0, seed=9)
    sizes = np.random.default_rng(1).integers(1, 3000, size=50)
    evaluator = StreamingEvaluator(1000.0, "Wd", tau_s=0.5, k_factor=1.4)
    start = 0
    for size in sizes:
        evaluator.update(accel[start:start + size])
        start += int(size)
    evaluator.update(accel[start:])
    assert evaluator.n_samples == accel.size
    ref = evaluate(accel, 1000.0, "Wd", tau_s=0.5, k_factor=1.4)
    for name in FIELDS:
        assert getattr(evaluator.result(), name) == pytest.approx(getattr(ref, name),
                                                                  rel=1e-12, abs=0.0)


def test_too_short_and_zero_records_are_refused_like_evaluate() -> None:
    evaluator = StreamingEvaluator(1000.0, discard_s=1.0)
    evaluator.update(np.ones(1500))
    with pytest.raises(ParameterError, match="expected at least 2000"):
        evaluator.result()
    zero = StreamingEvaluator(1000.0)
    zero.update(np.zeros(3000))
    with pytest.raises(ParameterError, match="identically zero"):
        zero.result()
    with pytest.raises(ParameterError, match="finite"):
        StreamingEvaluator(1000.0).update(np.array([1.0, np.nan]))


def test_cli_stream_of_a_bag_and_a_csv_equals_the_in_memory_evaluation(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from rosbags.rosbag2 import StoragePlugin

    from tests.test_iso2631_bag_source import _write_bag

    values = _record(4.0, seed=5)
    bag = _write_bag(tmp_path / "run", StoragePlugin.MCAP, "geometry_msgs/msg/AccelStamped",
                     values)
    csv = tmp_path / "run.csv"
    np.savetxt(csv, np.column_stack([np.arange(values.size) / 1000.0, values]), delimiter=",",
               header="time_s,accel_m_per_s2", comments="", fmt="%.17g")
    docs = []
    for source in ([str(bag), "--topic", "head/accel"], [str(csv)]):
        for stream in ([], ["--stream"]):
            assert main(["iso2631", "evaluate", *source, "--discard", "0.5", *stream,
                         "--json"]) == 0
            docs.append(json.loads(capsys.readouterr().out))
    for doc in docs[1:]:
        assert doc["comfort"] == docs[0]["comfort"]
        for key in ("aw_m_s2", "mtvv_m_s2", "vdv_m_s175", "crest_factor"):
            assert doc[key] == pytest.approx(docs[0][key], rel=1e-12, abs=0.0), key
    # uneven stamps cannot stream: a clear refusal, exit 2
    uneven = tmp_path / "uneven.csv"
    t = np.arange(3000) / 1000.0
    t[1500:] += 0.0005
    np.savetxt(uneven, np.column_stack([t, values[:3000]]), delimiter=",",
               header="time_s,accel_m_per_s2", comments="", fmt="%.17g")
    assert main(["iso2631", "evaluate", str(uneven), "--stream", "--json"]) == 2
    assert "not uniformly sampled" in capsys.readouterr().err
