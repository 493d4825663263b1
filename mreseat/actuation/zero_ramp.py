"""The coil's ramp to the fail-safe state, 0 A, at the driver's slew limit.

Per step of ``dt_s`` the current falls by ``S dt`` (``S`` = ``slew_rate_a_per_s``) until it
is 0 A; a step that reaches 0 A part-way (at ``t0 = I / S`` into the step) ends on 0 A. Like
the coil models of :mod:`mreseat_plant.simulation.coil`, each step reports its end current
and its *step mean* (what the driver publishes as the measured current, what an averaging
current sensor reads):

- a full step from ``I > S dt``: end ``I - S dt``, mean ``I - S dt / 2``;
- the step that reaches 0 A from ``I <= S dt``: end 0, mean ``I t0 / (2 dt) = I^2 / (2 S dt)``;
- every later step: end 0, mean 0.

``S = inf`` (no slew limit; the ideal coil of the thesis) goes to 0 A at once: the first
step has end and mean 0. A current within 1e-9 of a step above ``S dt`` counts as reaching
0 A in that step (round-off of repeated subtraction must not cost a whole extra step).

**Bound.** From a current ``I`` the coil is at 0 A after ``n = ceil(I / (S dt))`` steps and
the published mean is 0 A at step ``n + 1``: :meth:`ZeroRamp.steps_to_zero`. In time, from
the first ramp step, the published current is 0 A after ``n dt <= I / S + dt``: the ramp
time at the slew limit plus at most one period (:meth:`ZeroRamp.time_to_zero_s`); for the
default coil (2 A, 200 A/s, 1 kHz) 10 steps = 10 ms, for the ideal coil 0 (the first step
publishes 0 A).
"""

from __future__ import annotations

import math

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_non_negative, require_positive

__all__ = ["ZeroRamp"]

_ROUND_OFF = 1e-9
"""Relative slack of the last ramp step (module docstring)."""


class ZeroRamp:
    """A linear ramp of the coil current to 0 A at a slew limit (module docstring).

    Parameters
    ----------
    slew_rate_a_per_s : float
        Rate of fall [A/s], > 0; ``inf`` = 0 A at once.
    dt_s : float
        Step length [s], > 0 (the driver's period).
    """

    def __init__(self, slew_rate_a_per_s: float, dt_s: float) -> None:
        if not (slew_rate_a_per_s > 0.0):
            msg = (f"slew_rate_a_per_s={slew_rate_a_per_s!r} is out of range; expected a "
                   "value > 0 A/s (inf for no limit)")
            raise ParameterError(msg)
        self.slew_rate_a_per_s = float(slew_rate_a_per_s)
        self.dt_s = require_positive("dt_s", dt_s, "s")
        self.current_a = 0.0
        """The present (end-of-step) current [A]."""
        self.mean_current_a = 0.0
        """The step mean of the last step [A] (what was published)."""
        self.active = False

    @property
    def step_a(self) -> float:
        """The fall per step, ``S dt`` [A] (``inf`` without a slew limit)."""
        return self.slew_rate_a_per_s * self.dt_s

    def start(self, current_a: float, published_a: float | None = None) -> None:
        """Start ramping from the present coil current ``current_a`` [A] (>= 0);
        ``published_a`` [A] is the last current published (default ``current_a``): a coil
        at 0 A whose last published current was 0 A is :attr:`done` at once."""
        self.current_a = require_non_negative("current_a", current_a, "A")
        self.mean_current_a = self.current_a if published_a is None else float(published_a)
        self.active = True

    @property
    def done(self) -> bool:
        """True once the ramp has published a 0 A step (the coil is at 0 A)."""
        return self.active and self.current_a == 0.0 and self.mean_current_a == 0.0

    def step(self) -> tuple[float, float]:
        """Advance one step; return its ``(end, mean)`` current [A]."""
        start, drop = self.current_a, self.step_a
        if start <= drop * (1.0 + _ROUND_OFF):
            end = 0.0
            mean = 0.0 if math.isinf(drop) else start * start / (2.0 * drop)
        else:
            end = start - drop
            mean = start - 0.5 * drop
        self.current_a, self.mean_current_a = end, mean
        return end, mean

    def steps_to_zero(self, current_a: float) -> int:
        """Steps from ``current_a`` [A] until a step publishes 0 A (module docstring)."""
        if current_a <= 0.0:
            return 1
        drop = self.step_a
        if math.isinf(drop):
            return 1
        return math.ceil(current_a / drop * (1.0 - _ROUND_OFF)) + 1

    def time_to_zero_s(self, current_a: float) -> float:
        """Time [s] from the first ramp step to the step that publishes 0 A:
        ``(steps_to_zero - 1) dt <= I / S + dt``."""
        return (self.steps_to_zero(current_a) - 1) * self.dt_s
