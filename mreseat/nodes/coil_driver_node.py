"""Simulated coil driver node: ``coil/current_cmd`` in, ``coil/current`` (measured) out.

The node a real coil driver replaces (same ``std_msgs/Float64`` topics, nothing else
changes; see ``docs/node_graph.md``). At start it declares its current limit,
``max_current_a``, once on ``coil/current_limit`` (latched: transient local, depth 1), so the
controller commands within it and the plant and the recorder know it, also when they join
later. It wraps the coil model of the simulation core
(:mod:`mreseat_plant.simulation.coil`: first-order lag, slew limit, 0..2 A limit), so the
closed loop of the graph is the closed loop of the offline simulation. ``coil/current``
carries the *step-mean* current of each interval, the current the plant holds for the step
(what an averaging current sensor of a real driver reports).

Time modes (``time_mode``):

``lockstep``
    One measured current per received command: the model advances one control interval
    ``1/rate_hz`` per command, and the reply is published at once. There is no timer, so
    no watchdog: the plant paces the loop and detects a silent driver or controller itself.
``realtime``
    A wall-clock timer at ``rate_hz`` advances the model with the latest valid command (held
    when none arrived, counted as ``held_commands``) and publishes the measured current.

**Commands.** A command is valid when finite and within ``0..max_current_a``; any other is
rejected, counted (``rejected_commands``: ``non_finite_commands``, ``out_of_range_commands``,
``malformed_commands``; a non-finite or undecodable one is also a ``bad_message``), logged
(throttled) and never obeyed: the last valid command is held (in lock-step the reply to it
is the held command's current, so the loop stays closed). ``/diagnostics`` is WARN once a
command was rejected.

**Watchdog** (real time; :class:`mreseat.actuation.command_watchdog.CommandWatchdog`). When
the last valid command was above 0 A and no valid command has arrived for more than
``command_timeout_s`` (default 20 ms), the driver trips: it logs an error naming the silent
topic (its resolved, remapped name) and the time since its last valid and last message,
counts ``watchdog_trips``, raises ``/diagnostics`` to ERROR (published at once, and for as
long as the trip lasts) and ramps the coil to 0 A. The next valid command clears the trip:
the coil model continues from the ramp's current, the level is OK again. The silence is
timed by a deadline timer reset by every valid command (it fires ``command_timeout_s`` after
the last one) and by every tick, so the trip comes within ``command_timeout_s`` plus the
executor's wake-up delay of the last valid command, at most one period later. After a stall
of the driver's own process (a check more than 5 ms after the previous one) the decision
waits 2 ms for the commands queued meanwhile (``CommandWatchdog``'s ``stall_s`` /
``grace_s``): a driver that was not scheduled does not mistake its own pause for silence.

**The ramp to 0 A** (:class:`mreseat.actuation.zero_ramp.ZeroRamp`) falls at the lag
model's ``slew_rate_a_per_s`` (its amplifier's voltage limit; the L/R exponential alone
would never reach 0 A); the ideal model (no dynamics) and ``slew_rate_a_per_s = inf`` go to
0 A at once. The first ramp step is published at the trip, then one per period: the
published (step-mean) current is 0 A ``ceil(I / (S dt)) dt <= I / S + dt`` after it, for a
current ``I`` at the trip and the slew ``S``: 0 ms for the ideal model, 10 ms for the lag
model from 2 A at 200 A/s and 1 kHz. From the last valid command, the measured current is
therefore 0 A within ``command_timeout_s + ceil(I / (S dt)) dt`` (20 ms ideal, 30 ms lag
from 2 A), at most one period more when the tick sees the silence before the deadline timer
does (bound: ``command_timeout_s + I / S + 2 dt``, 21 / 32 ms), plus the executor's wake-up
delay (bench/bench_failsafe.py measures it).

**Lifecycle** (a managed node, :class:`~mreseat.runtime.managed_node.ManagedGraphNode`):
*configure* reads and validates the parameters (a bad one: FAILURE with its message) and
builds the coil model, the watchdog, the ramp and the topics; *inactive* it publishes no
current and obeys no command (``ignored_commands``); *activate* starts the timers (real time)
and the following of commands, from 0 A with the command reset on a re-activation;
*deactivate* is the ramp to 0 A below; ``autostart`` (default true) configures and activates
at start-up.

**Every stop ends on 0 A** (the ``deactivate`` transition, which every stop takes:
:meth:`~mreseat.runtime.managed_node.ManagedGraphNode.enter_fail_safe`, called by
:func:`mreseat.runtime.spin.spin_nodes` on the run's end, a signal, an error).
The driver logs the reason, ignores every command from then on (``ignored_commands``) and
ramps to 0 A the same way: in real time the first step at once and the timer publishes the
rest; in lock-step (no timer) it publishes the ramp's measured currents itself, one per
period of the ramp, nothing when the last published current is 0 A already (so a run whose
controller already commanded 0 A gains no message). :meth:`~CoilDriverNode.fail_safe_reached`
is True once a 0 A has been published and acknowledged by every reliable reader (or
:data:`FAIL_SAFE_ACK_WAIT_S` after it). The 0 A is published ``ceil(I / (S dt)) dt <= I / S
+ dt`` after the stop in real time (the ramp time at the slew limit plus at most one period:
at once for the ideal model, 10 ms for the lag model from 2 A at 200 A/s), at once in
lock-step. The last ``coil/current`` a run records is 0.0.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64

from mreseat.actuation.command_watchdog import (
    DEFAULT_COMMAND_TIMEOUT_S,
    CommandVerdict,
    CommandWatchdog,
)
from mreseat.actuation.zero_ramp import ZeroRamp
from mreseat.runtime.input_guard import (
    INPUT_RATE_FACTOR,
    input_burst,
    input_rate_hz,
    join_problems,
)
from mreseat.runtime.managed_node import ManagedGraphNode
from mreseat.runtime.parameters import declare_parameters, param
from mreseat.runtime.spin import run_node
from mreseat_core.errors import MessageError, ParameterError
from mreseat_core.modes import TimeMode, require_time_mode
from mreseat_msgs_py.conversions import current_to_msg
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import COIL_CURRENT, COIL_CURRENT_CMD, COIL_CURRENT_LIMIT
from mreseat_msgs_py.wire import (
    WIRE_FALLBACK_REASON,
    WIRE_PATH,
    current_from_cdr,
    current_to_cdr,
)

__all__ = [
    "FAIL_SAFE_ACK_WAIT_S",
    "CoilDriverNode",
    "CoilDriverNodeParameters",
    "build_coil",
    "create_node",
    "fail_safe_slew_a_per_s",
    "main",
]

COIL_MODELS = ("lag", "ideal")

FAIL_SAFE_ACK_WAIT_S = 0.05
"""After the 0 A of a stop, how long [s] :meth:`CoilDriverNode.fail_safe_reached` waits for
every reliable reader to acknowledge it (a stalled reader must not hold the stop)."""

_monotonic = time.monotonic


@dataclass(frozen=True, slots=True)
class CoilDriverNodeParameters:
    """Parameters of the simulated coil driver (see :mod:`mreseat_plant.simulation.coil`)."""

    model: str = param(
        "ideal", "Coil model: ideal (thesis: the command at once) or lag (L/R lag, slew, limit)"
    )
    time_constant_s: float = param(
        0.02, "L/R time constant of the lag model [s]", low=0.0, high=10.0
    )
    slew_rate_a_per_s: float = param(
        200.0, "Largest |dI/dt| of the lag model [A/s] (.inf = no limit); also the rate of "
        "its fail-safe ramp to 0 A (the ideal model goes to 0 A at once)"
    )
    max_current_a: float = param(2.0, "Upper current limit [A] (coil safe range), declared "
                                 "on coil/current_limit at start; commands outside "
                                 "0..max_current_a are rejected and counted",
                                 low=0.0, high=2.0)
    rate_hz: float = param(1000.0, "Driver update rate [Hz]", low=1.0, high=100000.0)
    time_mode: TimeMode = param("lockstep", "lockstep (one reply per command) or realtime (timer)")
    command_timeout_s: float = param(
        DEFAULT_COMMAND_TIMEOUT_S,
        "Real time: no valid command for this long [s] after one above 0 A -> ERROR and ramp "
        "to 0 A until commands return (watchdog; lock-step: none, the plant detects silence)",
        low=0.0005, high=60.0,
    )
    diagnostics_period_s: float = param(
        1.0, "Wall-clock period of /diagnostics [s] (0 = off)", low=0.0, high=60.0
    )
    input_rate_factor: float = param(
        INPUT_RATE_FACTOR, "Real time: commands admitted at most at input_rate_factor x "
        "rate_hz on average (bursts of 1 s of the loop); more are dropped unparsed, counted, WARN "
        "(0 = no limit; lock-step: none, each command is answered)", low=0.0, high=1000.0,
    )

    def __post_init__(self) -> None:
        require_time_mode(self.time_mode)
        if self.model not in COIL_MODELS:
            msg = f"model={self.model!r} is invalid; expected one of {COIL_MODELS}"
            raise ParameterError(msg)
        if not (0.0 < self.max_current_a <= 2.0):
            msg = (f"max_current_a={self.max_current_a!r} is out of range; "
                   "expected 0 < value <= 2 A")
            raise ParameterError(msg)


def build_coil(params: CoilDriverNodeParameters) -> Any:
    """The library coil driver model these parameters describe."""
    from mreseat_plant.simulation.coil import CoilDriverParameters, make_coil_driver

    if params.model == "ideal":
        return make_coil_driver(None, params.max_current_a)
    return make_coil_driver(
        CoilDriverParameters(
            time_constant_s=params.time_constant_s,
            slew_rate_a_per_s=params.slew_rate_a_per_s,
            max_current_a=params.max_current_a,
        )
    )


def fail_safe_slew_a_per_s(params: CoilDriverNodeParameters) -> float:
    """The rate [A/s] of the ramp to 0 A: the lag model's slew limit, ``inf`` (at once) for
    the ideal model."""
    return math.inf if params.model == "ideal" else float(params.slew_rate_a_per_s)


class CoilDriverNode(ManagedGraphNode):
    """Applies the coil model to each valid command and publishes the measured current;
    ramps to 0 A on a watchdog trip, on deactivate and on every stop (module docstring)."""

    _stopping = False
    _realtime = False
    activations = 0
    """Activations so far (a re-activation starts from 0 A with a fresh watchdog)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("coil_driver", **kwargs)  # autostart: configure + activate

    # -- lifecycle -------------------------------------------------------------------------
    def configure_node(self) -> None:
        """Parameters, coil model, watchdog, ramp, topics and (real time) the timers,
        stopped until :meth:`activate_node`."""
        self.params = declare_parameters(self, CoilDriverNodeParameters)
        self.coil = build_coil(self.params)
        self.coil.reset()
        self.dt_s = 1.0 / self.params.rate_hz
        self.watchdog = CommandWatchdog(self.params.command_timeout_s, self.params.max_current_a)
        self.ramp = ZeroRamp(fail_safe_slew_a_per_s(self.params), self.dt_s)
        self.commands = 0
        self.updates = 0
        self.held_commands = 0
        self.ignored_commands = 0
        """Commands received while not active (not obeyed)."""
        self.published_a = 0.0
        """The last measured current published [A]."""
        self.fail_safe_reason = ""
        """Why the driver stopped ('' while running)."""
        self._stopping = False
        self._zero_published_s: float | None = None
        self._pending_logs: list[tuple[str, str]] = []
        """``(level, text)`` log lines held until the coil is at 0 A (see :meth:`_log`)."""
        self._rejected_logged_s = -math.inf
        self._fresh = False
        self._realtime = self.params.time_mode == "realtime"
        # The limit this driver accepts and drives, declared once, latched (transient local):
        # the controller commands within it, the plant and the recorder know it. Published
        # before the coil/current publisher exists: the plant starts only once that one is
        # matched (and startup_settle_s later), so the declaration is out before the run.
        self._limit_pub = self.create_publisher(Float64, COIL_CURRENT_LIMIT.name,
                                                qos_profile(COIL_CURRENT_LIMIT))
        self._limit_pub.publish(current_to_msg(self.params.max_current_a))
        self._pub = self.create_publisher(Float64, COIL_CURRENT.name, qos_profile(COIL_CURRENT))
        self._sub = self.create_subscription(
            Float64, COIL_CURRENT_CMD.name, self._on_command, qos_profile(COIL_CURRENT_CMD),
            raw=True,  # parsed by mreseat_msgs_py.wire
        )
        self.command_topic = self._sub.topic_name
        """The resolved (remapped) command topic, the name the watchdog reports."""
        self._command_guard = self.guard_input(
            self.command_topic, input_rate_hz(self.params.input_rate_factor,
                                              self.params.rate_hz, self._realtime),
            burst=input_burst(self.params.rate_hz))
        self.record_path("wire", WIRE_PATH, WIRE_FALLBACK_REASON)
        self._tick_timer = None
        self._deadline_timer = None
        if self._realtime:
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self._tick_timer = self.create_timer(self.dt_s, self._on_tick, clock=wall)
            # fires command_timeout_s after the last valid command (reset by each one)
            self._deadline_timer = self.create_timer(self.params.command_timeout_s,
                                                     self._on_deadline, clock=wall)
            self._tick_timer.cancel()  # started by activate_node
            self._deadline_timer.cancel()
        self.start_diagnostics(self.params.diagnostics_period_s)
        # also warms rclpy's logger up: its first call took 25-140 ms here (later ones 1-4 ms)
        self.get_logger().info(
            f"{self.params.time_mode}, {self.params.model} coil, commands on "
            f"{self.command_topic!r} within 0..{self.params.max_current_a:g} A (declared on "
            f"{self._limit_pub.topic_name!r}); fail-safe ramp "
            f"to 0 A at {self.ramp.slew_rate_a_per_s:g} A/s"
            + (f"; watchdog command_timeout_s={self.params.command_timeout_s:g}"
               if self._realtime else "; no watchdog (lock-step)"))

    def activate_node(self) -> None:
        """Follow commands; a re-activation (after a deactivate) starts from the coil's
        present current (0 A once the ramp is done) with the command reset to 0 A."""
        if self.activations:
            self.coil.reset(self.ramp.current_a if self.ramp.active else 0.0)
            self.ramp.active = False
            self.watchdog = CommandWatchdog(self.params.command_timeout_s,
                                            self.params.max_current_a)
            self._stopping = False
            self._zero_published_s = None
            self._fresh = False
        self.activations += 1
        if self._tick_timer is not None and self._deadline_timer is not None:
            self._tick_timer.reset()
            self._deadline_timer.reset()

    def deactivate_node(self, reason: str) -> None:
        """The fail-safe: the ramp to 0 A of :meth:`_ramp_to_zero` (module docstring)."""
        self._ramp_to_zero(reason)

    # -- publishing ------------------------------------------------------------------------
    def _publish(self, current_a: float) -> None:
        self._pub.publish(current_to_cdr(current_a))
        self.published_a = current_a
        self.updates += 1
        if current_a == 0.0 and self._stopping and self._zero_published_s is None:
            self._zero_published_s = _monotonic()

    def _log(self, level: str, text: str) -> None:
        """Log ``text`` once the current is published and no ramp step is due.

        An rclpy log call costs 1-4 ms here (25-140 ms the first time): on the 1 kHz path it
        would stall the ramp to 0 A, so a line is held while a ramp is under way and written
        right after the step that reaches 0 A (at most the ramp's time later).
        """
        self._pending_logs.append((level, text))
        if not self.ramp.active or self.ramp.done:
            self._flush_logs()

    def _flush_logs(self) -> None:
        logs, self._pending_logs = self._pending_logs, []
        logger = self.get_logger()
        for level, text in logs:  # one call site per severity (rclpy requires it)
            if level == "error":
                logger.error(text)
            elif level == "warning":
                logger.warning(text)
            else:
                logger.info(text)

    def _update(self) -> None:
        """One period: a ramp step while tripped or stopping, else the coil model."""
        if self.ramp.active:
            self._publish(self.ramp.step()[1])
            if self._pending_logs and self.ramp.done:
                self._flush_logs()
            return
        # The step-mean current is what acts on the MRE during the interval (and what an
        # averaging current sensor reports); see mreseat_plant.simulation.coil.
        self._publish(float(self.coil.advance(self.watchdog.command_a, self.dt_s).mean_current_a))

    # -- commands --------------------------------------------------------------------------
    def _on_command(self, data: bytes) -> None:
        now_s = _monotonic()
        if not self._command_guard.admit(now_s):
            return  # a flood: dropped unparsed, counted (/diagnostics WARN)
        if not self.active:
            self.ignored_commands += 1
            if self._stopping and not self._realtime:
                self._update()  # lock-step: one reply per command, the ramp's (0 A) current
            return
        try:
            verdict = self.watchdog.offer(current_from_cdr(data), now_s)
        except MessageError as err:
            self.bad_message(self.command_topic, err)
            verdict = self._offer_undecodable(data, now_s)
        if verdict == "valid" or verdict == "resumed":
            self.commands += 1
            if verdict == "resumed":
                self._resume(now_s)
            if self._deadline_timer is not None:
                self._deadline_timer.reset()
            if self._realtime:
                self._fresh = True
            else:
                self._update()
            return
        if verdict == "out_of_range" and now_s - self._rejected_logged_s >= 1.0:
            # throttled here: rclpy's own throttle costs a log call's 1-4 ms every time
            self._rejected_logged_s = now_s
            self._log("warning",
                      f"rejected a command on {self.command_topic!r} "
                      f"({self.watchdog.out_of_range_commands} out of range so far, logged at "
                      f"most once a second): {self.watchdog.last_rejected}; holding "
                      f"{self.watchdog.command_a!r} A")
        if not self._realtime:
            self.held_commands += 1
            self._update()  # keep the loop closed with the held command

    def _offer_undecodable(self, data: bytes, now_s: float) -> CommandVerdict:
        """A command the wire parser refused: non-finite if it decodes to one, else
        malformed (the rare path: a second, general decode)."""
        try:
            value = float(deserialize_message(data, Float64).data)
        except Exception:  # any failure to decode is a malformed message
            return self.watchdog.offer_malformed(now_s)
        if math.isfinite(value):
            return self.watchdog.offer_malformed(now_s)
        return self.watchdog.offer(value, now_s)

    # -- the watchdog (real time) ------------------------------------------------------------
    def _on_tick(self) -> None:
        if not (self.active or self._stopping):
            return  # inactive, never activated: nothing is published
        now_s = _monotonic()
        tripped = not self._stopping and self.watchdog.check(now_s)
        if tripped:
            self._trip(now_s)  # the tick's update below is the ramp's first step
        if not self._fresh and not self.ramp.active:
            self.held_commands += 1
        self._fresh = False
        self._update()
        if tripped:
            self.defer(self.publish_diagnostics)  # ERROR at once, after the first step

    def _on_deadline(self) -> None:
        now_s = _monotonic()
        if not self._stopping and self.watchdog.check(now_s):
            self._trip(now_s)
            self._update()  # the first ramp step at once; the ticks publish the rest
            if self._tick_timer is not None:
                self._tick_timer.reset()
            self.defer(self.publish_diagnostics)  # ERROR at once, after the first step

    def _trip(self, now_s: float) -> None:
        """Start the ramp to 0 A (the caller publishes its first step, then the ERROR
        diagnostics); the log line is held until the ramp is done (:meth:`_log`)."""
        wd = self.watchdog
        current_a = self.coil.read()
        self.ramp.start(current_a, self.published_a)
        since = wd.since_message_s(now_s)
        last = (f"; last message {1e3 * since:.1f} ms ago ({wd.last_rejected}, rejected)"
                if since < wd.silent_s(now_s) else "")
        self._log(
            "error",
            f"watchdog: no valid command on {self.command_topic!r} for "
            f"{1e3 * wd.silent_s(now_s):.1f} ms (command_timeout_s="
            f"{self.params.command_timeout_s:g}){last}: ramping the coil from "
            f"{current_a:.3f} A to 0 A at {self.ramp.slew_rate_a_per_s:g} A/s "
            f"(watchdog_trips={wd.trips})",
        )

    def _resume(self, now_s: float) -> None:
        self.coil.reset(self.ramp.current_a)  # the model goes on from the ramp's current
        self.ramp.active = False
        self._log("warning",
                  f"watchdog: valid commands on {self.command_topic!r} are back (trip "
                  f"{self.watchdog.trips}): following {self.watchdog.command_a!r} A again")
        self.defer(self.publish_diagnostics)

    # -- fail-safe: 0 A on every stop ------------------------------------------------------
    def _ramp_to_zero(self, reason: str) -> None:
        """Ignore commands from now on and ramp the coil to 0 A (module docstring); called by
        the ``deactivate`` transition, which every stop takes
        (:meth:`~mreseat.runtime.managed_node.ManagedGraphNode.enter_fail_safe`)."""
        if self._stopping:
            return
        self._stopping = True
        self.fail_safe_reason = reason
        ramping = self.ramp.active  # tripped: the ramp goes on at its pace
        current_a = self.ramp.current_a if ramping else self.coil.read()
        if not ramping:
            self.ramp.start(current_a, self.published_a)
        if self._deadline_timer is not None:
            self._deadline_timer.cancel()
        self._log("info",
                  f"fail-safe ({reason}): ramping the coil from {current_a:.3f} A to 0 A at "
                  f"{self.ramp.slew_rate_a_per_s:g} A/s (0 A published within "
                  f"{1e3 * self.ramp.time_to_zero_s(current_a):.1f} ms); commands ignored from "
                  "now")
        if self.ramp.done:
            self._zero_published_s = _monotonic()
            return
        if self._realtime:
            if ramping:
                return
            self._update()  # the first ramp step now; the timer publishes the rest
            if self._tick_timer is not None:
                self._tick_timer.reset()
            return
        # lock-step: no timer; publish the ramp's measured currents, one per period
        for _ in range(self.ramp.steps_to_zero(current_a)):
            self._update()
            if self.ramp.done:
                break

    def fail_safe_reached(self) -> bool:
        """True once 0 A has been published and acknowledged by every reliable reader (or
        :data:`FAIL_SAFE_ACK_WAIT_S` passed since); at once for a driver that was never
        activated (it published nothing)."""
        if not self._stopping and not self.active:
            return True
        if not (self._stopping and self.ramp.done) or self._zero_published_s is None:
            return False
        if self._pending_logs:
            self._flush_logs()
        if _monotonic() - self._zero_published_s >= FAIL_SAFE_ACK_WAIT_S:
            return True
        return bool(self._pub.wait_for_all_acked(Duration(nanoseconds=0)))

    # -- diagnostics -----------------------------------------------------------------------
    def diagnostic_status(self) -> tuple[str, str]:
        """ERROR while the watchdog is tripped, WARN once a command was rejected (or a bad
        message counted), else OK; after a stop the message names the fail-safe."""
        level, message = super().diagnostic_status()
        wd = self.watchdog
        if wd.tripped:
            level = "error"
            message = (f"watchdog: no valid command on {self.command_topic} for "
                       f"{wd.silent_s(_monotonic()):.3f} s: coil ramped to 0 A")
        elif wd.rejected_commands:
            level = "warn"
            message = (f"{wd.rejected_commands} commands rejected on {self.command_topic} "
                       f"(last: {wd.last_rejected})")
        message = join_problems(message, self.input_problems())
        if self._stopping:
            message = "; ".join(m for m in (f"fail-safe: 0 A ({self.fail_safe_reason})",
                                            message) if m)
        return level, message

    def diagnostic_values(self) -> dict[str, float | int | str]:
        values = super().diagnostic_values()
        wd = self.watchdog
        values.update(
            commands=self.commands,
            updates=self.updates,
            held_commands=self.held_commands,
            command_a=wd.command_a,
            current_a=self.published_a,
            current_limit_a=self.params.max_current_a,
            rejected_commands=wd.rejected_commands,
            out_of_range_commands=wd.out_of_range_commands,
            non_finite_commands=wd.non_finite_commands,
            malformed_commands=wd.malformed_commands,
            ignored_commands=self.ignored_commands,
        )
        if self._realtime:
            values.update(command_timeout_s=wd.timeout_s, watchdog_tripped=int(wd.tripped),
                          watchdog_trips=wd.trips)
            if wd.last_valid_s is not None:  # no age before the first valid command
                values["command_age_s"] = wd.silent_s(_monotonic())
        return values


def create_node(**kwargs: Any) -> CoilDriverNode:
    """Build the node (used by the in-process launcher)."""
    return CoilDriverNode(**kwargs)


def main(args: Sequence[str] | None = None) -> int:
    """Run the simulated coil driver alone (``ros2 run mreseat coil_driver``)."""
    return run_node(CoilDriverNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
