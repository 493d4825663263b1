"""The plant's run as a state machine: start-up, lock-step or real-time stepping, the end.

:class:`PlantLoop` holds everything the plant node decides, with no ROS in it: the node
feeds it the parsed messages and the timer and pacing events, and it calls back to publish
a step's outputs and to end the run. Every call is made with the node's lock held (the
callbacks and a pacing thread share the state).

``lockstep``
    Step 0 is taken once the run starts; step ``k`` once the reply (one measured current)
    to step ``k-1``'s state arrived and floor sample ``k`` is buffered: the loop of the
    offline :func:`mreseat_plant.simulation.run.simulate`. No reply within
    ``command_timeout_s`` is a defined case: the last current is held, the step taken and
    ``late_commands`` counted. The reply carries no sequence number, so the next reply is
    taken as the reply to the newest state; a second reply to one state only updates the
    held current (``unmatched_replies``).
``realtime``
    Each :meth:`PlantLoop.tick` takes every step due by the wall clock
    (:class:`~mreseat.plant_loop.pacer.Pacer`) with the latest received current (held when
    none arrived since the last step: ``held_currents``) and the floor sample of the step
    (the last one again when it has not arrived: ``floor_underruns``). Commands and
    measured currents are paired with the states by
    :class:`~mreseat.plant_loop.reply_pairing.ReplyPairing`.

The run ends once ``duration_s`` (or the floor record) is used up: in lock-step after the
reply to the last state, in real time when the step after the last falls due. It fails when
the graph does not connect within ``startup_timeout_s``, when the floor stream is silent for
``floor_timeout_s`` with the next sample missing, or when a step fails.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol

import numpy as np

from mreseat.plant_loop.floor_buffer import FloorBuffer
from mreseat.plant_loop.pacer import Pacer
from mreseat.plant_loop.reply_pairing import ReplyPairing
from mreseat.plant_loop.stats import percentiles
from mreseat_core.errors import MreseatError
from mreseat_core.modes import TimeMode

if TYPE_CHECKING:
    from mreseat_plant.excitation.profiles import FloorSample
    from mreseat_plant.simulation.stepper import PlantStepper, StepOutputs

__all__ = ["PlantLoop", "PlantLoopSettings", "PublishStep"]

PublishStep = Callable[["StepOutputs", int, int], None]
"""Publishes one step: ``(outputs, k, stamp_ns)``."""


class PlantLoopSettings(Protocol):
    """What :class:`PlantLoop` reads of the plant node's parameters (names and units as in
    ``mreseat.nodes.plant_node.PlantNodeParameters``)."""

    @property
    def rate_hz(self) -> float: ...
    @property
    def time_mode(self) -> TimeMode: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def initial_current_a(self) -> float: ...
    @property
    def command_timeout_s(self) -> float: ...
    @property
    def startup_timeout_s(self) -> float: ...
    @property
    def startup_settle_s(self) -> float: ...
    @property
    def floor_timeout_s(self) -> float: ...
    @property
    def floor_buffer_s(self) -> float: ...
    @property
    def pairing_horizon_s(self) -> float: ...
    @property
    def monitor_command(self) -> bool: ...


class PlantLoop:
    """The plant's stepping decisions (see the module docstring).

    Parameters
    ----------
    stepper : PlantStepper
        The plant, reset.
    settings : PlantLoopSettings
        Rate, time mode, duration and timeouts.
    publish : callable
        Called with ``(outputs, k, stamp_ns)`` after step ``k`` [ns: ``k / rate_hz``].
    on_finish : callable
        Called once when the run ends, with ``""`` or the reason it failed.
    warn : callable
        Receives the warning of a lock-step reply that did not come in time.
    clock : callable, optional
        Wall clock [s] (default ``time.monotonic``).
    """

    def __init__(self, stepper: PlantStepper, settings: PlantLoopSettings, *,
                 publish: PublishStep, on_finish: Callable[[str], None],
                 warn: Callable[[str], None],
                 clock: Callable[[], float] = time.monotonic) -> None:
        from mreseat_plant.excitation.profiles import FloorSample

        s = settings
        self.settings = s
        self.stepper = stepper
        self.rate_hz = s.rate_hz
        self.realtime = s.time_mode == "realtime"
        self.monitor_command = self.realtime and s.monitor_command
        self.max_steps = round(s.duration_s * s.rate_hz) if s.duration_s > 0.0 else None
        self.floor = FloorBuffer(s.rate_hz, s.floor_buffer_s, clock=clock)
        self.replies = ReplyPairing(s.pairing_horizon_s)
        """The measured currents (``coil/current``): the round trip."""
        self.commands = ReplyPairing(s.pairing_horizon_s)
        """The controller's commands (``coil/current_cmd``, real time): sensor-to-command."""
        self.pacer = Pacer(s.rate_hz)
        self.k_next = 0
        """Index of the next step (also the number of steps taken)."""
        self.current_a = s.initial_current_a
        """The latest received current [A], applied at the next step."""
        self.awaiting = False
        """A step was published and (lock-step) its reply has not come."""
        self.started = False
        self.finished = False
        self.error = ""
        self.steps = 0
        self.late_commands = 0
        self.held_currents = 0
        self._sample_cls: type[FloorSample] = FloorSample
        self._publish = publish
        self._on_finish = on_finish
        self._warn = warn
        self._clock = clock
        self._fresh_current = False
        self._sent_s = 0.0
        self._created_s = clock()
        self._connected_s: float | None = None

    # ------------------------------------------------------------------ inputs
    def current(self, value_a: float) -> None:
        """A measured current arrived: hold it; lock-step: take the next step."""
        now = self._clock()
        self.current_a = value_a
        self._fresh_current = True
        if self.realtime:
            self.replies.answer(now)
            return
        if self.awaiting:
            self.replies.record(now - self._sent_s)
            self.awaiting = False
            self.step_if_ready()
        else:
            self.replies.record_unmatched()

    def watchdog(self, connected: Callable[[], bool]) -> bool:
        """The periodic check: start-up, lock-step reply timeout, floor starvation.

        Before the start, ``connected()`` tells whether the graph is connected; the run
        starts ``startup_settle_s`` after it first was. Returns True when the caller is to
        start the run now (:meth:`start`, then the pacing).
        """
        if self.finished:
            return False
        s = self.settings
        now = self._clock()
        if not self.started:
            if self._connected_s is None:
                if connected():
                    self._connected_s = now
                elif now - self._created_s > s.startup_timeout_s:
                    self.finish(f"graph not connected after {s.startup_timeout_s} s")
                return False
            return now - self._connected_s >= s.startup_settle_s
        if not self.realtime and self.awaiting and now - self._sent_s > s.command_timeout_s:
            # Defined case: hold the last current, count it, go on.
            self.late_commands += 1
            self.awaiting = False
            self._warn(f"no coil/current reply within {s.command_timeout_s} s at step "
                       f"{self.k_next}; holding {self.current_a} A ({self.late_commands} late)")
            self.step_if_ready()
        if self.floor.starving(self.k_next, now, s.floor_timeout_s):
            self.finish(f"no floor sample {self.k_next} for {s.floor_timeout_s} s")
        return False

    # ------------------------------------------------------------------ stepping
    def start(self) -> None:
        """The run starts now: step 0's deadline (real time) and the wall time's origin."""
        self.started = True
        self.pacer.start(self._clock())

    def finished_stepping(self) -> bool:
        """True once ``duration_s`` or the floor record is used up."""
        if self.max_steps is not None and self.k_next >= self.max_steps:
            return True
        return self.floor.ended(self.k_next)

    def step_if_ready(self) -> None:
        """Take the next step if the run is on, no reply is awaited and its floor sample is
        buffered; end the run when it is used up."""
        if not self.started or self.awaiting or self.finished:
            return
        if self.finished_stepping():
            self.finish("")
            return
        raw = self.floor.pop(self.k_next)
        if raw is None:
            return  # wait for the floor stream
        self._step(self._sample_cls(self.k_next / self.rate_hz, *raw))

    def tick(self) -> None:
        """Real time: take every step due by the wall clock (catch up, count misses)."""
        if self.finished:
            return
        now = self._clock()
        pacer, floor = self.pacer, self.floor
        due = pacer.due(now)
        while self.k_next < due and not self.finished:
            if self.finished_stepping():
                self.finish("")
                return
            k = self.k_next
            pacer.taken(k, now)
            if not self._fresh_current and k > 0:
                self.held_currents += 1
            self._fresh_current = False
            raw = floor.pop_or_hold(k)
            if raw is None:
                return
            sample = self._sample_cls(k / self.rate_hz, *raw)
            self.awaiting = False
            self._step(sample)

    def _step(self, sample: FloorSample) -> None:
        k = self.k_next
        try:
            outputs = self.stepper.step(sample, self.current_a)
        except MreseatError as err:
            self.finish(f"plant step {k} failed: {err}")
            return
        stamp_ns = round(k * 1e9 / self.rate_hz)
        self._sent_s = sent_s = self._clock()
        self.awaiting = True
        if self.realtime:
            self.replies.sent(sent_s)
            if self.monitor_command:
                self.commands.sent(sent_s)
        self._publish(outputs, k, stamp_ns)
        self.k_next = k + 1
        self.steps += 1

    def idle(self) -> bool:
        """Busy pacing: the latest state's loop has closed (its measured current arrived) and
        the next tick is not near; always True before the start and after the end."""
        if not self.started or self.finished:
            return True
        return not self.replies.pending and self.pacer.idle(self._clock())

    # ------------------------------------------------------------------ ending
    def finish(self, error: str) -> None:
        """End the run (once): ``error`` is ``""`` or why it failed."""
        if self.finished:
            return
        self.finished = True
        self.error = error
        self._on_finish(error)

    def latency_stats(self, last: int | None = None) -> dict[str, float]:
        """p50/p99/max [s] of the state -> current round trip (``latency_*``) and, in real
        time, of sensor-to-command (``command_latency_*``); NaN before any sample.

        ``last`` limits them to the most recent samples (the periodic diagnostics); over the
        whole run the step lateness p99/max are added.
        """
        stats = percentiles("latency", self.replies.latencies_s, last)
        if self.monitor_command:
            stats.update(percentiles("command_latency", self.commands.latencies_s, last))
        lateness = self.pacer.lateness_s
        if lateness and last is None:
            late = np.asarray(lateness)
            stats["step_lateness_p99_s"] = float(np.percentile(late, 99))
            stats["step_lateness_max_s"] = float(late.max())
        return stats

    def summary(self, *, bad_messages: int = 0,
                last: int | None = None) -> dict[str, float | int | str]:
        """Counters of the run and :meth:`latency_stats` (over the ``last`` samples);
        ``bad_messages``: the caller's count of messages it could not use."""
        wall_s = self._clock() - self.pacer.t0_s if self.started else 0.0
        replies, commands = self.replies, self.commands
        misses = self.pacer.deadline_misses
        return {
            "time_mode": self.settings.time_mode,
            "steps": self.steps,
            "simulated_s": self.steps / self.rate_hz,
            "wall_s": wall_s,
            "replies": replies.matched,
            "unmatched_replies": replies.unmatched,
            "unmatched_commands": commands.unmatched,
            # real time: states whose measured current / command had not arrived yet
            "awaiting_replies": len(replies.pending),
            "awaiting_commands": len(commands.pending),
            "expired_replies": replies.expired,
            "expired_commands": commands.expired,
            "late_commands": self.late_commands,
            "held_currents": self.held_currents,
            "deadline_misses": misses,
            "deadline_misses_per_10000": 1e4 * misses / self.steps if self.steps else 0.0,
            "floor_underruns": self.floor.underruns,
            "overflow_samples": self.floor.overflow_samples,
            "bad_messages": bad_messages,
            "error": self.error,
            **self.latency_stats(last),
        }
