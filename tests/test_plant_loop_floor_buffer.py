"""FloorBuffer: the plant's floor samples by step index (no ROS).

Expectations are written out by hand: indices of stamps at a 1024 Hz rate (1/1024 s is
exact in binary, so the stamps and indices below are exact), the first sample of an index
kept, samples behind the plant or beyond the buffer span dropped.
"""

from __future__ import annotations

import numpy as np
import pytest

from mreseat.plant_loop.floor_buffer import FloorBuffer

RATE_HZ = 1024.0
STEP_NS = 1e9 / RATE_HZ  # 976562.5 ns


class FakeClock:
    def __init__(self, t_s: float = 0.0) -> None:
        self.t_s = t_s

    def __call__(self) -> float:
        return self.t_s


def chunk(indices: list[float], values: list[float] | None = None):
    """Arrays of a floor chunk at the given (possibly fractional) step indices; sample i has
    displacement v, velocity 10 v, acceleration 100 v with v = values[i] (default: index)."""
    values = list(indices) if values is None else values
    stamps = np.array([round(i * STEP_NS) for i in indices], dtype=np.int64)
    x = np.array(values, dtype=float)
    return stamps, x, 10 * x, 100 * x


def test_stamps_round_to_the_nearest_step_half_to_even() -> None:
    buffer = FloorBuffer(1000.0, 1.0)
    # 1.5 ms and 2.5 ms at 1 kHz: halfway, rounded to the even index (2 both times)
    assert [buffer.index(s) for s in (0, 1_499_999, 1_500_000, 2_500_000, 2_500_001)] == [
        0, 1, 2, 2, 3]
    stamps = np.array([1_499_999, 1_500_000, 2_500_001], dtype=np.int64)
    x = np.array([1.0, 2.0, 3.0])
    assert buffer.add(stamps, x, x, x, next_index=1)
    # the chunk path rounds as index() does
    assert buffer.samples == {1: (1.0, 1.0, 1.0), 2: (2.0, 2.0, 2.0), 3: (3.0, 3.0, 3.0)}


def test_out_of_order_duplicate_and_foreign_chunks_are_rejected_and_counted() -> None:
    """Issue 12: a chunk of "future" samples from another publisher was used for 50 steps
    and the real ones dropped. The stream must be contiguous: anything else is refused
    whole, counted, and never replaces a real sample."""
    buffer = FloorBuffer(RATE_HZ, 60.0)
    # before the stream: a chunk that does not hold the plant's next step is refused, so an
    # intruder's chunk of "future" samples cannot become the stream's start
    assert not buffer.add(*chunk([50, 51]), next_index=0)
    assert "first chunk must hold the plant's next step 0" in buffer.last_rejection
    assert buffer.next_expected is None
    assert buffer.add(*chunk([0, 1, 2]), next_index=0)
    assert buffer.next_expected == 3
    cases = [
        (chunk([5, 3, 4]), "do not rise by one"),                     # out of order
        (chunk([2, 3], values=[-1.0, 3.0]), "starts at step 2, the stream is at step 3"),
        (chunk([53, 54, 55], values=[0.05] * 3), "starts at step 53"),  # injected future
        (chunk([3, 5, 7]), "(steps [2]; a stream at another rate"),
    ]
    for n, (data, why) in enumerate(cases, start=2):
        assert not buffer.add(*data, next_index=0)
        assert buffer.rejected_chunks == n
        assert why in buffer.last_rejection, buffer.last_rejection
    assert buffer.rejected_samples == 2 + 3 + 2 + 3 + 3
    assert sorted(buffer.samples) == [0, 1, 2]  # nothing of the rejected chunks
    assert buffer.add(*chunk([3, 4]), next_index=0)  # the real stream goes on
    assert buffer.samples[3] == (3.0, 30.0, 300.0)
    assert buffer.overflow_samples == 0
    assert all(type(v) is float for values in buffer.samples.values() for v in values)


def test_samples_behind_the_plant_are_ignored_and_beyond_the_span_counted() -> None:
    buffer = FloorBuffer(RATE_HZ, 5 / RATE_HZ)  # 5 steps ahead at most
    assert buffer.capacity_steps == 5
    assert buffer.add(*chunk([8, 9, 10, 11, 12, 13, 14, 15, 16]), next_index=10)
    # 8, 9 taken already; 16 > 10 + 5
    assert sorted(buffer.samples) == [10, 11, 12, 13, 14, 15]
    assert buffer.overflow_samples == 1
    assert buffer.next_expected == 17  # the stream goes on after the chunk, overflow or not


def test_an_empty_chunk_changes_nothing() -> None:
    buffer = FloorBuffer(RATE_HZ, 60.0)
    buffer.add(*chunk([0, 1]), next_index=0)
    empty = np.array([], dtype=np.int64), np.array([]), np.array([]), np.array([])
    buffer.add(*empty, next_index=0)
    assert sorted(buffer.samples) == [0, 1]
    assert buffer.end_index is None
    assert buffer.overflow_samples == 0


def test_end_of_record() -> None:
    buffer = FloorBuffer(RATE_HZ, 60.0)
    assert not buffer.ended(10**9)
    # issue 12: an empty trajectory ended the run early; it must carry the last sample's stamp
    assert not buffer.mark_end(round(99 * STEP_NS))  # no sample yet
    assert buffer.add(*chunk(list(range(100))), next_index=0)
    assert not buffer.mark_end(round(42 * STEP_NS))  # not the last sample: rejected
    assert "stamped at step 42 rejected: the last sample is step 99" in buffer.last_rejection
    assert (buffer.end_index, buffer.rejected_chunks) == (None, 2)
    assert not buffer.ended(10**9)
    assert buffer.mark_end(round(99 * STEP_NS))  # stamped with the last sample's time
    assert buffer.end_index == 100
    assert not buffer.ended(99)
    assert buffer.ended(100)
    assert buffer.ended(101)


def test_pop_and_hold() -> None:
    buffer = FloorBuffer(RATE_HZ, 60.0)
    assert buffer.pop_or_hold(0) is None  # nothing taken yet: nothing to hold
    assert buffer.underruns == 0
    buffer.add(*chunk([0]), next_index=0)
    assert 0 in buffer
    assert buffer.pop(0) == (0.0, 0.0, 0.0)
    assert 0 not in buffer
    assert buffer.pop(0) is None
    assert buffer.pop_or_hold(1) == (0.0, 0.0, 0.0)  # step 1 late: sample 0 again
    assert buffer.underruns == 1
    assert buffer.add(*chunk([1, 2]), next_index=2)  # it comes late: 1 behind, 2 kept
    assert 1 not in buffer
    assert buffer.pop_or_hold(2) == (2.0, 20.0, 200.0)
    assert buffer.pop_or_hold(3) == (2.0, 20.0, 200.0)  # the newest taken one
    assert buffer.underruns == 2
    assert buffer.pop(7) is None  # a plain pop neither holds nor counts
    assert buffer.underruns == 2


@pytest.mark.parametrize(("now_s", "buffered", "starving"), [
    (14.0, False, False),   # silent for 4 s of 10
    (20.0, False, False),   # exactly the timeout: not yet
    (20.5, False, True),
    (20.5, True, False),    # the next sample is here: no starvation
])
def test_starving(now_s: float, buffered: bool, starving: bool) -> None:
    clock = FakeClock(3.0)
    buffer = FloorBuffer(RATE_HZ, 60.0, clock=clock)
    assert buffer.last_arrival_s == 3.0
    clock.t_s = 10.0
    buffer.arrived()
    if buffered:
        assert buffer.add(*chunk([5]), next_index=5)
    assert buffer.starving(5, now_s, 10.0) is starving
