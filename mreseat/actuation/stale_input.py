"""The controller's input watchdog: no valid state for ``timeout_s`` -> hold 0 A (ROS-free).

A real-time controller that stops hearing from the plant (the state publisher stalled,
killed, or cut off) must not leave the coil at its last command: the seat would stay
energised, uncontrolled, for as long as the driver holds it. :class:`StaleInput` decides,
on a monotonic clock the caller passes in (seconds), when the input is stale and when it is
back; the controller node (:mod:`mreseat.nodes.controller_node`) is the thin ROS shell that
publishes 0 A on a trip, holds it, and resumes when states return.

Rules (unit-tested on a fake clock, ``tests/test_actuation_stale_input.py``):

- the watchdog is **armed by the first valid input** (:meth:`StaleInput.feed`); before it
  nothing was ever commanded and nothing trips;
- it **trips** at the first :meth:`StaleInput.check` at which the age of the last valid input
  is strictly greater than ``timeout_s``, once per silence (``trips`` counts them), and stays
  stale until the next valid input;
- the next valid input **resumes** it (``resumes`` counts them) and is used at once.

The caller checks every ``check_period_s``, so the trip comes at most ``timeout_s +
check_period_s`` after the last valid input (25 ms with the node's defaults, 20 ms + 5 ms),
plus the caller's own scheduling delay.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mreseat_core.errors import ParameterError

__all__ = ["StaleInput", "StaleTrip", "check_period_s"]


def check_period_s(timeout_s: float) -> float:
    """The check period [s] for ``timeout_s``: a quarter of it, at least 1 ms.

    A quarter bounds the detection delay to 1.25 ``timeout_s``; 1 ms keeps a very short
    timeout from turning the check into a second 1 kHz loop beside the control loop.
    """
    return max(timeout_s / 4.0, 0.001)


@dataclass(frozen=True, slots=True)
class StaleTrip:
    """One trip: the input went silent."""

    age_s: float
    """Age of the last valid input at the check that tripped [s] (> ``timeout_s``)."""
    trip: int
    """The trip's number, from 1."""


class StaleInput:
    """Whether an input stream is stale: no valid message for longer than ``timeout_s``.

    Parameters
    ----------
    timeout_s : float
        Largest accepted age of the last valid input [s] (> 0, finite).

    Attributes
    ----------
    last_input_s : float or None
        Clock time of the last valid input [s]; None before the first (not armed).
    stale : bool
        True from a trip until the next valid input.
    trips, resumes : int
        Trips so far, and returns of the input after a trip.
    max_age_s : float
        Largest age of the last valid input seen by :meth:`check` while armed [s] (the
        longest silence, to within one check period; ``0.0`` before any check).
    """

    __slots__ = ("last_input_s", "max_age_s", "resumes", "stale", "timeout_s", "trips")

    def __init__(self, timeout_s: float) -> None:
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            msg = f"timeout_s={timeout_s!r} is out of range; expected a finite value > 0 s"
            raise ParameterError(msg)
        self.timeout_s = float(timeout_s)
        self.last_input_s: float | None = None
        self.stale = False
        self.trips = 0
        self.resumes = 0
        self.max_age_s = 0.0

    def feed(self, now_s: float) -> bool:
        """A valid input arrived at ``now_s`` [s]; True if it ends a trip (resume)."""
        self.last_input_s = now_s
        if not self.stale:
            return False
        self.stale = False
        self.resumes += 1
        return True

    def disarm(self) -> None:
        """The input ended on purpose (the plant's end-of-run marker): no trip until the
        next valid input arms the watchdog again; an ongoing trip ends without a resume."""
        self.last_input_s = None
        self.stale = False

    def age_s(self, now_s: float) -> float | None:
        """Age of the last valid input at ``now_s`` [s]; None before the first."""
        last = self.last_input_s
        return None if last is None else now_s - last

    def check(self, now_s: float) -> StaleTrip | None:
        """The trip at ``now_s`` [s] if the input has just become stale, else None.

        Returns a :class:`StaleTrip` once per silence: at the first check where the age is
        strictly greater than ``timeout_s``; later checks of the same silence return None.
        """
        last = self.last_input_s
        if last is None:
            return None
        age = now_s - last
        if age > self.max_age_s:
            self.max_age_s = age
        if self.stale or age <= self.timeout_s:
            return None
        self.stale = True
        self.trips += 1
        return StaleTrip(age_s=age, trip=self.trips)

