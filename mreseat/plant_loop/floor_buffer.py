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
    (half to even). The buffer keeps the first sample of each index that is not behind the
    plant and not more than ``capacity_s`` of steps ahead of it: a duplicate or a sample for
    a step already taken is ignored, one beyond the span is dropped and counted in
    :attr:`overflow_samples`. Samples are held as plain tuples; the plant builds its
    ``FloorSample`` when it takes the step.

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
            next_index: int) -> None:
        """Buffer one chunk of samples, the plant's next step being ``next_index``."""
        samples = self.samples
        limit = next_index + self.capacity_steps
        indices = np.rint(stamp_ns * self.rate_hz * 1e-9).astype(np.int64).tolist()
        for k, x, v, a in zip(indices, displacement_m.tolist(), velocity_m_per_s.tolist(),
                              accel_m_per_s2.tolist(), strict=True):
            if k < next_index or k in samples:
                continue
            if k > limit:
                self.overflow_samples += 1
                continue
            samples[k] = (x, v, a)

    def mark_end(self, last_stamp_ns: int) -> None:
        """The end-of-record marker came, stamped with the record's last sample time [ns]."""
        self.end_index = self.index(last_stamp_ns) + 1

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
