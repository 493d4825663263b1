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

The run ends after ``duration_s`` (or the end of the floor record) and the reply to the last
state; the node's ``done`` future is then set (``on_exit: shutdown`` ends the launch).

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
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from geometry_msgs.msg import AccelStamped
from rclpy.clock import Clock as RosClock
from rclpy.clock_type import ClockType
from rclpy.timer import Timer
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from mreseat.plant_loop.loop import PlantLoop
from mreseat.plant_loop.silence import FAULT_TIMEOUT_S, SILENCE_PERIODS
from mreseat.runtime.managed_node import ManagedGraphNode
from mreseat.runtime.parameters import declare_parameters, param
from mreseat.runtime.spin import run_node
from mreseat_core.errors import ConfigError, MessageError, ParameterError
from mreseat_core.modes import TimeMode, require_time_mode
from mreseat_core.strict_json import strict_json
from mreseat_msgs_py.conversions import (
    SuspensionState,
    accel_to_msg,
    clock_to_msg,
    fill_accel_msg,
    fill_clock_msg,
)
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import (
    CLOCK,
    COIL_CURRENT,
    COIL_CURRENT_CMD,
    FLOOR_ACCEL,
    FLOOR_TRAJECTORY,
    HEAD_ACCEL,
    SEAT_ACCEL,
    SUSPENSION_STATE,
)
from mreseat_msgs_py.wire import (
    WIRE_FALLBACK_REASON,
    WIRE_PATH,
    current_from_cdr,
    floor_message_from_cdr,
    state_values_to_cdr,
)

if TYPE_CHECKING:
    from mreseat_plant.simulation.stepper import PlantStepper, StepOutputs

__all__ = ["PlantNode", "PlantNodeParameters", "build_stepper", "create_node", "main",
           "state_cdr_from_outputs", "state_from_outputs"]

PACINGS = ("thread", "timer", "busy")


@dataclass(frozen=True, slots=True)
class PlantNodeParameters:
    """Parameters of the plant node (simulation switches as in ``SimulationConfig``)."""

    rate_hz: float = param(1000.0, "Plant step rate [Hz] (thesis: 1 kHz)", low=1.0, high=100000.0)
    time_mode: TimeMode = param("lockstep", "lockstep (simulated time) or realtime (wall clock)")
    duration_s: float = param(
        0.0, "Simulated duration [s]; 0 = until the floor record ends", low=0.0, high=86400.0
    )
    discretisation: str = param("foh", "Plant discretisation: foh, zoh or euler (Eq. 5-14)")
    control_delay_steps: int = param(0, "Extra whole-step delay of the current", low=0, high=1000)
    mre_frequency: str = param("fixed", "MRE evaluation frequency: fixed or online")
    mre_freq_hz: float = param(10.0, "Fixed MRE evaluation frequency [Hz]", low=0.01, high=1000.0)
    mre_freq_time_constant_s: float = param(
        0.5, "Averaging time constant of the online frequency [s]", low=1e-3, high=100.0
    )
    current_resolution_a: float = param(
        1e-3, "Current quantum of the cached discrete plant levels [A]", low=1e-6, high=1.0
    )
    prewarm_levels: bool = param(
        False,
        "Discretise every current level before starting (real time: no expm in the loop; "
        "fixed MRE frequency only)",
    )
    initial_state: str = param("floor", "Initial state: floor (rigid start) or rest (zeros)")
    initial_current_a: float = param(0.0, "Coil current at t = 0 [A]", low=0.0, high=2.0)
    command_timeout_s: float = param(
        2.0, "Lock-step: wall time to wait for the reply to a state; then the run ends with "
        "an error naming the silent node and the step [s]",
        low=1e-4, high=3600.0,
    )
    startup_timeout_s: float = param(
        60.0, "Give up when the graph is not connected after this wall time [s]",
        low=0.1, high=3600.0,
    )
    startup_settle_s: float = param(
        1.0, "Wall time to wait after the graph is connected, for DDS matching [s]",
        low=0.0, high=60.0,
    )
    floor_timeout_s: float = param(
        10.0, "End the run when no floor sample arrives for this wall time [s]",
        low=0.01, high=3600.0,
    )
    floor_buffer_s: float = param(
        60.0, "Largest span of buffered floor samples ahead of the plant [s]",
        low=0.01, high=86400.0,
    )
    realtime_pacing: str = param(
        "thread",
        "Real time: thread (a pacing thread sleeping to absolute deadlines), timer "
        "(an executor timer) or busy (the executor is polled without sleeping and the plant "
        "ticks between events: no thread hand-off, one CPU kept busy; not with "
        "thread_priority)",
    )
    pairing_horizon_s: float = param(
        0.1,
        "Real time: a state unanswered for this long [s] is no longer paired with a later "
        "command or current (counted in expired_commands / expired_replies)",
        low=1e-3, high=60.0,
    )
    monitor_command: bool = param(
        True,
        "Also read coil/current_cmd (remapped like the driver's): real time, the "
        "sensor-to-command latency and the controller's silence; lock-step, whether a "
        "missing reply is the controller's or the coil driver's",
    )
    silence_periods: int = param(
        SILENCE_PERIODS,
        "Real time: ticks in a row without a measured current, command or floor sample that "
        "make its node silent (ERROR in /diagnostics)",
        low=1, high=100000,
    )
    fault_timeout_s: float = param(
        FAULT_TIMEOUT_S,
        "Real time: a silence lasting this long [s] ends the run with an error naming the "
        "node",
        low=1e-3, high=3600.0,
    )
    publish_clock: bool = param(True, "Publish /clock in lock-step mode")
    clock_period_steps: int = param(
        10, "Publish /clock every this many steps (10 = 100 Hz at 1 kHz)", low=1, high=100000
    )
    publish_sensor_topics: bool = param(True, "Publish floor/seat/head accel every step")
    wait_for_recorder: bool = param(False, "Start only when a recorder subscribes")
    summary_path: str = param("", "Write a JSON run summary (counters, latencies) here at the end")
    diagnostics_period_s: float = param(
        1.0, "Wall-clock period of /diagnostics [s] (0 = off)", low=0.0, high=60.0
    )

    def __post_init__(self) -> None:
        require_time_mode(self.time_mode)
        if self.realtime_pacing not in PACINGS:
            msg = (f"realtime_pacing={self.realtime_pacing!r} is invalid; "
                   f"expected one of {PACINGS}")
            raise ParameterError(msg)

    @property
    def dt_s(self) -> float:
        """Plant step [s]."""
        return 1.0 / self.rate_hz


def build_stepper(params: PlantNodeParameters) -> PlantStepper:
    """The library stepper (ideal coil: the coil model is the coil driver node's)."""
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.stepper import PlantStepper

    config = SimulationConfig(
        discretisation=params.discretisation,
        control_delay_steps=params.control_delay_steps,
        coil=None,
        mre_frequency=params.mre_frequency,
        mre_freq_hz=params.mre_freq_hz,
        mre_freq_time_constant_s=params.mre_freq_time_constant_s,
        initial_state=params.initial_state,
        initial_current_a=params.initial_current_a,
        current_resolution_a=params.current_resolution_a,
    )
    stepper = PlantStepper(config=config, dt_s=params.dt_s)
    if params.prewarm_levels and params.mre_frequency == "fixed":
        stepper.plant.level_table(params.mre_freq_hz)
    return stepper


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
        # One message object per publisher, refilled every step (publish serializes at once).
        self._accel_msgs = tuple(accel_to_msg(0, frame, 0.0) for frame in ("floor", "seat", "head"))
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
        if p.monitor_command:
            command_sub = self.create_subscription(
                Float64, COIL_CURRENT_CMD.name, self._on_command, qos_profile(COIL_CURRENT_CMD),
                raw=True)
            topics["command"] = command_sub.topic_name
        self.loop = PlantLoop(self.stepper, p, publish=self._publish_step,
                              on_finish=self._on_finish, report=self._report, topics=topics)
        self._pacer = self.loop.pacer
        self._wall = RosClock(clock_type=ClockType.STEADY_TIME)
        self._watchdog = self.create_timer(0.005, self._on_watchdog, clock=self._wall)  # [s]
        self._tick_timer: Timer | None = None
        self._pacing_thread: threading.Thread | None = None
        self._stop_pacing = threading.Event()
        # Callbacks and the pacing thread share the loop's state.
        self._lock = threading.RLock()
        self.start_diagnostics(p.diagnostics_period_s)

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
        deadline); floor samples are still buffered. The run is not finished (no error)."""
        with self._lock:
            self._stepping = False
            self._stop_pacing.set()
            if self._tick_timer is not None:
                self._tick_timer.cancel()
        if self.loop.started and not self.loop.finished:
            self.get_logger().info(f"stepping stopped at step {self.loop.k_next} ({reason})")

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
                loop.floor.mark_end(stamp_ns)
            else:
                loop.floor.add(chunk.stamp_ns, chunk.displacement_m, chunk.velocity_m_per_s,
                               chunk.accel_m_per_s2, loop.k_next)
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
            self.loop.current(value)

    def _on_command(self, data: bytes) -> None:
        """A command was delivered (real time: timed against the oldest unanswered state)."""
        now_s = time.monotonic()  # the delivery, not the end of a wait for the lock
        with self._lock:
            self.loop.command(now_s)

    # ------------------------------------------------------------------ stepping
    def _connected(self) -> bool:
        """Controller, coil driver (and recorder) matched at the DDS level, sample 0 here.

        Matched counts (``get_subscription_count``), not the ROS graph's discovery counts:
        a reader the writer has matched gets every sample (reliable), re-sent if needed.
        """
        subscribers = 2 if self.params.wait_for_recorder else 1
        if self._state_pub.get_subscription_count() < subscribers:
            return False
        if self._current_sub.get_publisher_count() < 1:
            return False
        if self.params.wait_for_recorder:
            pubs = [*self._accel_pubs, *([self._clock_pub] if self._clock_pub else [])]
            if any(pub.get_subscription_count() < 1 for pub in pubs):
                return False
        return 0 in self.loop.floor

    def _on_watchdog(self) -> None:
        if not self._stepping:
            return
        with self._lock:
            if self.loop.watchdog(self._connected):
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
            (floor_pub, seat_pub, head_pub), (floor_msg, seat_msg, head_msg) = (
                self._accel_pubs, self._accel_msgs)
            floor_pub.publish(fill_accel_msg(floor_msg, stamp_ns, outputs.floor.accel_m_per_s2))
            seat_pub.publish(fill_accel_msg(seat_msg, stamp_ns, outputs.seat_accel_m_per_s2))
            head_pub.publish(fill_accel_msg(head_msg, stamp_ns, outputs.head_accel_m_per_s2))

    # ------------------------------------------------------------------ ending
    def _on_finish(self, error: str) -> None:
        if self._tick_timer is not None:
            self._tick_timer.cancel()
        self._stop_pacing.set()
        if error:
            self.get_logger().error(error)
        else:
            self.get_logger().info(f"run complete: {self.loop.steps} steps")
        self.publish_diagnostics()
        if self.params.summary_path:
            path = Path(self.params.summary_path)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(strict_json(self.summary(), indent=2))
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
        """Counters of the run (also the ``/diagnostics`` values, over the ``last`` samples)."""
        return self.loop.summary(bad_messages=self.bad_messages, last=last)

    def diagnostic_status(self) -> tuple[str, str]:
        """OK / WARN / ERROR of the run (:func:`mreseat.plant_loop.health.plant_status`)."""
        return self.loop.status(self.bad_messages)

    def diagnostic_values(self) -> dict[str, float | int | str]:
        return {**super().diagnostic_values(), **self.summary(last=2000)}


def create_node(**kwargs: Any) -> PlantNode:
    """Build the node (used by the in-process launcher)."""
    return PlantNode(**kwargs)


def main(args: Sequence[str] | None = None) -> int:
    """Run the plant alone (``ros2 run mreseat plant``); exit 1 if the run failed."""
    holder: list[PlantNode] = []

    def factory() -> PlantNode:
        node = PlantNode()
        holder.append(node)
        return node

    code = run_node(factory, args)
    if code == 0 and holder and holder[0].failed:
        return 1
    return code


if __name__ == "__main__":
    raise SystemExit(main())
