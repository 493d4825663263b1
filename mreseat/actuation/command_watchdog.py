"""The coil driver's setpoint watchdog: valid commands feed it, silence trips it.

A command is *valid* when it is finite and within ``0..max_current_a`` [A]. Anything else is
*rejected*: counted by kind (``non_finite_commands``, ``out_of_range_commands``,
``malformed_commands``), never clamped and obeyed, and it does not feed the watchdog (a
controller that sends only garbage is as good as a silent one). The driver holds the last
valid command meanwhile.

The watchdog is *armed* by a valid command above 0 A, and *trips* when an armed driver has
had no valid command for **more than** ``timeout_s`` (default 0.02 s, 20 ms: 25x tighter
than diff_drive_controller's 0.5 s ``cmd_vel_timeout``); silence of exactly ``timeout_s`` is
not a trip. A silence that follows a 0 A command is not a trip: the coil is then commanded
to the fail-safe state (0 A) already, which is how a run whose controller stops cleanly
ends, and must not read as a fault (the plant, not the driver, detects a silent controller
as such). While tripped the driver ramps the coil to 0 A (:mod:`mreseat.actuation.zero_ramp`);
the next valid command clears the trip (``resumed``) and the driver follows it again.
``trips`` counts the trips.

**The driver's own stalls.** A check that comes more than ``stall_s`` (default 5 ms, five
periods at 1 kHz) after the previous one means the *driver's* process was not running
meanwhile: commands that arrived during the stall may still be queued behind the check.
Such a check decides nothing, and neither does any check in the ``grace_s`` (default 2 ms)
after it, so the queued commands are taken first (``stalled_checks`` counts them). This
delays a trip by at most ``grace_s`` after a stall of the driver's own, and never otherwise.

Time is a float in seconds on any monotonic clock the caller chooses (the node passes
``time.monotonic()``; the unit tests a fake clock). The class knows nothing of ROS.
"""

from __future__ import annotations

import math
from typing import Literal

from mreseat_core.validation import require_non_negative, require_positive

__all__ = ["DEFAULT_COMMAND_TIMEOUT_S", "GRACE_S", "STALL_S", "CommandVerdict",
           "CommandWatchdog"]

DEFAULT_COMMAND_TIMEOUT_S = 0.02
"""Default watchdog timeout [s] (20 ms; diff_drive_controller's ``cmd_vel_timeout`` is
0.5 s)."""

STALL_S = 0.005
"""A check this long [s] after the previous one finds the driver's own process stalled."""

GRACE_S = 0.002
"""After such a stall, how long [s] the checks decide nothing (queued commands first)."""

CommandVerdict = Literal["valid", "resumed", "non_finite", "out_of_range", "malformed"]
"""What :meth:`CommandWatchdog.offer` made of a command: ``valid`` (fed the watchdog),
``resumed`` (valid, and it cleared a trip), or the reason it was rejected."""


class CommandWatchdog:
    """Validates coil current commands and detects their silence (module docstring).

    Parameters
    ----------
    timeout_s : float
        Longest silence [s] of valid commands an armed driver tolerates; > 0.
    max_current_a : float
        Upper end of the valid command range [A]; > 0 (the lower end is 0 A).
    stall_s, grace_s : float
        The driver's own stalls (module docstring) [s]; > 0 and >= 0.
    """

    def __init__(self, timeout_s: float = DEFAULT_COMMAND_TIMEOUT_S,
                 max_current_a: float = 2.0, *, stall_s: float = STALL_S,
                 grace_s: float = GRACE_S) -> None:
        self.timeout_s = require_positive("timeout_s", timeout_s, "s")
        self.max_current_a = require_positive("max_current_a", max_current_a, "A")
        self.stall_s = require_positive("stall_s", stall_s, "s")
        self.grace_s = require_non_negative("grace_s", grace_s, "s")
        self.stalled_checks = 0
        """Checks that decided nothing because the driver itself had been stalled."""
        self._last_check_s: float | None = None
        self._grace_until_s = -math.inf
        self.command_a = 0.0
        """The last valid command [A] (0 A before the first)."""
        self.last_valid_s: float | None = None
        """When the last valid command arrived [s], None before the first."""
        self.last_message_s: float | None = None
        """When the last command of any kind arrived [s], None before the first."""
        self.tripped = False
        self.trips = 0
        self.valid_commands = 0
        self.non_finite_commands = 0
        self.out_of_range_commands = 0
        self.malformed_commands = 0
        self.last_rejected: str = ""
        """What the last rejected command was (for the log), '' if none was."""

    @property
    def rejected_commands(self) -> int:
        """Commands rejected so far, of every kind."""
        return self.non_finite_commands + self.out_of_range_commands + self.malformed_commands

    @property
    def armed(self) -> bool:
        """True when silence would trip the watchdog: the last valid command is above 0 A."""
        return self.command_a > 0.0

    def offer(self, command_a: float, now_s: float) -> CommandVerdict:
        """Take a command [A] that arrived at ``now_s`` [s]: validate it, and feed the
        watchdog with it when it is valid (then it also clears a trip)."""
        self.last_message_s = now_s
        if not math.isfinite(command_a):
            self.non_finite_commands += 1
            self.last_rejected = f"non-finite command {command_a!r} A"
            return "non_finite"
        if not (0.0 <= command_a <= self.max_current_a):
            self.out_of_range_commands += 1
            self.last_rejected = (f"command {command_a!r} A outside 0..{self.max_current_a!r}"
                                  " A")
            return "out_of_range"
        self.command_a = float(command_a)
        self.last_valid_s = now_s
        self.valid_commands += 1
        if self.tripped:
            self.tripped = False
            return "resumed"
        return "valid"

    def offer_malformed(self, now_s: float, what: str = "malformed message") -> CommandVerdict:
        """A message on the command topic that carries no command at all: rejected."""
        self.last_message_s = now_s
        self.malformed_commands += 1
        self.last_rejected = what
        return "malformed"

    def silent_s(self, now_s: float) -> float:
        """Seconds without a valid command at ``now_s`` (``inf`` before the first)."""
        return math.inf if self.last_valid_s is None else now_s - self.last_valid_s

    def since_message_s(self, now_s: float) -> float:
        """Seconds since the last command of any kind (``inf`` before the first)."""
        return math.inf if self.last_message_s is None else now_s - self.last_message_s

    def check(self, now_s: float) -> bool:
        """Trip if an armed watchdog has had no valid command for more than the timeout.

        Returns True only on the call that trips (the transition), so the caller reports
        each trip once; :attr:`tripped` stays True until a valid command arrives. A check
        after a stall of the caller's own decides nothing (module docstring).
        """
        previous, self._last_check_s = self._last_check_s, now_s
        if previous is not None and now_s - previous > self.stall_s:
            self._grace_until_s = now_s + self.grace_s
        if self.tripped or not self.armed or self.last_valid_s is None:
            return False
        if now_s <= self._grace_until_s:
            self.stalled_checks += 1
            return False
        if now_s - self.last_valid_s <= self.timeout_s:
            return False
        self.tripped = True
        self.trips += 1
        return True

    def deadline_s(self) -> float:
        """When an armed watchdog trips if no valid command comes (``inf`` when unarmed)."""
        if not self.armed or self.last_valid_s is None or self.tripped:
            return math.inf
        return self.last_valid_s + self.timeout_s
