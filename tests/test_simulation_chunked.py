"""A run in chunks (state carried across chunks, metrics streamed) equals the one-shot run."""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_control.registry import make_controller
from mreseat_plant.excitation.chunks import bell412_chunks, slice_chunks
from mreseat_plant.excitation.profiles import bell412, make_excitation
from mreseat_plant.simulation.chunked import RunChunk, simulate_chunked
from mreseat_plant.simulation.metrics import compute_metrics
from mreseat_plant.simulation.run import simulate
from mreseat_plant.simulation.stream_metrics import StreamingRunMetrics


def _chunked(chunks: object, controller: str, discard_s: float = 0.0) -> object:
    metrics = StreamingRunMetrics(1000.0, discard_s=discard_s)
    heads: list[np.ndarray] = []

    def keep(chunk: RunChunk) -> None:
        metrics.update(chunk)
        heads.append(chunk.head_accel_m_per_s2.copy())

    simulate_chunked(chunks, make_controller(controller), on_chunk=keep)  # type: ignore[arg-type]
    return metrics.result(), np.concatenate(heads)


@pytest.mark.parametrize(("controller", "chunk", "discard_s"), [
    ("skyhook", 997, 0.0), ("stiffness-switching", 1500, 1.2), ("passive", 4000, 0.0)])
def test_chunked_run_equals_the_one_shot_step_engine(controller: str, chunk: int,
                                                     discard_s: float) -> None:
    exc = make_excitation("bell412-noise", 4.0, 1000.0, 3)
    ref = simulate(exc, make_controller(controller), engine="step")
    want = compute_metrics(ref, discard_s=discard_s).as_dict()
    got, head = _chunked(slice_chunks(exc, chunk_samples=chunk), controller, discard_s)
    np.testing.assert_allclose(head, ref.head_accel_m_per_s2, rtol=1e-12, atol=1e-15)
    for name, value in got.as_dict().items():  # type: ignore[attr-defined]
        assert value == pytest.approx(want[name], rel=1e-12, abs=1e-15), name


def test_bell412_chunks_are_the_record_sample_for_sample() -> None:
    whole = bell412(3.0, 1000.0)
    parts = list(bell412_chunks(3.0, 1000.0, chunk_samples=1001))
    assert [p.n_samples for p in parts] == [1001, 1001, 998]
    for name in ("accel_m_per_s2", "velocity_m_per_s", "displacement_m", "time_s"):
        np.testing.assert_allclose(np.concatenate([getattr(p, name) for p in parts]),
                                   getattr(whole, name), rtol=0, atol=1e-15)
    got, _ = _chunked(bell412_chunks(3.0, 1000.0, chunk_samples=700), "skyhook")
    want = compute_metrics(simulate(whole, make_controller("skyhook")))
    assert got.head_aw_m_s2 == pytest.approx(want.head_aw_m_s2, rel=1e-9)  # type: ignore[attr-defined]
