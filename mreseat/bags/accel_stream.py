"""One acceleration topic of a bag read in chunks (``mreseat iso2631 evaluate --stream``).

Two passes over the topic, each holding one chunk of values: the first checks that the sample
stamps (``header.stamp``, else the log time) increase in log order by one constant step (to
1 ns) and finds the rate as :func:`~mreseat.bags.accel_signal.read_bag_signal` does,
``(n - 1) / span``; on such a record that function returns the samples unchanged, so both give
the same signal. The second pass yields the values in chunks. A record with uneven stamps needs
the resampling of the in-memory path (run without ``--stream``).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mreseat.bags.reader import DEFAULT_ACCEL_FIELDS, get_field, iter_messages, stamp_ns
from mreseat_core.errors import BagError, ParameterError

__all__ = ["BagStream", "open_bag_stream"]


@dataclass(frozen=True)
class BagStream:
    """A uniformly stamped bag topic: its rate, length and its values in chunks."""

    path: str
    topic: str
    field: str
    fs_hz: float
    n_samples: int
    source: str

    def chunks(self, chunk_samples: int = 65_536) -> Iterator[NDArray[np.float64]]:
        """The field's values in chunks (the bag is read once more)."""
        buffer = np.empty(int(chunk_samples))
        fill = 0
        for _, msgtype, message in iter_messages(self.path, self.topic):
            buffer[fill] = get_field(message, self.field, msgtype)
            fill += 1
            if fill == buffer.size:
                yield buffer.copy()
                fill = 0
        if fill:
            yield buffer[:fill].copy()


def open_bag_stream(path: str | Path, *, topic: str, field: str | None = None,
                    fs_hz: float | None = None) -> BagStream:
    """Check a bag topic for streaming (see the module docstring).

    Raises
    ------
    ParameterError
        Unknown default field, fewer than 2 samples, uneven stamps, a requested ``fs_hz``.
    BagError
        Missing bag or topic.
    """
    if fs_hz is not None:
        msg = "--fs resamples the record; it needs the in-memory path (drop --stream)"
        raise ParameterError(msg)
    n, first, previous = 0, 0, 0
    step_low, step_high = 2**63, -1
    msg_type = ""
    for log_ns, msgtype, message in iter_messages(path, topic):
        if n == 0:
            msg_type = msgtype
            if field is None:
                if msgtype not in DEFAULT_ACCEL_FIELDS:
                    msg = (f"topic {topic!r} has type {msgtype!r} with no default acceleration "
                           f"field; pass --field (known: {sorted(DEFAULT_ACCEL_FIELDS)})")
                    raise ParameterError(msg)
                field = DEFAULT_ACCEL_FIELDS[msgtype]
            if msgtype.endswith("JointTrajectory"):
                msg = "a JointTrajectory topic needs the in-memory path (drop --stream)"
                raise ParameterError(msg)
        header = getattr(message, "header", None)
        stamp = log_ns if header is None else stamp_ns(header.stamp)
        if n == 0:
            first = stamp
        else:
            step = stamp - previous
            step_low, step_high = min(step_low, step), max(step_high, step)
        previous = stamp
        n += 1
    if n < 2:
        msg = f"topic {topic!r} of {str(path)!r} has {n} sample; expected >= 2"
        raise ParameterError(msg)
    if step_low <= 0 or step_high - step_low > 1:
        msg = (f"topic {topic!r} of {str(path)!r} is not evenly stamped (steps {step_low} to "
               f"{step_high} ns); evaluate it without --stream (it is resampled in memory)")
        raise ParameterError(msg)
    if field is None:  # pragma: no cover - set with the first message
        raise BagError(f"topic {topic!r} has no messages")
    fs = (n - 1) / ((previous - first) * 1e-9)
    return BagStream(str(path), topic, field, fs, n, f"{path}:{topic}:{field} ({msg_type})")
