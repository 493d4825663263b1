"""The plant's run as a state machine: start-up, lock-step or real-time stepping, the end.

:class:`PlantLoop` holds everything the plant node decides, with no ROS in it: the node
feeds it the parsed messages and the timer and pacing events, and it calls back to publish
a step's outputs, to report a fault and to end the run. Every call is made with the node's
lock held (the callbacks and a pacing thread share the state).

``lockstep``
    Step 0 is taken once the run starts; step ``k`` once the reply (one measured current) to
    step ``k-1``'s state arrived and floor sample ``k`` is buffered: the loop of the offline
    :func:`mreseat_plant.simulation.run.simulate`. A missing reply is a fault: no reply
    within ``command_timeout_s`` (wall; ``first_reply_timeout_s`` for step 0, which may wait
    for the discovery between controller and driver) ends the run with an error naming the
    silent node and the step: the controller when no command for that state was seen on the
    monitored ``coil/current_cmd`` (``monitor_command``), else the coil driver. A reply that
    comes after that is discarded and counted (``late_replies``), never paired with a later
    state. The run so ends at most ``command_timeout_s`` (+ one watchdog period, 5 ms) after
    the last reply; the node then stops (fail-safe, linger, drain). A watchdog call that
    comes more than :data:`OWN_STALL_S` after the previous one (the plant's own process was
    stalled) decides nothing: the replies queued meanwhile are taken first.
``realtime``
    Each :meth:`PlantLoop.tick` takes every step due by the wall clock
    (:class:`~mreseat.plant_loop.pacer.Pacer`) with the latest received current (held when
    none arrived since the last step: ``held_currents``, no alarm: healthy runs hold often)
    and the floor sample of the step (the last one again when it has not arrived:
    ``floor_underruns``). Commands and measured currents are paired with the states by
    :class:`~mreseat.plant_loop.reply_pairing.ReplyPairing` (a reply after its state's
    ``pairing_horizon_s`` is discarded and counted in ``late_replies``). Each input is a
    :class:`~mreseat.plant_loop.silence.SilenceWatch`: ``silence_periods`` ticks in a row
    without a measured current (coil driver), a command (controller, once one was seen) or
    a floor sample (excitation) make it silent: reported at once (``report("error", ...)``,
    ERROR in ``/diagnostics``, counted); when it resumes it is reported again (the level
    stays WARN for the rest of the run). A silence that lasts ``fault_timeout_s`` ends the
    run with an error naming the node.

The run ends once ``duration_s`` (or the floor record) is used up: in lock-step after the
reply to the last state, in real time when the step after the last falls due; or, not as a
fault, when the node is stopped (:meth:`PlantLoop.stop`). However it ends, the node then
publishes the end-of-run marker on ``suspension/state``. It fails when
the graph does not connect within ``startup_timeout_s``, when the floor stream is silent for
``floor_timeout_s`` with the next sample missing, on a fault above, or when a step fails.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Protocol

import numpy as np

from mreseat.plant_loop.floor_buffer import FloorBuffer
from mreseat.plant_loop.health import plant_status
from mreseat.plant_loop.pacer import Pacer
from mreseat.plant_loop.progress import RunProgress
from mreseat.plant_loop.reply_pairing import ReplyPairing
from mreseat.plant_loop.silence import SilenceWatch
from mreseat.plant_loop.stats import percentiles
from mreseat_core.errors import MreseatError
from mreseat_core.modes import TimeMode

if TYPE_CHECKING:
    from mreseat_plant.excitation.profiles import FloorSample
    from mreseat_plant.simulation.stepper import PlantStepper, StepOutputs

__all__ = ["NOT_CONNECTED_HINT", "OWN_STALL_S", "PlantLoop", "PlantLoopSettings", "PublishStep",
           "Report"]

PublishStep = Callable[["StepOutputs", int, int], None]
"""Publishes one step: ``(outputs, k, stamp_ns)``."""

Report = Callable[[str, str], None]
"""Receives ``(level, message)`` of an event to log and publish at once: ``"error"`` when an
input goes silent, ``"info"`` when it resumes."""

OWN_STALL_S = 0.1
"""A watchdog call more than this long [s] after the previous one (the plant's own process
was stalled, e.g. descheduled on a loaded VM; the watchdog runs every 5 ms) takes no
lock-step timeout decision: the replies that arrived meanwhile are received first."""

NOT_CONNECTED_HINT = (
    ": is every node of the graph running (the launch output names one that exited), do they "
    "share ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE, and does DDS discovery work on "
    "this host (a firewall, or no multicast on the loopback interface, blocks it; "
    "docs/node_graph.md, 'When the graph does not connect')?")
"""What to check when the graph never connects (appended to the start-up error)."""

DEFAULT_TOPICS = {"current": "coil/current", "command": "coil/current_cmd",
                  "floor": "floor/trajectory"}
"""The plant's input topics before remapping (the node passes the resolved names)."""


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
    def first_reply_timeout_s(self) -> float: ...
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
    @property
    def silence_periods(self) -> int: ...
    @property
    def fault_timeout_s(self) -> float: ...


class PlantLoop:
    """The plant's stepping decisions (see the module docstring).

    Parameters
    ----------
    stepper : PlantStepper
        The plant, reset.
    settings : PlantLoopSettings
        Rate, time mode, duration, timeouts and the silence rule.
    publish : callable
        Called with ``(outputs, k, stamp_ns)`` after step ``k`` [ns: ``k / rate_hz``].
    on_finish : callable
        Called once when the run ends, with ``""`` or the reason it failed.
    report : callable
        Receives ``(level, message)`` when a real-time input goes silent or resumes.
    topics : mapping, optional
        The resolved names of the ``"current"``, ``"command"`` and ``"floor"`` inputs (used
        in the messages; default the names before remapping).
    clock : callable, optional
        Wall clock [s] (default ``time.monotonic``).
    """

    def __init__(self, stepper: PlantStepper, settings: PlantLoopSettings, *,
                 publish: PublishStep, on_finish: Callable[[str], None], report: Report,
                 topics: Mapping[str, str] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        from mreseat_plant.excitation.profiles import FloorSample

        s = settings
        self.settings = s
        self.stepper = stepper
        self.rate_hz = s.rate_hz
        self.realtime = s.time_mode == "realtime"
        self.monitor_command = s.monitor_command
        self.topics = {**DEFAULT_TOPICS, **(topics or {})}
        self.max_steps = round(s.duration_s * s.rate_hz) if s.duration_s > 0.0 else None
        self.floor = FloorBuffer(s.rate_hz, s.floor_buffer_s, clock=clock)
        self.replies = ReplyPairing(s.pairing_horizon_s)
        """The measured currents (``coil/current``): the round trip."""
        self.commands = ReplyPairing(s.pairing_horizon_s)
        """The controller's commands (``coil/current_cmd``, real time): sensor-to-command."""
        self.pacer = Pacer(s.rate_hz)
        periods = s.silence_periods
        self.watch_current = SilenceWatch("coil_driver", self.topics["current"], periods)
        self.watch_command = SilenceWatch("controller", self.topics["command"], periods)
        self.watch_floor = SilenceWatch("excitation", self.topics["floor"], periods,
                                        missing="no floor sample for the step")
        self.k_next = 0
        """Index of the next step (also the number of steps taken)."""
        self.current_a = s.initial_current_a
        """The latest received current [A], applied at the next step."""
        self.awaiting = False
        """A step was published and (lock-step) its reply has not come."""
        self.started = False
        self.finished = False
        self.error = ""
        self.stop_reason = ""
        """Why and where a stop (:meth:`stop`) ended the run; ``""`` otherwise."""
        self.fault_node = ""
        """The node named by a fault (``coil_driver``, ``controller``, ``excitation``)."""
        self.fault_step: int | None = None
        """Lock-step: the step whose state got no reply; real time: the step at the end."""
        self.fault_topic = ""
        self.steps = 0
        self.commands_seen = 0
        """Commands received on the monitored ``coil/current_cmd``."""
        self.late_commands = 0
        """Lock-step states whose reply did not come within ``command_timeout_s`` (the first
        ends the run)."""
        self.held_currents = 0
        self._sample_cls: type[FloorSample] = FloorSample
        self._publish = publish
        self._on_finish = on_finish
        self._report = report
        self._clock = clock
        self._fresh_current = False
        self._sent_s = 0.0
        self._created_s = clock()
        self._last_watchdog_s: float | None = None
        self._connected_s: float | None = None

    @property
    def watches(self) -> tuple[SilenceWatch, SilenceWatch, SilenceWatch]:
        """The real-time inputs in the order a fault names them: controller first (a silent
        controller also silences a driver that answers each command), coil driver,
        excitation."""
        return (self.watch_command, self.watch_current, self.watch_floor)

    # ------------------------------------------------------------------ inputs
    def current(self, value_a: float) -> None:
        """A measured current arrived: hold it; lock-step: take the next step."""
        now = self._clock()
        if self.finished:
            if self.late_commands:
                self.replies.record_late()  # lock-step: its state timed out, the run ended
            return
        self.current_a = value_a
        self._fresh_current = True
        if self.realtime:
            self.replies.answer(now)
            self.watch_current.arrived(now)
            return
        if self.awaiting:
            self.replies.record(now - self._sent_s)
            self.awaiting = False
            self.step_if_ready()
        else:
            self.replies.record_unmatched()

    def command(self, now_s: float) -> None:
        """A command on the monitored ``coil/current_cmd`` was delivered at ``now_s`` [s]:
        real time: time it against the oldest unanswered state; lock-step: count it (the
        command for state ``k`` is the ``k+1``-th)."""
        if self.finished:
            return
        self.commands_seen += 1
        if self.realtime:
            self.commands.answer(now_s)
            self.watch_command.arrived(now_s)

    def watchdog(self, connected: Callable[[], bool],
                 waiting_for: Callable[[], str] | None = None) -> bool:
        """The periodic check: start-up, lock-step reply timeout, floor starvation.

        Before the start, ``connected()`` tells whether the graph is connected; the run
        starts ``startup_settle_s`` after it first was. Returns True when the caller is to
        start the run now (:meth:`start`, then the pacing). ``waiting_for()`` names what is
        still missing, for the error when the graph never connects.
        """
        if self.finished:
            return False
        s = self.settings
        now = self._clock()
        previous, self._last_watchdog_s = self._last_watchdog_s, now
        if not self.started:
            if self._connected_s is None:
                if connected():
                    self._connected_s = now
                elif now - self._created_s > s.startup_timeout_s:
                    missing = waiting_for() if waiting_for is not None else ""
                    self.finish(f"graph not connected after {s.startup_timeout_s} s"
                                f"{f' ({missing})' if missing else ''}{NOT_CONNECTED_HINT}")
                return False
            return now - self._connected_s >= s.startup_settle_s
        if previous is not None and now - previous > OWN_STALL_S:
            return False  # the plant itself stalled: receive what is queued first
        if not self.realtime and self.awaiting and now - self._sent_s > self._reply_timeout_s():
            self._reply_timed_out(now)
            return False
        if self.floor.starving(self.k_next, now, s.floor_timeout_s):
            self._fault("excitation", self.k_next, self.topics["floor"],
                        f"excitation silent: no floor sample {self.k_next} on "
                        f"{self.topics['floor']} for {s.floor_timeout_s} s")
        return False

    def _reply_timeout_s(self) -> float:
        """How long [s] the newest state waits for its reply: ``first_reply_timeout_s`` for
        step 0, whose command may reach the driver only through the reliable protocol's
        repair, seconds later, when the controller's writer and the driver's reader were
        still matching (the start-up gate sees only the plant's own matches; docs/
        node_graph.md, QoS), ``command_timeout_s`` for every later step."""
        s = self.settings
        return s.first_reply_timeout_s if self.k_next == 1 else s.command_timeout_s

    def _reply_timed_out(self, now_s: float) -> None:
        """Lock-step: the reply to the newest state did not come: a fault naming the node."""
        k = self.k_next - 1  # the step whose state is unanswered
        name = "first_reply_timeout_s" if k == 0 else "command_timeout_s"
        waited = f"{now_s - self._sent_s:.3f} s ({name} {self._reply_timeout_s()} s)"
        self.late_commands += 1
        command_topic, current_topic = self.topics["command"], self.topics["current"]
        if self.monitor_command and self.commands_seen > k:
            node, topic = "coil_driver", current_topic
            why = (f"coil_driver silent: the command for the state of step {k} came on "
                   f"{command_topic}, no measured current on {current_topic} for {waited}")
        elif self.monitor_command and (self.commands_seen > 0 or k == 0):
            node, topic = "controller", command_topic
            why = (f"controller silent: no command on {command_topic} for the state of step "
                   f"{k} for {waited}")
        else:
            node, topic = "coil_driver", current_topic
            how = ("monitor_command is off" if not self.monitor_command else
                   f"the monitor of {command_topic} received no command all run: is it "
                   "remapped like the driver's?")
            why = (f"coil_driver or controller silent: no measured current on "
                   f"{current_topic} for the state of step {k} for {waited} ({how})")
        self._fault(node, k, topic, f"lock-step step {k}: {why}")

    def _fault(self, node: str, step: int, topic: str, error: str) -> None:
        self.fault_node, self.fault_step, self.fault_topic = node, step, topic
        self.finish(error)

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
        """Real time: take every step due by the wall clock (catch up, count misses), then
        judge the inputs' silence."""
        if self.finished:
            return
        now = self._clock()
        pacer, floor = self.pacer, self.floor
        due = pacer.due(now)
        k_first, underruns = self.k_next, floor.underruns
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
        if self.k_next > k_first and not self.finished:
            self._judge_silence(now, floor.underruns == underruns)

    def _judge_silence(self, now_s: float, floor_delivered: bool) -> None:
        """After a tick that took steps: update each input's watch, report changes, end the
        run on a silence that lasted ``fault_timeout_s``."""
        command = self.watch_command
        self.watch_floor.last_message_s = self.floor.last_arrival_s
        judged = [(self.watch_current, None), (self.watch_floor, floor_delivered)]
        if self.monitor_command and command.last_message_s is not None:
            judged.insert(0, (command, None))  # judged once a command was seen
        for watch, delivered in judged:
            was_silent = watch.silent
            if watch.ticked(now_s, delivered):
                self._report("error", f"{self._describe(watch, now_s)} at step "
                                      f"{self.k_next - 1}")
            elif was_silent and not watch.silent:
                self._report("info", f"{watch.node} resumed on {watch.topic} at step "
                                     f"{self.k_next - 1}")
        timeout_s = self.settings.fault_timeout_s
        for watch in self.watches:
            if watch.silent and watch.silent_for_s(now_s) >= timeout_s:
                k = self.k_next - 1
                self._fault(watch.node, k, watch.topic,
                            f"real time step {k}: {self._describe(watch, now_s)}, longer "
                            f"than fault_timeout_s ({timeout_s} s)")
                return

    def _describe(self, watch: SilenceWatch, now_s: float) -> str:
        text = watch.describe(now_s)
        if watch is self.watch_current and self.watch_command.silent:
            text += " (the controller is silent too)"
        return text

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

    def stop(self, reason: str) -> None:
        """The node is being stopped (a signal, the launcher): end the run now, not as a
        fault. Stepping and the silence judgement end here, so the actuation path going to
        0 A around the same time is not reported as a silent node; ``stop_reason`` in the
        summary says why and at which step. No-op once the run has ended."""
        if self.finished:
            return
        self.stop_reason = f"stopped at step {self.k_next} ({reason})"
        self.finish("")

    def status(self, bad_messages: int = 0) -> tuple[str, str]:
        """``(level, message)`` of ``/diagnostics``
        (:func:`~mreseat.plant_loop.health.plant_status`)."""
        now = self._clock()
        silent = [self._describe(w, now) for w in self.watches if w.silent]
        return plant_status(
            fault=self.error, silent=[] if self.finished else silent,
            silences=sum(w.events for w in self.watches), bad_messages=bad_messages,
            late_replies=self.replies.late + self.commands.late,
            deadline_misses=self.pacer.deadline_misses, steps=self.steps)

    def latency_stats(self, last: int | None = None) -> dict[str, float]:
        """p50/p99/max [s] of the state -> current round trip (``latency_*``) and, in real
        time, of sensor-to-command (``command_latency_*``); NaN before any sample.

        ``last`` limits them to the most recent samples (the periodic diagnostics); over the
        whole run the step lateness p99/max are added.
        """
        stats = percentiles("latency", self.replies.latencies_s, last)
        if self.monitor_command and self.realtime:
            stats.update(percentiles("command_latency", self.commands.latencies_s, last))
        lateness = self.pacer.lateness_s
        if lateness and last is None:
            late = np.asarray(lateness)
            stats["step_lateness_p99_s"] = float(np.percentile(late, 99))
            stats["step_lateness_max_s"] = float(late.max())
        return stats

    def progress(self) -> RunProgress:
        """How far the run is (:mod:`mreseat.plant_loop.progress`): the steps taken of
        ``duration_s * rate_hz`` (or of the floor record, once its end marker came), the
        simulated time and the wall time since the start."""
        if not self.finished:
            state = "running" if self.started else "waiting"
        else:
            state = "failed" if self.error else "stopped" if self.stop_reason else "finished"
        steps = self.max_steps
        end = self.floor.end_index
        if end is not None:
            steps = end if steps is None else min(steps, end)
        wall_s = self._clock() - self.pacer.t0_s if self.started else 0.0
        return RunProgress(state, self.steps, steps, self.steps / self.rate_hz, wall_s)

    def summary(self, *, bad_messages: int = 0,
                last: int | None = None) -> dict[str, float | int | str]:
        """Counters of the run and :meth:`latency_stats` (over the ``last`` samples);
        ``bad_messages``: the caller's count of messages it could not use."""
        wall_s = self._clock() - self.pacer.t0_s if self.started else 0.0
        replies, commands = self.replies, self.commands
        misses = self.pacer.deadline_misses
        level, message = self.status(bad_messages)
        watches = {"current": self.watch_current, "command": self.watch_command,
                   "floor": self.watch_floor}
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
            "late_replies": replies.late,
            "late_command_replies": commands.late,
            "late_commands": self.late_commands,
            "commands_seen": self.commands_seen,
            "held_currents": self.held_currents,
            **{f"longest_gap_ticks_{n}": w.longest_gap_ticks for n, w in watches.items()},
            **{f"silences_{w.node}": w.events for w in watches.values()},
            "deadline_misses": misses,
            "deadline_misses_per_10000": 1e4 * misses / self.steps if self.steps else 0.0,
            "floor_underruns": self.floor.underruns,
            "overflow_samples": self.floor.overflow_samples,
            "rejected_floor_chunks": self.floor.rejected_chunks,
            "rejected_floor_samples": self.floor.rejected_samples,
            "bad_messages": bad_messages,
            "level": level,
            "status": message,
            "error": self.error,
            "stop_reason": self.stop_reason,
            "fault_node": self.fault_node,
            "fault_step": -1 if self.fault_step is None else self.fault_step,
            "fault_topic": self.fault_topic,
            **self.latency_stats(last),
        }
