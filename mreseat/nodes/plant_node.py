"""Plant node: the 6-DOF human/seat/MRE simulation as the sensors of a rig.

A thin shell around :class:`mreseat.plant_loop.loop.PlantLoop` (the run's decisions, no
ROS) and :class:`mreseat_plant.simulation.stepper.PlantStepper` (the physics). It feeds the
loop the floor samples streamed on ``floor/trajectory``, the *measured* coil current from
``coil/current`` and (real time) the delivery of ``coil/current_cmd``, and publishes what
the loop steps: ``suspension/state`` (what the controller sees), the accelerometer topics
and, in lock-step mode, ``/clock``.

The coil model is not in this node: the stepper runs with the ideal coil (the received
current is clamped to the isolator's 0..2 A range and applied), the coil dynamics live in the
coil driver node or in the real driver that replaces it.

Time modes (``time_mode``; the rules are :mod:`mreseat.plant_loop.loop`'s):

``lockstep`` (default)
    Simulated time. Step 0 is published once everything is connected; step ``k`` is taken
    when the reply (one ``coil/current`` message) to step ``k-1``'s state arrived, exactly the
    loop of the offline :func:`mreseat_plant.simulation.run.simulate`, so a run is
    deterministic and equal to it. No reply within ``command_timeout_s`` (wall, default
    2 s) is a fault: the run ends with exit status 1 and an error (log, ``/diagnostics``
    ERROR, the summary's ``error`` / ``fault_node`` / ``fault_step``) naming the silent
    node and the step: the controller when no command for that state came on the
    monitored ``coil/current_cmd`` (``monitor_command``), else the coil driver. A reply
    after that is discarded (``late_replies``), never paired with a later state.
``realtime``
    Wall clock at ``rate_hz``: every tick takes the steps that are due (catching up after a
    late tick, counted in ``deadline_misses``) with the latest received current (held when
    no new one arrived: ``held_currents``). Two latencies are measured on this node's clock
    and published in ``/diagnostics`` (p50/p99/max): *sensor-to-command*, from publishing a
    state to the delivery of the controller's ``coil/current_cmd`` (the plant also reads that
    topic, as the coil driver does, with ``monitor_command``), and the *round trip* to the
    measured ``coil/current``, each reply paired with the oldest unanswered state within
    ``pairing_horizon_s`` (:class:`~mreseat.plant_loop.reply_pairing.ReplyPairing`).
    A measured current, a command (once one was seen) or a floor sample missing for
    ``silence_periods`` ticks in a row makes its node silent
    (:class:`~mreseat.plant_loop.silence.SilenceWatch`): logged, counted and published at
    once as ERROR in ``/diagnostics`` with the resolved topic and the time since its last
    message; a silence lasting ``fault_timeout_s`` ends the run with exit status 1 naming
    the node (the launcher then stops the graph: the controller and driver go to 0 A).
    The ticks come from a pacing thread sleeping to absolute deadlines
    (``realtime_pacing: thread``), an executor timer (``timer``) or, with ``busy``, from the
    executor's own loop polled without sleeping
    (:func:`~mreseat.runtime.spin.spin_nodes`): no thread hand-off and no wake-up on the
    loop's path, for one CPU kept busy.

The driver's latched ``coil/current_limit`` is recorded, measured currents above it are
counted (ERROR) and no declaration by the start is WARN
(:class:`~mreseat.plant_loop.current_limit.DeclaredLimit`); the plant applies at most 2 A.

The run ends after ``duration_s`` (or the end of the floor record) and the reply to the last
state; the node's ``done`` future is then set (``on_exit: shutdown`` ends the launch).
With ``progress_path`` (``mreseat launch`` sets it) the node rewrites a small record of how
far the run is there from a 4 Hz wall timer, off the loop's path, and once at the end
(:mod:`mreseat.plant_loop.progress`; the launcher's bar with the time left).

**Lifecycle** (a managed node, :class:`~mreseat.runtime.managed_node.ManagedGraphNode`):
*configure* validates the parameters (a bad one: FAILURE with its message) and builds the
stepper (prewarmed levels), the loop and the topics; *inactive* it does not step (floor
samples are buffered); *activate* lets the run start once the graph is connected;
*deactivate* stops stepping cleanly (the pacing ends, the run is not failed; it cannot resume:
a later activate is refused); ``autostart`` (default true) configures and activates at
start-up.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from geometry_msgs.msg import AccelStamped
from rclpy.clock import Clock as RosClock
from rclpy.clock_type import ClockType
from rclpy.subscription import Subscription
from rclpy.timer import Timer
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from mreseat.nodes.plant_parameters import PlantNodeParameters, build_stepper
from mreseat.plant_loop.current_limit import DeclaredLimit, merge_status
from mreseat.plant_loop.loop import PlantLoop
from mreseat.plant_loop.progress import PROGRESS_PERIOD_S, ProgressWriter
from mreseat.runtime.input_guard import InputGuard, input_burst, input_rate_hz
from mreseat.runtime.managed_node import ManagedGraphNode
from mreseat.runtime.parameters import declare_parameters
from mreseat.runtime.spin import run_node
from mreseat_core.errors import ConfigError, MessageError, ParameterError
from mreseat_core.strict_json import strict_json
from mreseat_msgs_py.conversions import (
    SuspensionState,
    clock_to_msg,
    current_limit_from_msg,
    fill_clock_msg,
)
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import (
    CLOCK,
    COIL_CURRENT,
    COIL_CURRENT_CMD,
    COIL_CURRENT_LIMIT,
    FLOOR_ACCEL,
    FLOOR_TRAJECTORY,
    HEAD_ACCEL,
    SEAT_ACCEL,
    SUSPENSION_STATE,
)
from mreseat_msgs_py.wire import (
    WIRE_FALLBACK_REASON,
    WIRE_PATH,
    accel_to_cdr,
    current_from_cdr,
    end_of_run_to_cdr,
    floor_message_from_cdr,
    state_values_to_cdr,
)

if TYPE_CHECKING:
    from mreseat_plant.simulation.stepper import StepOutputs

__all__ = ["PlantNode", "PlantNodeParameters", "build_stepper", "create_node", "main",
           "state_cdr_from_outputs", "state_from_outputs"]

_ACCEL_FRAMES = (FLOOR_ACCEL.frame_id, SEAT_ACCEL.frame_id, HEAD_ACCEL.frame_id)
"""``header.frame_id`` of ``floor/accel``, ``seat/accel``, ``head/accel`` (the contract's)."""


def state_from_outputs(outputs: StepOutputs, stamp_ns: int) -> SuspensionState:
    """The ``suspension/state`` content of one :class:`StepOutputs` (no arithmetic).

    Head and seat accelerations are the stepper's measured rows (the values its
    ``measurement()`` uses), so the controller node sees bit for bit what the offline loop's
    controller sees.
    """
    names = outputs.dof_names
    s, c, h = names.index("seat"), names.index("connector"), names.index("head")
    x, v, a = outputs.displacement_m, outputs.velocity_m_per_s, outputs.accel_m_per_s2
    floor = outputs.floor
    return SuspensionState(
        stamp_ns=stamp_ns,
        positions_m=(floor.displacement_m, x[s], x[c], x[h]),
        velocities_m_per_s=(floor.velocity_m_per_s, v[s], v[c], v[h]),
        accels_m_per_s2=(
            floor.accel_m_per_s2,
            outputs.seat_accel_m_per_s2,
            a[c],
            outputs.head_accel_m_per_s2,
        ),
        coil_current_a=outputs.coil_current_a,
    )


def state_cdr_from_outputs(outputs: StepOutputs, stamp_ns: int,
                           joints: tuple[int, int, int]) -> bytes:
    """``state_to_cdr(state_from_outputs(outputs, stamp_ns))`` without the SuspensionState
    (the per-step path).

    ``joints``: the seat, connector and head indices in ``outputs.dof_names``.
    """
    x, v = outputs.displacement_m, outputs.velocity_m_per_s
    s, c, h = joints
    floor = outputs.floor
    return state_values_to_cdr(
        stamp_ns, floor.displacement_m, x[s], x[c], x[h],
        floor.velocity_m_per_s, v[s], v[c], v[h],
        floor.accel_m_per_s2, outputs.seat_accel_m_per_s2, outputs.accel_m_per_s2[c],
        outputs.head_accel_m_per_s2, outputs.coil_current_a)


class PlantNode(ManagedGraphNode):
    """Steps the plant per floor sample and measured current (see the module docstring)."""

    linger_s = 1.0  # keep the state writer alive after the run for a lagging recorder
    _busy = False
    _stepping = False
    """True while active: the run starts and steps (floor samples are buffered meanwhile)."""
    _pacing_thread: threading.Thread | None = None
    _progress: ProgressWriter | None = None
    """The progress file (``progress_path``; None: off, or its last document written)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("plant", **kwargs)  # autostart: configure + activate

    # ------------------------------------------------------------------ lifecycle
    def configure_node(self) -> None:
        """Parameters, the stepper (and its prewarmed levels), the loop, the topics; the
        run starts only once active (and the graph is connected)."""
        self.params = p = declare_parameters(self, PlantNodeParameters)
        realtime = p.time_mode == "realtime"
        self._busy = realtime and p.realtime_pacing == "busy"
        if self._busy and self.scheduling.thread_priority > 0:
            msg = (f"realtime_pacing='busy' with thread_priority={self.scheduling.thread_priority}"
                   ": a SCHED_FIFO thread that never sleeps starves the process's DDS threads"
                   "; expected thread_priority=0 with busy pacing (or pacing 'thread')")
            raise ParameterError(msg)
        self.stepper = build_stepper(p)
        self.stepper.reset()
        names = self.stepper.plant.dof_names
        self._joints = (names.index("seat"), names.index("connector"), names.index("head"))
        self._clock_period_steps = p.clock_period_steps

        self.record_path("wire", WIRE_PATH, WIRE_FALLBACK_REASON)
        self._state_pub = self.create_publisher(
            JointTrajectory, SUSPENSION_STATE.name, qos_profile(SUSPENSION_STATE)
        )
        self._accel_pubs = [
            self.create_publisher(AccelStamped, spec.name, qos_profile(spec))
            for spec in (FLOOR_ACCEL, SEAT_ACCEL, HEAD_ACCEL)
        ] if p.publish_sensor_topics else []
        self._clock_msg = clock_to_msg(0)
        self._clock_pub = (self.create_publisher(Clock, CLOCK.name, qos_profile(CLOCK))
                           if p.publish_clock and not realtime else None)
        # the per-step inputs arrive serialized (raw) and are parsed by mreseat_msgs_py.wire
        self._floor_sub = self.create_subscription(
            JointTrajectory, FLOOR_TRAJECTORY.name, self._on_floor, qos_profile(FLOOR_TRAJECTORY),
            raw=True)
        self._current_sub = self.create_subscription(
            Float64, COIL_CURRENT.name, self._on_current, qos_profile(COIL_CURRENT), raw=True)
        topics = {"current": self._current_sub.topic_name,
                  "floor": self._floor_sub.topic_name}
        self._command_sub: Subscription | None = None
        self._command_guard: InputGuard | None = None
        if p.monitor_command:
            self._command_sub = command_sub = self.create_subscription(
                Float64, COIL_CURRENT_CMD.name, self._on_command, qos_profile(COIL_CURRENT_CMD),
                raw=True)
            topics["command"] = command_sub.topic_name
            # a flood on the command topic would take the loop's CPU in the pairing (issue 12);
            # the burst is a second of the loop: the backlog of the plant's own stall is paired
            self._command_guard = self.guard_input(
                command_sub.topic_name,
                input_rate_hz(p.input_rate_factor, p.rate_hz, p.time_mode == "realtime"),
                burst=input_burst(p.rate_hz))
        self.loop = PlantLoop(self.stepper, p, publish=self._publish_step,
                              on_finish=self._on_finish, report=self._report, topics=topics)
        # the driver's declared current limit (latched); measured currents are held to it
        self._limit_sub = self.create_subscription(
            Float64, COIL_CURRENT_LIMIT.name, self._on_limit, qos_profile(COIL_CURRENT_LIMIT))
        self.limit = DeclaredLimit(self.stepper.plant.max_current_a,
                                   self._limit_sub.topic_name, topics["current"])
        self._pacer = self.loop.pacer
        self._wall = RosClock(clock_type=ClockType.STEADY_TIME)
        self._watchdog = self.create_timer(0.005, self._on_watchdog, clock=self._wall)  # [s]
        self._tick_timer: Timer | None = None
        self._pacing_thread: threading.Thread | None = None
        self._stop_pacing = threading.Event()
        # Callbacks and the pacing thread share the loop's state.
        self._lock = threading.RLock()
        self.start_diagnostics(p.diagnostics_period_s)
        self._progress_lock = threading.Lock()
        if p.progress_path:  # a timer off the loop's path, like the diagnostics
            try:
                self._progress = ProgressWriter(Path(p.progress_path))
            except OSError as err:
                self.get_logger().warning(
                    f"cannot write the progress file {p.progress_path!r}: {err}")
            else:
                self._write_progress()
                self.create_timer(PROGRESS_PERIOD_S, lambda: self.defer(self._write_progress),
                                  clock=self._wall)

    def activate_node(self) -> None:
        """Start the run once the graph is connected; a run that was stopped by a deactivate
        cannot resume (its states and replies are gone): refused."""
        if self.loop.started:
            msg = (f"the run was stopped at step {self.loop.k_next} (deactivated or ended); "
                   "a new run needs a new plant node")
            raise ConfigError(msg)
        self._stepping = True

    def deactivate_node(self, reason: str) -> None:
        """Stop stepping cleanly: no new step, the pacing stops (the thread ends at its next
        deadline), and the run ends here, not as a fault (:meth:`PlantLoop.stop`: the silence
        judgement ends too, so the actuation going to 0 A meanwhile is not reported as a
        silent node; the summary's ``stop_reason`` says where), with the end-of-run marker.
        A run that ended cannot be activated again (:meth:`activate_node`)."""
        with self._lock:
            self._stepping = False
            self._stop_pacing.set()
            if self._tick_timer is not None:
                self._tick_timer.cancel()
            if self.loop.started and not self.loop.finished:
                self.get_logger().info(f"stepping stopped at step {self.loop.k_next} ({reason})")
            self.loop.stop(reason)

    # ------------------------------------------------------------------ inputs
    def _on_floor(self, data: bytes) -> None:
        # streamed ahead: in a busy-loop process parsed in the loop's idle window
        self.defer(lambda: self._on_floor_now(data))

    def _on_floor_now(self, data: bytes) -> None:
        if not self.configured:
            return  # cleaned up meanwhile (a deferred job)
        with self._lock:
            loop = self.loop
            loop.floor.arrived()
            try:
                stamp_ns, chunk = floor_message_from_cdr(data)
            except MessageError as err:
                self.bad_message(FLOOR_TRAJECTORY.name, err)
                return
            if len(chunk) == 0:  # end-of-record marker, stamped with the last sample's time
                accepted = loop.floor.mark_end(stamp_ns)
            else:
                accepted = loop.floor.add(chunk.stamp_ns, chunk.displacement_m,
                                          chunk.velocity_m_per_s, chunk.accel_m_per_s2,
                                          loop.k_next)
            if not accepted:  # out of sequence (FloorBuffer): counted, never used
                self.bad_message(FLOOR_TRAJECTORY.name, MessageError(loop.floor.last_rejection))
            if self._stepping:
                loop.step_if_ready()

    def _on_current(self, data: bytes) -> None:
        if not self._stepping:
            return  # inactive: no step (lock-step: a reply is what takes the next step)
        with self._lock:
            try:
                value = current_from_cdr(data)
            except MessageError as err:
                self.bad_message(COIL_CURRENT.name, err)
                return
            if self.limit.measured(value):  # the first measured current above the limit
                self._report("error", self.limit.describe_over_limit())
            self.loop.current(value)

    def _on_limit(self, msg: Float64) -> None:
        """The driver declared its current limit (once, latched; again after a restart)."""
        with self._lock:
            try:
                limit_a = current_limit_from_msg(msg)
            except MessageError as err:
                self.bad_message(self._limit_sub.topic_name, err)
                return
            step, started = self.loop.k_next, self.loop.started
            self.limit.declare(limit_a, step)
        self.get_logger().info(
            f"coil driver declares a current limit of {limit_a:g} A on "
            f"{self._limit_sub.topic_name!r}"
            + (f" at step {step}, after the start" if started else ""))

    def _on_command(self, data: bytes) -> None:
        """A command was delivered (real time: timed against the oldest unanswered state)."""
        now_s = time.monotonic()  # the delivery, not the end of a wait for the lock
        if self._command_guard is not None and not self._command_guard.admit(now_s):
            return  # over the rate limit: counted by the guard, never paired
        with self._lock:
            self.loop.command(now_s)

    # ------------------------------------------------------------------ stepping
    def _connected(self) -> bool:
        """Controller, coil driver (and recorder) matched at the DDS level, sample 0 here.

        Matched counts (``get_subscription_count``), not the ROS graph's discovery counts:
        a reader the writer has matched gets every sample (reliable), re-sent if needed;
        less the best-effort readers the graph shows (the live view's bridge), which may
        lose samples and are none of the readers the run waits for.
        """
        # the controller (and the recorder): a best-effort reader (the live view's bridge)
        # stands in for neither
        subscribers = 2 if self.params.wait_for_recorder else 1
        if self.reliable_subscription_count(self._state_pub) < subscribers:
            return False
        if self._current_sub.get_publisher_count() < 1:
            return False
        if self._command_sub is not None and self._command_sub.get_publisher_count() < 1:
            return False  # the controller's command writer, matched at the monitor
        if self.params.wait_for_recorder:
            pubs = [*self._accel_pubs, *([self._clock_pub] if self._clock_pub else [])]
            if any(self.reliable_subscription_count(pub) < 1 for pub in pubs):
                return False
        return 0 in self.loop.floor

    def _waiting_for(self) -> str:
        """What :meth:`_connected` still misses, in words (the start-up error)."""
        missing = []
        readers = 2 if self.params.wait_for_recorder else 1
        matched = self.reliable_subscription_count(self._state_pub)
        if matched < readers:
            who = ("the controller and the recorder, which reads the states once it has "
                   "matched the writers of the commands and of the coil current"
                   if readers == 2 else "the controller")
            missing.append(f"{matched} of {readers} readers of {self._state_pub.topic_name} "
                           f"({who})")
        if self._current_sub.get_publisher_count() < 1:
            missing.append(f"no coil driver publishing {self._current_sub.topic_name}")
        if self._command_sub is not None and self._command_sub.get_publisher_count() < 1:
            missing.append(f"no controller publishing {self._command_sub.topic_name}")
        if 0 not in self.loop.floor:
            missing.append(f"no floor sample from the excitation on "
                           f"{self._floor_sub.topic_name}")
        return "; ".join(missing) or "the recorder has not matched every recorded topic"

    def _on_watchdog(self) -> None:
        if not self._stepping:
            return
        with self._lock:
            if self.loop.watchdog(self._connected, self._waiting_for):
                self._start()

    def _report(self, level: str, message: str) -> None:
        """An input went silent (``"error"``) or resumed: log it, publish ``/diagnostics``
        now (not at the next period)."""
        # one call site per severity (rclpy refuses a call site that changes severity)
        if level == "error":
            self.get_logger().error(message)
        else:
            self.get_logger().info(message)
        self.publish_diagnostics()

    def _start(self) -> None:
        p = self.params
        self.limit.run_started()
        self.loop.start()
        self.get_logger().info(f"graph connected; stepping ({p.time_mode})")
        if not self.loop.realtime:
            self.loop.step_if_ready()
        elif self._busy:
            self._pacer.schedule(0)  # poll() ticks from the executor's busy loop
        elif p.realtime_pacing == "timer":
            self._tick_timer = self.create_timer(p.dt_s, self._on_tick, clock=self._wall)
            self._on_tick()
        else:
            # The GIL is handed over every 5 ms by default: far too coarse for a 1 ms loop.
            sys.setswitchinterval(1e-4)
            self._pacing_thread = threading.Thread(target=self._pace, name="plant_pacer",
                                                   daemon=True)
            self._pacing_thread.start()

    def _on_tick(self) -> None:
        self.loop.tick()

    def _pace(self) -> None:
        """Real-time pacing thread: sleep to each absolute deadline, then take due steps."""
        loop, pacer = self.loop, self._pacer
        k = 0
        while not loop.finished and not self._stop_pacing.is_set():
            delay = pacer.deadline_s(k) - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
            with self._lock:
                if not self._stepping:
                    break
                self._on_tick()
            k = max(k + 1, loop.k_next)

    def wants_busy_loop(self) -> bool:
        return self._busy

    def idle(self) -> bool:
        """Busy pacing: :meth:`PlantLoop.idle`; always True with other pacings."""
        return not self._busy or self.loop.idle()

    def poll(self) -> None:
        """Busy pacing: once the next step's deadline has passed, take the due steps."""
        if not self._stepping or time.monotonic() < self._pacer.next_tick_s:
            return
        loop = self.loop
        if not loop.started or loop.finished:
            return
        with self._lock:
            self._on_tick()
        self._pacer.schedule(loop.k_next)

    def _publish_step(self, outputs: StepOutputs, k: int, stamp_ns: int) -> None:
        if self._clock_pub is not None and k % self._clock_period_steps == 0:
            self._clock_pub.publish(fill_clock_msg(self._clock_msg, stamp_ns))
        self._state_pub.publish(state_cdr_from_outputs(outputs, stamp_ns, self._joints))
        if self._accel_pubs:
            floor_pub, seat_pub, head_pub = self._accel_pubs
            floor_frame, seat_frame, head_frame = _ACCEL_FRAMES
            floor_pub.publish(accel_to_cdr(stamp_ns, floor_frame, outputs.floor.accel_m_per_s2))
            seat_pub.publish(accel_to_cdr(stamp_ns, seat_frame, outputs.seat_accel_m_per_s2))
            head_pub.publish(accel_to_cdr(stamp_ns, head_frame, outputs.head_accel_m_per_s2))

    def _write_progress(self) -> None:
        """Rewrite the progress file (:mod:`mreseat.plant_loop.progress`); after the run's
        last document, and after a failed write (said once), nothing. The timer (executor)
        and the end of the run (maybe the pacing thread) never write at once, and a
        snapshot taken before the last document is not written after it; the loop's lock is
        not held while writing."""
        if self._progress is None:
            return
        with self._lock:
            progress = self.loop.progress()
        with self._progress_lock:
            writer = self._progress
            if writer is None:
                return
            last = progress.state not in ("waiting", "running")
            try:
                writer.write(progress)
            except (OSError, ValueError) as err:
                last = True
                self.get_logger().warning(
                    f"cannot write the progress file {str(writer.path)!r}: {err}")
            if last:
                self._progress = None
                writer.close()

    # ------------------------------------------------------------------ ending
    def _on_finish(self, error: str) -> None:
        if self._tick_timer is not None:
            self._tick_timer.cancel()
        self._stop_pacing.set()
        # the end-of-run marker: the controller commands 0 A instead of tripping on silence
        stamp_ns = round(self.loop.k_next * 1e9 / self.loop.rate_hz)
        self._state_pub.publish(end_of_run_to_cdr(stamp_ns))
        if error:
            self.get_logger().error(error)
        elif self.loop.stop_reason:
            self.get_logger().info(f"run {self.loop.stop_reason}: {self.loop.steps} steps")
        else:
            self.get_logger().info(f"run complete: {self.loop.steps} steps")
        self.publish_diagnostics()
        if self.params.summary_path:
            path = Path(self.params.summary_path)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(strict_json(self.summary(), indent=2))
        self._write_progress()
        self.done.set_result(not error)

    def close(self) -> None:
        """Stop the pacing thread (on shutdown before the run ended)."""
        self._stepping = False
        if not self.configured:
            return
        self._stop_pacing.set()
        if self._pacing_thread is not None:
            self._pacing_thread.join(timeout=1.0)

    @property
    def failed(self) -> str:
        """Why the run failed (``""`` if it did not): the single-process launcher's exit
        code."""
        return self.loop.error if self.configured else ""

    def summary(self, last: int | None = None) -> dict[str, float | int | str]:
        """Counters of the run (also the ``/diagnostics`` values, over the ``last`` samples)
        and the driver's current limit (``DeclaredLimit.summary``)."""
        level, status = self.diagnostic_status()
        return {**self.loop.summary(bad_messages=self.bad_messages, last=last),
                **self.limit.summary(), "level": level, "status": status}

    def diagnostic_status(self) -> tuple[str, str]:
        """OK / WARN / ERROR of the run (:func:`mreseat.plant_loop.health.plant_status`) and
        of the driver's current limit (:meth:`DeclaredLimit.status`): the worse wins."""
        inputs = self.input_problems()
        return merge_status(self.loop.status(self.bad_messages), self.limit.status(),
                            ("warn" if inputs else "ok", inputs))

    def diagnostic_values(self) -> dict[str, float | int | str]:
        return {**super().diagnostic_values(), **self.summary(last=2000)}


def create_node(**kwargs: Any) -> PlantNode:
    """Build the node (used by the in-process launcher)."""
    return PlantNode(**kwargs)


def main(args: Sequence[str] | None = None) -> int:
    """Run the plant alone (``ros2 run mreseat plant``); exit 1 if the run failed."""
    return run_node(PlantNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
