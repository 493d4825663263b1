"""The recorder's log time of one received message, never an exception (ROS-free).

The recorder (:mod:`mreseat.nodes.recorder_node`) records every message as received, the
CDR bytes untouched, whatever they hold. Its log time comes from the bytes (the header
stamp, :mod:`.stamps`), so bytes from a faulty or hostile publisher must not reach the MCAP
writer as a log time it cannot store (a negative stamp fails rosbags' ``uint64`` packing
and used to kill the recorder and its bag) or one that is absurd (a stamp far in the future
would also become the log time of every later header-less message).

:class:`LogClock` decides: a stamp is *usable* when ``sec >= 0``, ``nanosec < 10**9`` and
it is not later than the wall clock plus :data:`FUTURE_MARGIN_NS` (simulated time starts at
0 and wall time is now: neither is ever later). An unusable stamp, or bytes too short to
hold one, gets the fallback log time (the latest usable stamp seen, 0 before any) and is
counted in :attr:`LogClock.bad_stamps`; the message is still recorded.

No rclpy import (``tests/test_architecture.py``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Final

from mreseat.recording.stamps import STAMP

__all__ = ["FUTURE_MARGIN_NS", "MAX_LOG_NS", "LogClock"]

FUTURE_MARGIN_NS: Final = 86_400 * 1_000_000_000
"""A stamp later than the wall clock by more than this (1 day) is unusable [ns]."""
MAX_LOG_NS: Final = 2**63 - 1
"""Largest log time a rosbag2 bag holds (``int64`` in rosbag2, ``uint64`` in MCAP) [ns]."""
_NS_PER_S: Final = 1_000_000_000


class LogClock:
    """Log times of the recorder's messages (see the module docstring).

    Parameters
    ----------
    wall_ns : callable
        The wall clock [ns since the epoch] (``time.time_ns``; a test passes its own).
    """

    def __init__(self, wall_ns: Callable[[], int] = time.time_ns) -> None:
        self._wall_ns = wall_ns
        self.latest_ns = 0
        """Latest usable stamp seen [ns]: the log time of header-less messages."""
        self.bad_stamps = 0
        """Messages whose stamp could not be used (recorded with :attr:`latest_ns`)."""
        self.last_problem = ""
        """Why the last unusable stamp was refused ('' if none yet)."""

    def from_bytes(self, data: bytes | memoryview, offset: int | None) -> int:
        """Log time [ns] of a CDR message whose stamp sits at byte ``offset``.

        ``offset`` None: a header-less message, the latest stamp (not counted). Bytes too
        short for a stamp, or an unusable stamp: the latest stamp, counted as bad.
        """
        if offset is None:
            return self.latest_ns
        if len(data) < offset + STAMP.size:
            return self._bad(f"{len(data)} bytes cannot hold a stamp at byte {offset}")
        sec, nanosec = STAMP.unpack_from(data, offset)
        return self.from_stamp(sec, nanosec)

    def from_stamp(self, sec: int, nanosec: int) -> int:
        """Log time [ns] of a message stamped ``sec`` [s] + ``nanosec`` [ns]."""
        if sec < 0 or not 0 <= nanosec < _NS_PER_S:
            return self._bad(f"stamp sec={sec} nanosec={nanosec} is not a time")
        log_ns = sec * _NS_PER_S + nanosec
        limit_ns = min(self._wall_ns() + FUTURE_MARGIN_NS, MAX_LOG_NS)
        if log_ns > limit_ns:
            return self._bad(f"stamp {log_ns} ns is more than a day ahead of the wall clock")
        self.latest_ns = max(self.latest_ns, log_ns)
        return log_ns

    def _bad(self, problem: str) -> int:
        self.bad_stamps += 1
        self.last_problem = problem
        return self.latest_ns
