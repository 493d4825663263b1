"""Timing wrappers for the profiling tools: every call of a method recorded with
``time.perf_counter`` (about 1 us of overhead per call)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

__all__ = ["time_calls"]


def time_calls(owner: Any, name: str, label: str, durations: dict[str, list[float]]) -> None:
    """Replace ``owner.name`` by a wrapper appending each call's duration [s] to
    ``durations[label]`` (a ``defaultdict(list)``); exceptions pass through, timed."""
    func: Callable[..., Any] = getattr(owner, name)
    clock = time.perf_counter

    def timed(*args: Any, **kwargs: Any) -> Any:
        start = clock()
        try:
            return func(*args, **kwargs)
        finally:
            durations[label].append(clock() - start)

    setattr(owner, name, timed)
