"""Percentile summaries of the plant's timing samples (latencies, lateness)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

__all__ = ["percentiles"]


def percentiles(name: str, values: Sequence[float], last: int | None = None) -> dict[str, float]:
    """``{name}_p50_s``, ``{name}_p99_s`` and ``{name}_max_s`` of ``values`` [s].

    ``last`` limits them to the newest ``last`` values (taken from the right end: indexing
    the middle of a deque is O(n)); NaN when there are none.
    """
    if not values:
        return {f"{name}_p50_s": math.nan, f"{name}_p99_s": math.nan, f"{name}_max_s": math.nan}
    if last is None:
        data = np.asarray(values)
    else:
        count = min(last, len(values))
        data = np.fromiter(itertools.islice(reversed(values), count), float, count=count)
    p50, p99 = np.percentile(data, (50, 99))
    return {f"{name}_p50_s": float(p50), f"{name}_p99_s": float(p99),
            f"{name}_max_s": float(data.max())}
