"""The floor samples the plant has received ahead of its steps, keyed by step index."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["FloorBuffer", "FloorValues"]

FloorValues = tuple[float, float, float]
"""One floor sample: ``(x0 [m], x0' [m/s], x0'' [m/s^2])``."""


class FloorBuffer:
    """Floor samples streamed ahead of the plant (``floor/trajectory`` chunks), by step index.

    A sample's step index is its stamp times the plant rate, rounded to the nearest integer
    (half to even). **The stream must be contiguous**: a chunk is accepted only if its
    indices rise by one from sample to sample and its first index is one past the last
    accepted sample (the first chunk must hold the plant's next step, 0 at the start).
    Any other chunk (a re-sent or
    out-of-order one, a gap, a chunk of "future" samples injected by another publisher, a
    stream at another rate than the plant's) is rejected whole and counted in
    :attr:`rejected_chunks` / :attr:`rejected_samples`, with the reason
    (:attr:`last_rejection`); it never replaces samples of the real stream. Of an accepted
    chunk, a sample for a step already taken is ignored and one more than ``capacity_s`` of
    steps ahead is dropped and counted in :attr:`overflow_samples` (the stream still goes
    on from the chunk's end). The end-of-record marker is accepted only when stamped with
    the last accepted sample's time (:meth:`mark_end`). Samples are held as plain tuples;
    the plant builds its ``FloorSample`` when it takes the step.

    Parameters
    ----------
    rate_hz : float
        Plant step rate [Hz].
    capacity_s : float
        Largest span [s] of buffered samples ahead of the plant's next step.
    clock : callable, optional
        Wall clock [s] of :attr:`last_arrival_s` (default ``time.monotonic``).
    """

    def __init__(self, rate_hz: float, capacity_s: float, *,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.rate_hz = rate_hz
        self.capacity_steps = round(capacity_s * rate_hz)
        self.samples: dict[int, FloorValues] = {}
        self.end_index: int | None = None
        """One past the record's last step index, once the end-of-record marker came."""
        self.overflow_samples = 0
        self.rejected_chunks = 0
        """Chunks (and end markers) refused as out of sequence."""
        self.rejected_samples = 0
        self.last_rejection = ""
        """Why the newest refused chunk was refused (``""`` before any)."""
        self.next_expected: int | None = None
        """One past the last accepted sample's index (None before the first chunk)."""
        self.underruns = 0
        """Steps that found no sample and repeated the last one (:meth:`pop_or_hold`)."""
        self.last_arrival_s = clock()
        """Wall time [s] of the last message of the stream (or of construction)."""
        self._clock = clock
        self._last: FloorValues | None = None

    def index(self, stamp_ns: int) -> int:
        """The step index of a sample stamped ``stamp_ns`` [ns]."""
        return round(stamp_ns * self.rate_hz * 1e-9)

    def arrived(self) -> None:
        """Note that a message of the stream arrived now (usable or not)."""
        self.last_arrival_s = self._clock()

    def add(self, stamp_ns: NDArray[np.int64], displacement_m: NDArray[np.float64],
            velocity_m_per_s: NDArray[np.float64], accel_m_per_s2: NDArray[np.float64],
            next_index: int) -> bool:
        """Buffer one chunk of samples, the plant's next step being ``next_index``; False
        (and counted, :attr:`last_rejection` says why) if the chunk is out of sequence."""
        samples = self.samples
        limit = next_index + self.capacity_steps
        index_array = np.rint(stamp_ns * self.rate_hz * 1e-9).astype(np.int64)
        if index_array.size == 0:
            return True
        diffs = np.diff(index_array)
        indices = index_array.tolist()
        problem = ""
        if diffs.size and not bool(np.all(diffs == 1)):
            steps = sorted(set(diffs.tolist()) - {1})[:3]
            problem = (f"its step indices {indices[0]}..{indices[-1]} do not rise by one "
                       f"(steps {steps}; a stream at another rate than the plant's "
                       f"{self.rate_hz:g} Hz?)")
        elif self.next_expected is not None and indices[0] != self.next_expected:
            problem = (f"it starts at step {indices[0]}, the stream is at step "
                       f"{self.next_expected} (a re-sent, lost or foreign chunk)")
        elif self.next_expected is None and not indices[0] <= next_index <= indices[-1]:
            problem = (f"the stream's first chunk must hold the plant's next step "
                       f"{next_index}; it holds steps {indices[0]}..{indices[-1]}")
        if problem:
            self.rejected_chunks += 1
            self.rejected_samples += len(indices)
            self.last_rejection = f"floor chunk of {len(indices)} samples rejected: {problem}"
            return False
        self.next_expected = indices[-1] + 1
        for k, x, v, a in zip(indices, displacement_m.tolist(), velocity_m_per_s.tolist(),
                              accel_m_per_s2.tolist(), strict=True):
            if k < next_index or k in samples:
                continue
            if k > limit:
                self.overflow_samples += 1
                continue
            samples[k] = (x, v, a)
        return True

    def mark_end(self, last_stamp_ns: int) -> bool:
        """The end-of-record marker came, stamped with the record's last sample time [ns]:
        accepted only if that is the last accepted sample's time (an empty trajectory with
        any other stamp, or before any sample, is rejected and counted: it cannot end the
        run early); False if rejected."""
        index = self.index(last_stamp_ns)
        if self.next_expected is None or index != self.next_expected - 1:
            self.rejected_chunks += 1
            at = "no sample" if self.next_expected is None else (
                f"the last sample is step {self.next_expected - 1}")
            self.last_rejection = (f"end-of-record marker stamped at step {index} rejected: "
                                   f"{at}")
            return False
        self.end_index = index + 1
        return True

    def ended(self, k: int) -> bool:
        """True if step ``k`` lies past the end of the record."""
        return self.end_index is not None and k >= self.end_index

    def __contains__(self, k: int) -> bool:
        return k in self.samples

    def pop(self, k: int) -> FloorValues | None:
        """Step ``k``'s sample, removed from the buffer; None if it has not arrived."""
        values = self.samples.pop(k, None)
        if values is not None:
            self._last = values
        return values

    def pop_or_hold(self, k: int) -> FloorValues | None:
        """Step ``k``'s sample or, if it has not arrived, the last one taken again (counted
        in :attr:`underruns`); None before any sample was taken."""
        values = self.samples.pop(k, None)
        if values is not None:
            self._last = values
            return values
        if self._last is not None:
            self.underruns += 1
        return self._last

    def starving(self, k: int, now_s: float, timeout_s: float) -> bool:
        """True if step ``k``'s sample is missing and the stream has been silent for longer
        than ``timeout_s`` [s] at wall time ``now_s``."""
        return k not in self.samples and now_s - self.last_arrival_s > timeout_s
