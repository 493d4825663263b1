"""Plant node: the 6-DOF human/seat/MRE simulation as the sensors of a rig.

A thin shell around :class:`mreseat_plant.simulation.stepper.PlantStepper`. It buffers the
floor samples streamed on ``floor/trajectory`` (keyed by sample index), steps the plant with
the *measured* coil current from ``coil/current`` and publishes ``suspension/state`` (what
the controller sees), the accelerometer topics and, in lock-step mode, ``/clock``.

The coil model is not in this node: the stepper runs with the ideal coil (the received
current is clamped to the isolator's 0..2 A range and applied), the coil dynamics live in the
coil driver node or in the real driver that replaces it.

Time modes (``time_mode``):

``lockstep`` (default)
    Simulated time. Step 0 is published once everything is connected; step ``k`` is taken
    when the reply (one ``coil/current`` message) to step ``k-1``'s state arrived, exactly the
    loop of the offline :func:`mreseat_plant.simulation.core.simulate`, so a run is
    deterministic and equal to it. No reply within ``command_timeout_s`` (wall) is a
    defined case: the last current is held, the step taken and ``late_commands`` counted.
    ``coil/current`` carries no sequence number (a plain ``std_msgs/Float64``, what a real
    driver publishes), so the next reply is taken as the reply to the newest state: a
    reply that was lost costs one held step; one that was merely later than the timeout
    would shift the pairing by a step, hence a timeout far above the loop's round trip.
``realtime``
    Wall clock at ``rate_hz``: every tick takes the steps that are due (catching up after a
    late tick, counted in ``deadline_misses``) with the latest received current (held when
    no new one arrived: ``held_currents``). Two latencies are measured on this node's clock
    and published in ``/diagnostics`` (p50/p99/max): *sensor-to-command*, from publishing a
    state to the delivery of the controller's ``coil/current_cmd`` (the plant also reads that
    topic, as the coil driver does, with ``monitor_command``), and the *round trip* to the
    measured ``coil/current``. Each message is paired with the oldest unanswered state (the
    controller answers every state once, in order, on reliable topics), so a reply later
    than the next tick is still measured, not dropped from the statistics. A state left
    unanswered for ``pairing_horizon_s`` (one the controller never got, e.g. after a stall
    longer than the topic's KEEP_LAST history) is dropped from the pairing and counted
    (``expired_*``), so one lost state cannot shift the pairing for the rest of the run.
    The ticks come from a pacing thread sleeping to absolute deadlines
    (``realtime_pacing: thread``), an executor timer (``timer``) or, with ``busy``, from the
    executor's own loop polled without sleeping
    (:func:`~mreseat.nodes.runtime.spin_nodes`): no thread hand-off and no wake-up on
    the loop's path, the lowest latency here, for one CPU kept busy.

The run ends after ``duration_s`` (or the end of the floor record) and the reply to the last
state; the node's ``done`` future is then set (``on_exit: shutdown`` ends the launch).
"""

from __future__ import annotations

import itertools
import json
import math
import sys
import threading
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from geometry_msgs.msg import AccelStamped
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from mreseat.runtime.graph_node import GraphNode
from mreseat.runtime.parameters import declare_parameters, param
from mreseat.runtime.spin import run_node
from mreseat_core.errors import MreseatError, ParameterError
from mreseat_core.modes import TimeMode, require_time_mode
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
from mreseat_msgs_py.wire import current_from_cdr, floor_message_from_cdr, state_values_to_cdr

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
        "fixed MRE frequency only; about 11 s at 1 mA resolution)",
    )
    initial_state: str = param("floor", "Initial state: floor (rigid start) or rest (zeros)")
    initial_current_a: float = param(0.0, "Coil current at t = 0 [A]", low=0.0, high=2.0)
    command_timeout_s: float = param(
        2.0, "Lock-step: wall time to wait for a reply before holding the last current [s]",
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
        "(an executor timer; jitters by ~1 ms here) or busy (the executor is polled without "
        "sleeping and the plant ticks between events: lowest latency, one CPU kept busy; "
        "not with thread_priority)",
    )
    pairing_horizon_s: float = param(
        0.1,
        "Real time: a state unanswered for this long [s] is no longer paired with a later "
        "command or current (counted in expired_commands / expired_replies)",
        low=1e-3, high=60.0,
    )
    monitor_command: bool = param(
        True,
        "Real time: also read coil/current_cmd to measure the sensor-to-command latency",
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


def build_stepper(params: PlantNodeParameters) -> Any:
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


def state_from_outputs(outputs: Any, stamp_ns: int) -> SuspensionState:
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


def state_cdr_from_outputs(outputs: Any, stamp_ns: int,
                           joints: tuple[int, int, int]) -> bytes:
    """``state_to_cdr(state_from_outputs(outputs, stamp_ns))`` without the SuspensionState.

    ``joints``: the seat, connector and head indices in ``outputs.dof_names``. The plant
    node's per-step path (~2 us instead of ~6 us).
    """
    x, v = outputs.displacement_m, outputs.velocity_m_per_s
    s, c, h = joints
    floor = outputs.floor
    return state_values_to_cdr(
        stamp_ns, floor.displacement_m, x[s], x[c], x[h],
        floor.velocity_m_per_s, v[s], v[c], v[h],
        floor.accel_m_per_s2, outputs.seat_accel_m_per_s2, outputs.accel_m_per_s2[c],
        outputs.head_accel_m_per_s2, outputs.coil_current_a)


class PlantNode(GraphNode):
    """Steps the plant per floor sample and measured current (see the module docstring)."""

    linger_s = 1.0  # keep the state writer alive after the run for a lagging recorder

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("plant", **kwargs)
        from mreseat_plant.excitation.profiles import FloorSample

        self._sample_cls = FloorSample
        self.params = declare_parameters(self, PlantNodeParameters)
        self.stepper = build_stepper(self.params)
        self.stepper.reset()
        names = self.stepper.plant.dof_names
        self._joints = (names.index("seat"), names.index("connector"), names.index("head"))
        p = self.params
        self.rate_hz = p.rate_hz
        self._realtime = p.time_mode == "realtime"
        self._monitor_command = self._realtime and p.monitor_command
        self._busy = self._realtime and p.realtime_pacing == "busy"
        self._next_tick_s = math.inf
        self._idle_margin_s = 0.4 * p.dt_s
        if self._busy and self.scheduling.thread_priority > 0:
            msg = (f"realtime_pacing='busy' with thread_priority={self.scheduling.thread_priority}"
                   ": a SCHED_FIFO thread that never sleeps starves the process's DDS threads"
                   "; expected thread_priority=0 with busy pacing (or pacing 'thread')")
            raise ParameterError(msg)
        self.max_steps = round(p.duration_s * p.rate_hz) if p.duration_s > 0.0 else None
        # floor samples by step index: (x0 [m], x0' [m/s], x0'' [m/s^2]); the FloorSample is
        # built when the step is taken, so a 50-sample chunk costs ~0.1 ms, not ~0.4 ms
        self.buffer: dict[int, tuple[float, float, float]] = {}
        self.end_index: int | None = None
        self.k_next = 0
        self.current_a = p.initial_current_a
        self.awaiting = False
        self.unmatched_replies = 0
        self.started = False
        self.failed = ""
        self.steps = 0
        self.late_commands = 0
        self.held_currents = 0
        self.deadline_misses = 0
        self.floor_underruns = 0
        self.overflow_samples = 0
        self.replies = 0
        self._fresh_current = False
        self._sent_s = 0.0
        self._last_floor_s = time.monotonic()
        self._created_s = time.monotonic()
        self._connected_s: float | None = None
        self._t0_s = 0.0
        self.latencies_s: deque[float] = deque(maxlen=200_000)
        self.command_latencies_s: deque[float] = deque(maxlen=200_000)
        self.unmatched_commands = 0
        # states unanswered for longer than pairing_horizon_s (e.g. lost to the controller
        # when a stall outlasted the topic's history): dropped from the FIFO pairing, which
        # would otherwise pair every later message with a state that many steps older
        self.expired_commands = 0
        self.expired_replies = 0
        self._horizon_s = p.pairing_horizon_s
        # real time: publish times of states still awaiting their command / measured current
        self._awaiting_command_s: deque[float] = deque(maxlen=10_000)
        self._awaiting_reply_s: deque[float] = deque(maxlen=10_000)
        self.lateness_s: deque[float] = deque(maxlen=200_000)
        self._last_floor_sample: Any = None

        self._state_pub = self.create_publisher(
            JointTrajectory, SUSPENSION_STATE.name, qos_profile(SUSPENSION_STATE)
        )
        self._accel_pubs = (
            [
                self.create_publisher(AccelStamped, spec.name, qos_profile(spec))
                for spec in (FLOOR_ACCEL, SEAT_ACCEL, HEAD_ACCEL)
            ]
            if p.publish_sensor_topics
            else []
        )
        # One message object per publisher, refilled every step (publish serializes at once).
        self._accel_msgs = tuple(accel_to_msg(0, frame, 0.0) for frame in ("floor", "seat", "head"))
        self._clock_msg = clock_to_msg(0)
        self._clock_pub = (
            self.create_publisher(Clock, CLOCK.name, qos_profile(CLOCK))
            if p.publish_clock and p.time_mode == "lockstep"
            else None
        )
        self._floor_sub = self.create_subscription(
            JointTrajectory, FLOOR_TRAJECTORY.name, self._on_floor, qos_profile(FLOOR_TRAJECTORY),
            raw=True,  # parsed by mreseat_msgs_py.wire (rclpy: ~0.7 ms per 50-point chunk)
        )
        self._current_sub = self.create_subscription(
            Float64, COIL_CURRENT.name, self._on_current, qos_profile(COIL_CURRENT),
            raw=True,  # parsed by mreseat_msgs_py.wire
        )
        if self._monitor_command:
            self._command_sub = self.create_subscription(
                Float64, COIL_CURRENT_CMD.name, self._on_command, qos_profile(COIL_CURRENT_CMD),
                raw=True,
            )
        self._wall = RosClock(clock_type=ClockType.STEADY_TIME)
        self._watchdog = self.create_timer(0.005, self._on_watchdog, clock=self._wall)
        self._tick_timer: Any = None
        self._pacer: threading.Thread | None = None
        self._stop_pacer = threading.Event()
        # Callbacks and the pacing thread share the floor buffer and the held current.
        self._lock = threading.RLock()
        self.start_diagnostics(p.diagnostics_period_s)

    # ------------------------------------------------------------------ inputs
    def _index(self, stamp_ns: int) -> int:
        return round(stamp_ns * self.rate_hz * 1e-9)

    def _on_floor(self, data: bytes) -> None:
        # streamed ahead: in a busy-loop process parsed in the loop's idle window
        self.defer(lambda: self._on_floor_now(data))

    def _on_floor_now(self, data: bytes) -> None:
        with self._lock:
            self._on_floor_locked(data)

    def _on_floor_locked(self, data: bytes) -> None:
        self._last_floor_s = time.monotonic()
        try:
            stamp_ns, chunk = floor_message_from_cdr(data)
        except ParameterError as err:
            self.bad_message(FLOOR_TRAJECTORY.name, err)
            return
        if len(chunk) == 0:  # end-of-record marker, stamped with the last sample's time
            self.end_index = self._index(stamp_ns) + 1
            self._try_step()
            return
        limit = self.k_next + round(self.params.floor_buffer_s * self.rate_hz)
        indices = np.rint(chunk.stamp_ns * self.rate_hz * 1e-9).astype(np.int64).tolist()
        for k, x, v, a in zip(indices, chunk.displacement_m.tolist(),
                              chunk.velocity_m_per_s.tolist(), chunk.accel_m_per_s2.tolist(),
                              strict=True):
            if k < self.k_next or k in self.buffer:
                continue
            if k > limit:
                self.overflow_samples += 1
                continue
            self.buffer[k] = (x, v, a)
        self._try_step()

    def _on_current(self, data: bytes) -> None:
        with self._lock:
            self._on_current_locked(data)

    def _on_current_locked(self, data: bytes) -> None:
        try:
            value = current_from_cdr(data)
        except ParameterError as err:
            self.bad_message(COIL_CURRENT.name, err)
            return
        now = time.monotonic()
        self.current_a = value
        self._fresh_current = True
        if self._realtime:
            self.expired_replies += _expire(self._awaiting_reply_s, now - self._horizon_s)
            if self._awaiting_reply_s:
                self.latencies_s.append(now - self._awaiting_reply_s.popleft())
                self.replies += 1
            else:
                self.unmatched_replies += 1
            return
        if self.awaiting:
            self.latencies_s.append(now - self._sent_s)
            self.replies += 1
            self.awaiting = False
            self._try_step()  # lock-step (real time returned above)
        else:
            # A second reply to one state (a driver publishing at its own rate): it updates
            # the held current only.
            self.unmatched_replies += 1

    def _on_command(self, data: bytes) -> None:
        """Real time: a command was delivered; time it against the oldest unanswered state."""
        now = time.monotonic()
        with self._lock:
            self.expired_commands += _expire(self._awaiting_command_s, now - self._horizon_s)
            if self._awaiting_command_s:
                self.command_latencies_s.append(now - self._awaiting_command_s.popleft())
            else:
                self.unmatched_commands += 1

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
        return 0 in self.buffer

    def _on_watchdog(self) -> None:
        with self._lock:
            self._on_watchdog_locked()

    def _on_watchdog_locked(self) -> None:
        if self.done.done():
            return
        now = time.monotonic()
        if not self.started:
            if self._connected_s is None:
                if self._connected():
                    self._connected_s = now
                elif now - self._created_s > self.params.startup_timeout_s:
                    self._finish(f"graph not connected after {self.params.startup_timeout_s} s")
                return
            if now - self._connected_s >= self.params.startup_settle_s:
                self._start()
            return
        late = now - self._sent_s > self.params.command_timeout_s
        if self.params.time_mode == "lockstep" and self.awaiting and late:
            # Defined case: hold the last current, count it, go on.
            self.late_commands += 1
            self.awaiting = False
            self.get_logger().warning(
                f"no coil/current reply within {self.params.command_timeout_s} s at step "
                f"{self.k_next}; holding {self.current_a} A ({self.late_commands} late)",
                throttle_duration_sec=1.0,
            )
            self._try_step()
        starving = now - self._last_floor_s > self.params.floor_timeout_s
        if self.k_next not in self.buffer and starving:
            self._finish(f"no floor sample {self.k_next} for {self.params.floor_timeout_s} s")

    def _start(self) -> None:
        self.started = True
        self._t0_s = time.monotonic()
        self.get_logger().info(f"graph connected; stepping ({self.params.time_mode})")
        if self.params.time_mode == "lockstep":
            self._try_step()
        elif self.params.realtime_pacing == "busy":
            self._next_tick_s = self._t0_s  # poll() ticks from the executor's busy loop
        elif self.params.realtime_pacing == "timer":
            self._tick_timer = self.create_timer(
                self.params.dt_s, self._on_tick, clock=self._wall
            )
            self._on_tick()
        else:
            # The GIL is handed over every 5 ms by default: far too coarse for a 1 ms loop.
            sys.setswitchinterval(1e-4)
            self._pacer = threading.Thread(target=self._pace, name="plant_pacer", daemon=True)
            self._pacer.start()

    def _pace(self) -> None:
        """Real-time pacing thread: sleep to each absolute deadline, then take due steps."""
        dt = self.params.dt_s
        k = 0
        while not self.done.done() and not self._stop_pacer.is_set():
            wake = self._t0_s + k * dt
            delay = wake - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
            with self._lock:
                self._on_tick()
            k = max(k + 1, self.k_next)

    def wants_busy_loop(self) -> bool:
        return self._busy

    def idle(self) -> bool:
        """Busy pacing: the latest state's loop has closed (its measured current arrived)
        and the next tick is more than 0.4 periods away; always before the start."""
        if not self._busy or not self.started or self.done.done():
            return True
        return (not self._awaiting_reply_s
                and self._next_tick_s - time.monotonic() > self._idle_margin_s)

    def poll(self) -> None:
        """Busy pacing: once the next step's deadline has passed, take the due steps."""
        if not self.started or self.done.done() or time.monotonic() < self._next_tick_s:
            return
        with self._lock:
            self._on_tick()
        self._next_tick_s = self._t0_s + self.k_next * self.params.dt_s

    def _finished_stepping(self) -> bool:
        if self.max_steps is not None and self.k_next >= self.max_steps:
            return True
        return self.end_index is not None and self.k_next >= self.end_index

    def _try_step(self) -> None:
        if not self.started or self.awaiting or self.done.done():
            return
        if self._finished_stepping():
            self._finish("")
            return
        raw = self.buffer.pop(self.k_next, None)
        if raw is None:
            return  # wait for the floor stream
        self._step(self._sample_cls(self.k_next / self.rate_hz, *raw))

    def _step(self, sample: Any) -> None:
        k = self.k_next
        try:
            outputs = self.stepper.step(sample, self.current_a)
        except MreseatError as err:
            self._finish(f"plant step {k} failed: {err}")
            return
        stamp_ns = round(k * 1e9 / self.rate_hz)
        self._sent_s = time.monotonic()
        self.awaiting = True
        if self._realtime:
            self._awaiting_reply_s.append(self._sent_s)
            if self._monitor_command:
                self._awaiting_command_s.append(self._sent_s)
        if self._clock_pub is not None and k % self.params.clock_period_steps == 0:
            self._clock_pub.publish(fill_clock_msg(self._clock_msg, stamp_ns))
        # serialized with struct (mreseat_msgs_py.wire): ~2 us instead of ~15 us
        self._state_pub.publish(state_cdr_from_outputs(outputs, stamp_ns, self._joints))
        if self._accel_pubs:
            (floor_pub, seat_pub, head_pub), (floor_msg, seat_msg, head_msg) = (
                self._accel_pubs,
                self._accel_msgs,
            )
            floor_pub.publish(fill_accel_msg(floor_msg, stamp_ns, outputs.floor.accel_m_per_s2))
            seat_pub.publish(fill_accel_msg(seat_msg, stamp_ns, outputs.seat_accel_m_per_s2))
            head_pub.publish(fill_accel_msg(head_msg, stamp_ns, outputs.head_accel_m_per_s2))
        self._last_floor_sample = sample
        self.k_next = k + 1
        self.steps += 1

    def _on_tick(self) -> None:
        """Real-time: take every step due by the wall clock (catch up, count misses).

        Step ``k`` is due at ``t0 + k dt``; taken more than one step late it is a deadline
        miss (simulated time stays equal to wall time: late steps are caught up, not
        dropped).
        """
        if self.done.done():
            return
        now = time.monotonic()
        dt = self.params.dt_s
        due = math.floor((now - self._t0_s) * self.rate_hz) + 1
        while self.k_next < due and not self.done.done():
            if self._finished_stepping():
                self._finish("")
                return
            lateness = now - (self._t0_s + self.k_next * dt)
            self.lateness_s.append(lateness)
            if lateness > dt:
                self.deadline_misses += 1
            if not self._fresh_current and self.k_next > 0:
                self.held_currents += 1
            self._fresh_current = False
            raw = self.buffer.pop(self.k_next, None)
            if raw is None:
                if self._last_floor_sample is None:
                    return
                self.floor_underruns += 1
                last = self._last_floor_sample
                raw = (last.displacement_m, last.velocity_m_per_s, last.accel_m_per_s2)
            sample = self._sample_cls(self.k_next / self.rate_hz, *raw)
            self.awaiting = False
            self._step(sample)

    # ------------------------------------------------------------------ ending
    def _finish(self, error: str) -> None:
        if self.done.done():
            return
        if self._tick_timer is not None:
            self._tick_timer.cancel()
        self._stop_pacer.set()
        self.failed = error
        if error:
            self.get_logger().error(error)
        else:
            self.get_logger().info(f"run complete: {self.steps} steps")
        self.publish_diagnostics()
        if self.params.summary_path:
            path = Path(self.params.summary_path)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(self.summary(), indent=2))
        self.done.set_result(not error)

    def close(self) -> None:
        """Stop the pacing thread (on shutdown before the run ended)."""
        self._stop_pacer.set()
        if self._pacer is not None:
            self._pacer.join(timeout=1.0)

    def latency_stats(self, last: int | None = None) -> dict[str, float]:
        """p50/p99/max [s] of the state -> current round trip (``latency_*``) and, in real
        time, of sensor-to-command (``command_latency_*``); NaN before any sample.

        ``last`` limits the statistics to the most recent samples (the periodic diagnostics
        use the last 2000, so they cost ~0.1 ms instead of stalling the loop for a sort of
        the whole run).
        """
        stats = _percentiles("latency", self.latencies_s, last)
        if self._monitor_command:
            stats.update(_percentiles("command_latency", self.command_latencies_s, last))
        if self.lateness_s and last is None:
            late = np.asarray(self.lateness_s)
            stats["step_lateness_p99_s"] = float(np.percentile(late, 99))
            stats["step_lateness_max_s"] = float(late.max())
        return stats

    def summary(self, last: int | None = None) -> dict[str, Any]:
        """Counters of the run (also the ``/diagnostics`` values, over the ``last`` samples)."""
        wall_s = time.monotonic() - self._t0_s if self.started else 0.0
        return {
            "time_mode": self.params.time_mode,
            "steps": self.steps,
            "simulated_s": self.steps / self.rate_hz,
            "wall_s": wall_s,
            "replies": self.replies,
            "unmatched_replies": self.unmatched_replies,
            "unmatched_commands": self.unmatched_commands,
            # real time: states whose measured current / command had not arrived yet
            "awaiting_replies": len(self._awaiting_reply_s),
            "awaiting_commands": len(self._awaiting_command_s),
            "expired_replies": self.expired_replies,
            "expired_commands": self.expired_commands,
            "late_commands": self.late_commands,
            "held_currents": self.held_currents,
            "deadline_misses": self.deadline_misses,
            "deadline_misses_per_10000": (
                1e4 * self.deadline_misses / self.steps if self.steps else 0.0
            ),
            "floor_underruns": self.floor_underruns,
            "overflow_samples": self.overflow_samples,
            "bad_messages": self.bad_messages,
            "error": self.failed,
            **self.latency_stats(last),
        }

    def diagnostic_values(self) -> dict[str, float | int | str]:
        return {
            k: v for k, v in self.summary(last=2000).items() if isinstance(v, float | int | str)
        }


def _expire(awaiting: deque[float], before_s: float) -> int:
    """Drop the publish times older than ``before_s`` from the front; return how many."""
    dropped = 0
    while awaiting and awaiting[0] < before_s:
        awaiting.popleft()
        dropped += 1
    return dropped


def _percentiles(name: str, values: deque[float], last: int | None) -> dict[str, float]:
    """``{name}_p50_s``, ``_p99_s``, ``_max_s`` of ``values`` (its ``last`` newest only)."""
    if not values:
        return {f"{name}_p50_s": math.nan, f"{name}_p99_s": math.nan, f"{name}_max_s": math.nan}
    if last is None:
        data = np.asarray(values)
    else:  # the newest `last`, from the right end (indexing a deque's middle is O(n))
        count = min(last, len(values))
        data = np.fromiter(itertools.islice(reversed(values), count), float, count=count)
    p50, p99 = np.percentile(data, (50, 99))
    return {f"{name}_p50_s": float(p50), f"{name}_p99_s": float(p99),
            f"{name}_max_s": float(data.max())}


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
