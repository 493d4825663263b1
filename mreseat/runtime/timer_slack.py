"""The Linux timer slack of the node processes (no rclpy import: the launcher uses it too).

Linux lets a timed wait of a normal (``SCHED_OTHER``) thread end up to its *timer slack*
late, 50 us by default, so the kernel can batch wake-ups. Every timed wait of the graph pays
it: the executor's ``spin_once``, the plant's pacing thread sleeping to its deadline, the DDS
threads' waits. ``SCHED_FIFO`` threads already have none. :func:`reduce_timer_slack` sets it
for the calling thread; threads and processes started after it inherit the value (it
survives ``fork`` and ``execve``), so it is called before ``rclpy.init``
(:func:`mreseat.runtime.spin.run_node`) and before the launcher starts anything.

``MRESEAT_TIMER_SLACK_NS`` chooses the value: default 1000 (1 us); ``default`` keeps the
system's.
"""

from __future__ import annotations

import ctypes
import functools
import os
from collections.abc import Callable

from mreseat_core.errors import ParameterError

__all__ = ["DEFAULT_TIMER_SLACK_NS", "TIMER_SLACK_ENV", "reduce_timer_slack", "timer_slack_ns"]

TIMER_SLACK_ENV = "MRESEAT_TIMER_SLACK_NS"
DEFAULT_TIMER_SLACK_NS = 1000
_PR_SET_TIMERSLACK = 29
_PR_GET_TIMERSLACK = 30


@functools.cache
def _prctl() -> Callable[..., int] | None:
    """libc's ``prctl`` (looked up once, the lookup is slow), None if absent."""
    try:
        return ctypes.CDLL(None, use_errno=True).prctl  # the process's own libc symbols
    except (OSError, AttributeError):  # not Linux
        return None


def reduce_timer_slack() -> int | None:
    """Set the calling thread's timer slack from ``MRESEAT_TIMER_SLACK_NS`` (default 1 us).

    Returns the slack now in force [ns], or None when left unchanged (``default``, or not
    Linux). A value that is not a whole number of nanoseconds >= 1 raises ParameterError.
    """
    raw = os.environ.get(TIMER_SLACK_ENV, str(DEFAULT_TIMER_SLACK_NS)).strip()
    if raw == "default":
        return None
    try:
        value = int(raw)
    except ValueError:
        value = 0
    if value < 1:
        msg = (f"{TIMER_SLACK_ENV}={raw!r} is invalid; expected a whole number of "
               "nanoseconds >= 1, or 'default' (the system's 50 us)")
        raise ParameterError(msg)
    prctl = _prctl()
    if prctl is None:
        return None
    prctl(_PR_SET_TIMERSLACK, ctypes.c_ulong(value), 0, 0, 0)
    return timer_slack_ns()


def timer_slack_ns() -> int | None:
    """The calling thread's timer slack [ns] (None: not Linux)."""
    prctl = _prctl()
    if prctl is None:
        return None
    value = prctl(_PR_GET_TIMERSLACK, 0, 0, 0, 0)
    return int(value) if value >= 0 else None
