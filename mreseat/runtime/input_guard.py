"""An input topic's guard: a flood is rate-limited at the subscriber, counted and reported,
and a second publisher on a topic that has one is reported by name (ROS-free; issue 12).

A 20 kmsg/s flood on ``coil/current_cmd`` made the driver drop about 36 000 of 40 000
commands and the bag lose 17 % of the states, and nothing reported it. A guarded
subscription admits at most ``max_rate_hz`` messages per second on average (a token bucket
holding ``burst`` messages, so the burst that follows a stall of the link is admitted); a
message over the rate is dropped before it is parsed, which costs the callback almost
nothing, and counted (``rate_limited``). The node's ``/diagnostics`` turn WARN with the
count. The publisher census (:meth:`InputGuard.census`, run with the diagnostics, off the
loop's path) names every node publishing on a topic that should have ``expected_publishers``
writers, so a stranger on the graph's topics is reported, not silently obeyed.
"""

from __future__ import annotations

import math

from mreseat_core.errors import ParameterError

__all__ = ["INPUT_RATE_FACTOR", "InputGuard", "input_burst", "input_rate_hz", "join_problems"]

INPUT_RATE_FACTOR = 2.0
"""Default admitted mean rate of a loop input, in multiples of the loop's rate: a healthy
input runs at 1x (one state, one command per step), a flood at many times that."""


def input_rate_hz(factor: float, rate_hz: float, realtime: bool) -> float | None:
    """The rate limit of a loop input: ``factor x rate_hz`` in real time; ``None`` (no
    limit) in lock-step, where the plant paces the loop at any speed, and for ``factor`` 0."""
    return factor * rate_hz if realtime and factor > 0.0 else None


def input_burst(rate_hz: float) -> int:
    """The burst a loop input admits at once: one second of the loop (at least 100), so the
    backlog after a stall of the link or of the node itself (a loaded machine) passes, and
    is not reported as a flood (a starved driver once dropped 119 valid commands with 100)."""
    return max(100, round(rate_hz))


def join_problems(message: str, problems: str) -> str:
    """``message`` with the inputs' ``problems`` appended (once)."""
    if not problems or problems in message:
        return message
    return f"{message}; {problems}" if message else problems


class InputGuard:
    """Rate limit and publisher census of one input topic.

    Parameters
    ----------
    topic : str
        The resolved topic name (reported as is).
    max_rate_hz : float or None
        Largest mean rate admitted [msg/s]; ``None``: no rate limit (lock-step runs, where
        the plant paces the loop at any speed and pairs every reply with its step).
    burst : int
        Messages admitted at once after a quiet spell (the bucket's size).
    expected_publishers : int
        Writers the topic should have; more are reported.
    """

    __slots__ = ("_capacity", "_last_s", "_per_s", "_tokens", "admitted", "burst",
                 "expected_publishers",
                 "extra_publisher_nodes", "max_rate_hz", "most_publishers", "rate_limited",
                 "topic")

    def __init__(self, topic: str, max_rate_hz: float | None, *, burst: int = 100,
                 expected_publishers: int = 1) -> None:
        if max_rate_hz is not None and not (math.isfinite(max_rate_hz) and max_rate_hz > 0.0):
            msg = (f"max_rate_hz={max_rate_hz!r} for {topic!r} is out of range; expected a "
                   "finite rate > 0 msg/s, or None for no limit")
            raise ParameterError(msg)
        if int(burst) != burst or burst < 1:
            msg = f"burst={burst!r} for {topic!r} is out of range; expected an integer >= 1"
            raise ParameterError(msg)
        self.topic = topic
        self.max_rate_hz = max_rate_hz
        self.burst = int(burst)
        self.expected_publishers = int(expected_publishers)
        self._per_s = 0.0 if max_rate_hz is None else float(max_rate_hz)
        self._capacity = float(self.burst)
        self._tokens = self._capacity
        self._last_s: float | None = None
        self.rate_limited = 0
        """Messages dropped over the rate (never parsed, never obeyed)."""
        self.admitted = 0
        """Messages let through (``admitted + rate_limited`` is what arrived)."""
        self.most_publishers = 0
        """The most writers seen on the topic at one census."""
        self.extra_publisher_nodes: tuple[str, ...] = ()
        """Every node seen publishing at a census that found too many writers."""

    def admit(self, now_s: float) -> bool:
        """True if a message arriving at ``now_s`` [s, monotonic] is within the rate."""
        if self.max_rate_hz is None:
            self.admitted += 1
            return True
        last, self._last_s = self._last_s, now_s
        if last is not None and now_s > last:
            self._tokens = min(self._capacity, self._tokens + (now_s - last) * self._per_s)
        if self._tokens >= 1.0:
            self._tokens -= 1.0
            self.admitted += 1
            return True
        self.rate_limited += 1
        return False

    def census(self, publisher_nodes: list[str]) -> None:
        """Record the nodes publishing on the topic now (from the ROS graph)."""
        self.most_publishers = max(self.most_publishers, len(publisher_nodes))
        if len(publisher_nodes) > self.expected_publishers:
            self.extra_publisher_nodes = tuple(sorted(set(self.extra_publisher_nodes)
                                                      | set(publisher_nodes)))

    def problem(self) -> str:
        """What is wrong with this input (``""`` when nothing): the WARN message."""
        parts = []
        if self.rate_limited:
            parts.append(f"{self.rate_limited} messages on {self.topic} over the rate limit of "
                         f"{self.max_rate_hz:g} msg/s dropped")
        if self.extra_publisher_nodes:
            parts.append(f"{self.most_publishers} publishers on {self.topic} (expected "
                         f"{self.expected_publishers}): {', '.join(self.extra_publisher_nodes)}")
        return "; ".join(parts)
