"""The coil driver's declared current limit, as the plant sees it (no ROS).

A coil driver declares the largest current it accepts and drives once, latched, on
``coil/current_limit`` (:data:`mreseat_msgs_py.topics.COIL_CURRENT_LIMIT`: the simulated
driver its ``max_current_a``, a real amplifier e.g. 1.8 A). :class:`DeclaredLimit` is what
the plant node makes of it:

- it **records** the declared limit (the latest declaration wins: a restarted driver
  declares again) and reports it in ``/diagnostics`` and in the run summary
  (``driver_current_limit_a``: NaN, ``null`` in the summary JSON, when none was declared);
- it **counts measured currents above the limit in use** (``over_limit_currents``): the
  declared limit, or the model coil's (the plant's isolator, ``max_current_a`` = 2 A, the
  controllers' :data:`mreseat_control.limits.COIL_MAX_CURRENT_A`) while none is declared.
  A driver that breaks its own declaration is a fault of the driver: ERROR for the rest of
  the run (the first one is also reported at once by the node); the plant itself still
  applies at most the model's 2 A, as before;
- it reports a missing declaration: when none was declared by the start of the run, WARN
  ``no current limit declared on <topic>; assuming <model limit> A`` (a driver declaring it
  later turns this into a WARN naming the step); a declared limit above the model coil's
  is WARN too (the plant cannot apply more than 2 A).

Every measured current costs one comparison (:meth:`DeclaredLimit.measured`, on the plant's
per-step path). :func:`merge_status` combines the level with the plant loop's own
(:func:`mreseat.plant_loop.health.plant_status`): the worse level wins, the messages are
joined.
"""

from __future__ import annotations

import math

__all__ = ["LEVELS", "OVER_LIMIT_TOLERANCE_A", "DeclaredLimit", "merge_status"]

LEVELS = ("ok", "warn", "error")
"""The ``/diagnostics`` levels, from best to worst."""

OVER_LIMIT_TOLERANCE_A = 1e-9
"""A measured current counts as above the limit when it exceeds it by more than this [A]:
only the rounding of a limit written as decimal text, not sensor noise (a driver declares
the limit its own measurement respects; the simulated and the stand-in drivers never
measure more than their limit)."""


def merge_status(*statuses: tuple[str, str]) -> tuple[str, str]:
    """The worst level of ``statuses`` (``(level, message)`` pairs) and their non-empty
    messages joined with ``"; "``."""
    level = max((s[0] for s in statuses), key=LEVELS.index, default="ok")
    return level, "; ".join(message for _, message in statuses if message)


class DeclaredLimit:
    """The declared current limit of the coil driver and the measured currents against it.

    Parameters
    ----------
    model_limit_a : float
        The model coil's limit [A], assumed while no limit is declared (2 A).
    topic : str
        The resolved (remapped) ``coil/current_limit`` topic, named in the messages.
    current_topic : str
        The resolved measured-current topic, named in the messages.
    """

    def __init__(self, model_limit_a: float, topic: str, current_topic: str) -> None:
        if not (math.isfinite(model_limit_a) and model_limit_a > 0.0):
            msg = f"model_limit_a={model_limit_a!r} is invalid; expected a finite limit > 0 A"
            raise ValueError(msg)
        self.model_limit_a = float(model_limit_a)
        self.topic = topic
        self.current_topic = current_topic
        self.declared_a: float | None = None
        """The latest declared limit [A] (None: none declared)."""
        self.declarations = 0
        self.declared_step: int | None = None
        """The plant's next step when the latest limit was declared."""
        self.started = False
        self.declared_at_start = False
        """A limit was declared when the run started."""
        self.limit_a = self.model_limit_a
        """The limit the measured currents are held to [A]: the declared one, else the
        model's."""
        self.over_limit_currents = 0
        self.max_measured_a = -math.inf
        """The largest measured current [A] (-inf before the first)."""
        self.max_over_limit_a = -math.inf
        """The largest measured current above the limit [A]."""

    def declare(self, limit_a: float, step: int) -> None:
        """The driver declared ``limit_a`` [A] (finite and > 0: checked by the caller's
        conversion) when the plant's next step was ``step``."""
        self.declared_a = self.limit_a = float(limit_a)
        self.declarations += 1
        self.declared_step = step
        if not self.started:
            self.declared_at_start = True

    def run_started(self) -> None:
        """The run starts now: whether a limit was declared by then is judged."""
        self.started = True
        self.declared_at_start = self.declared_a is not None

    def measured(self, current_a: float) -> bool:
        """A measured current [A] arrived; True for the first one above the limit (the
        caller reports it at once), False otherwise."""
        if current_a > self.max_measured_a:
            self.max_measured_a = current_a
        if current_a <= self.limit_a + OVER_LIMIT_TOLERANCE_A:
            return False
        self.over_limit_currents += 1
        self.max_over_limit_a = max(self.max_over_limit_a, current_a)
        return self.over_limit_currents == 1

    def describe_over_limit(self) -> str:
        """The ERROR message of measured currents above the limit."""
        whose = ("its declared" if self.declared_a is not None
                 else f"the model's (none declared on {self.topic})")
        return (f"coil_driver above {whose} current limit {self.limit_a:g} A: "
                f"{self.over_limit_currents} measured current(s) on {self.current_topic} "
                f"above it (max {self.max_over_limit_a:.6g} A)")

    def status(self) -> tuple[str, str]:
        """``(level, message)`` of the limit (module docstring); OK before the run starts
        unless a measured current broke the limit."""
        statuses: list[tuple[str, str]] = []
        if self.over_limit_currents:
            statuses.append(("error", self.describe_over_limit()))
        model = self.model_limit_a
        if self.started and self.declared_a is None:
            statuses.append(("warn", f"no current limit declared on {self.topic}; "
                                     f"assuming {model:g} A"))
        elif self.started and not self.declared_at_start:
            statuses.append(("warn", f"current limit {self.declared_a:g} A declared on "
                                     f"{self.topic} only at step {self.declared_step}, after "
                                     f"the start; {model:g} A assumed before"))
        if self.declared_a is not None and self.declared_a > model:
            statuses.append(("warn", f"declared current limit {self.declared_a:g} A on "
                                     f"{self.topic} is above the model coil's {model:g} A; "
                                     f"the plant applies at most {model:g} A"))
        return merge_status(*statuses)

    def summary(self) -> dict[str, float | int | str]:
        """The limit's entries of the run summary and ``/diagnostics`` (NaN where undefined:
        ``null`` in the summary JSON)."""
        return {
            "driver_current_limit_a": math.nan if self.declared_a is None else self.declared_a,
            "current_limit_a": self.limit_a,
            "current_limit_topic": self.topic,
            "current_limit_declarations": self.declarations,
            "over_limit_currents": self.over_limit_currents,
            "max_measured_current_a": (self.max_measured_a
                                       if math.isfinite(self.max_measured_a) else math.nan),
        }
