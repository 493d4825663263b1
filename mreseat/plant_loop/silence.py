"""Silent inputs of the real-time plant: a stream that misses ``periods`` ticks in a row.

The real-time plant expects, every control period, a measured current (``coil/current``,
the coil driver), a command (``coil/current_cmd``, the controller, when monitored) and a
floor sample (``floor/trajectory``, the excitation, streamed ahead). :class:`SilenceWatch`
watches one of them: after every tick that took steps it is told whether the stream
delivered (a message arrived since the previous tick; for the floor: the step's own sample
was buffered, not an underrun). ``periods`` ticks in a row without it make the stream
*silent* (detected, counted in :attr:`SilenceWatch.events`); a message ends the silence.

Ticks, not steps, are counted: a tick that catches up several steps after the plant's own
stall (its process was descheduled) took them back to back, with no chance for a message
to be received in between, so those steps are no evidence of silence. With one step per
tick (the healthy case) a tick is a control period, and a silence is detected exactly
``periods`` periods after the last message; with late ticks it takes longer, never less.

:data:`SILENCE_PERIODS` is the default ``periods``: the longest runs of ticks without a
new current that healthy runs on the loaded 2-vCPU development VM showed, with margin
(the numbers are in the constant's docstring).
"""

from __future__ import annotations

__all__ = ["FAULT_TIMEOUT_S", "SILENCE_PERIODS", "SilenceWatch"]

SILENCE_PERIODS = 50
"""Consecutive ticks without a message that make a real-time input silent (50 ms at 1 kHz).

What healthy runs show on the 2-vCPU development VM: the longest reply gap of the
benchmark rounds (docs/node_graph.md, sensor-to-command max) is 32 ms (separate processes,
13 % steal time; 4-24 ms in the other configurations), and 10 s real-time runs of
``scenario.launch.yaml`` (skyhook, separate processes) measured here beside other graphs'
tests (load average about 3) had a longest run of 28 ticks without a new current
(``longest_gap_ticks_current`` of the summary). 50 is above both. The total
``held_currents`` (1400-1900 of 10 000 in those runs) is no alarm: the runs are short.
Under heavier load (load average 5-9: several graphs on the two vCPUs; 46-58 % of the steps
missed their deadline) gaps of 60-173 ticks occurred, with the controller's own stale-state
watchdog tripping on the same stalls: those runs are degraded, and reported so (ERROR
while a gap lasts, WARN after)."""

FAULT_TIMEOUT_S = 0.5
"""A real-time silence lasting this long [s] ends the run (the plant exits 1 naming the
node; the launcher stops the graph). The coil is already at 0 A by then: the driver's own
command watchdog ramps it down after 20 ms. 0.5 s is 15x the longest reply gap of a
healthy run on this VM (the benchmarks' worst sensor-to-command latency, 32 ms), so a
stalled-then-resumed node is reported (ERROR, then WARN) without ending the run, while a
dead one ends it within about half a second."""


class SilenceWatch:
    """One input stream of the real-time plant (see the module docstring).

    Parameters
    ----------
    node : str
        The node that feeds the stream (``coil_driver``, ``controller``, ``excitation``).
    topic : str
        The stream's topic as the plant resolved it (remaps applied).
    periods : int
        Ticks in a row without a message that make the stream silent.
    missing : str
        What is missing, in the description (default ``"no message"``).
    """

    def __init__(self, node: str, topic: str, periods: int = SILENCE_PERIODS, *,
                 missing: str = "no message") -> None:
        if periods < 1:
            msg = f"periods={periods} is invalid; expected >= 1"
            raise ValueError(msg)
        self.node = node
        self.topic = topic
        self.missing = missing
        self.periods = periods
        self.gap_ticks = 0
        """Ticks in a row so far without a message (0 after a tick with one)."""
        self.longest_gap_ticks = 0
        """The longest such run of the whole run (what healthy runs are judged by)."""
        self.silent = False
        self.events = 0
        """Silences detected (each counted once, when it reaches ``periods``)."""
        self.gap_start_s: float | None = None
        """Wall time [s] at which the current run of missed ticks began: the last tick that
        had its message (or the first missed tick, if none had)."""
        self.detected_s: float | None = None
        """Wall time [s] at which the current (or last) silence was detected."""
        self.last_message_s: float | None = None
        """Wall time [s] of the stream's last message (None before the first)."""
        self._delivered = False
        self._ok_tick_s: float | None = None

    def arrived(self, now_s: float) -> None:
        """A message of the stream arrived at wall time ``now_s`` [s]."""
        self.last_message_s = now_s
        self._delivered = True

    def ticked(self, now_s: float, delivered: bool | None = None) -> bool:
        """A tick at ``now_s`` [s] took steps; ``delivered`` overrides "a message arrived
        since the last tick" (the floor: the step's sample was buffered).

        Returns True when this tick made the stream silent (detected now).
        """
        ok = self._delivered if delivered is None else delivered
        self._delivered = False
        if ok:
            self.gap_ticks = 0
            self.gap_start_s = None
            self.silent = False
            self._ok_tick_s = now_s
            return False
        if self.gap_ticks == 0:
            self.gap_start_s = now_s if self._ok_tick_s is None else self._ok_tick_s
        self.gap_ticks += 1
        self.longest_gap_ticks = max(self.longest_gap_ticks, self.gap_ticks)
        if self.silent or self.gap_ticks < self.periods:
            return False
        self.silent = True
        self.events += 1
        self.detected_s = now_s
        return True

    def silent_for_s(self, now_s: float) -> float:
        """How long [s] the current run of missed ticks has lasted (from the last tick that
        had its message: ``n`` periods after ``n`` missed ticks on time); 0 when the last
        tick had its message."""
        if self.gap_start_s is None:
            return 0.0
        return now_s - self.gap_start_s

    def since_last_s(self, now_s: float) -> float | None:
        """Wall time [s] since the stream's last message (None before the first)."""
        return None if self.last_message_s is None else now_s - self.last_message_s

    def describe(self, now_s: float) -> str:
        """``"coil_driver silent: no message on /coil/current for 50.0 ms (50 ticks; last
        message 50.5 ms ago)"``."""
        since = self.since_last_s(now_s)
        last = "none yet" if since is None else f"last message {1e3 * since:.1f} ms ago"
        return (f"{self.node} silent: {self.missing} on {self.topic} for "
                f"{1e3 * self.silent_for_s(now_s):.1f} ms ({self.gap_ticks} ticks; {last})")
