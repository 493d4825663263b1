"""The real-time schedule of the plant: step ``k`` is due at ``t0 + k dt`` (wall clock)."""

from __future__ import annotations

import math
from collections import deque

__all__ = ["Pacer"]


class Pacer:
    """Deadlines, lateness and the idle window of the plant's real-time loop.

    Step ``k`` is due at ``t0 + k dt``. A step taken more than one period after its deadline
    is a deadline miss; late steps are caught up, not dropped, so simulated time stays equal
    to wall time. With busy pacing the loop is polled without sleeping, and
    :attr:`next_tick_s` is the wall time at which the next step falls due.

    Parameters
    ----------
    rate_hz : float
        Step rate [Hz]; ``dt = 1 / rate_hz``.
    idle_margin_periods : float
        :meth:`idle` needs the next tick more than this many periods away.
    sample_capacity : int
        Most lateness samples kept (the newest).
    """

    def __init__(self, rate_hz: float, *, idle_margin_periods: float = 0.4,
                 sample_capacity: int = 200_000) -> None:
        self.rate_hz = rate_hz
        self.dt_s = 1.0 / rate_hz
        self.idle_margin_s = idle_margin_periods * self.dt_s
        self.t0_s = 0.0
        """Wall time [s] of step 0's deadline."""
        self.next_tick_s = math.inf
        """Wall time [s] at which the busy loop ticks next (never before :meth:`schedule`)."""
        self.lateness_s: deque[float] = deque(maxlen=sample_capacity)
        """How long after its deadline [s] each step was taken."""
        self.deadline_misses = 0

    def start(self, t0_s: float) -> None:
        """Step 0 falls due at wall time ``t0_s`` [s]."""
        self.t0_s = t0_s

    def deadline_s(self, k: int) -> float:
        """Wall time [s] at which step ``k`` falls due."""
        return self.t0_s + k * self.dt_s

    def due(self, now_s: float) -> int:
        """How many steps (``0 .. due - 1``) have fallen due by wall time ``now_s`` [s]."""
        return math.floor((now_s - self.t0_s) * self.rate_hz) + 1

    def taken(self, k: int, now_s: float) -> None:
        """Step ``k`` is taken at wall time ``now_s`` [s]: its lateness, a miss if > ``dt``."""
        lateness = now_s - (self.t0_s + k * self.dt_s)
        self.lateness_s.append(lateness)
        if lateness > self.dt_s:
            self.deadline_misses += 1

    def schedule(self, k: int) -> None:
        """The busy loop ticks next when step ``k`` falls due."""
        self.next_tick_s = self.t0_s + k * self.dt_s

    def idle(self, now_s: float) -> bool:
        """True if the next tick is more than the idle margin after wall time ``now_s``."""
        return self.next_tick_s - now_s > self.idle_margin_s
