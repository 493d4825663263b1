"""What every mreseat node shares: parameter declaration from a dataclass, diagnostics, spin.

- :func:`declare_parameters` declares one ROS parameter per field of a frozen parameter
  dataclass (default, description, range from the field's ``metadata``) and builds the typed
  instance; its ``__post_init__`` validation turns a bad value into a ``ParameterError`` whose
  message names the value, unit and range.
- :class:`GraphNode` is the base of the graph's nodes: a ``done`` future (set when the node's
  job is finished, e.g. the plant reached ``duration_s``), a bad-message counter, periodic
  ``/diagnostics`` and the scheduling parameters of :class:`SchedulingParameters`
  (``cpu_affinity``, ``thread_priority``, ``nice``: the knobs of ros2_control's
  controller_manager and of ``taskset``/``chrt``/``nice``, for a real-time loop).
- :func:`spin_nodes` runs nodes on the ``EventsExecutor`` until a stop node is done or
  SIGINT/SIGTERM arrives, drains in-flight messages (so the recorder loses nothing) and closes
  every node; :func:`run_node` is the ``main()`` of a one-node process.
"""

from __future__ import annotations

import dataclasses
import gc
import os
import signal
import sys
import time
import types
from collections import deque
from collections.abc import Callable, Sequence
from typing import Any, Literal, TypeVar, get_args, get_origin, get_type_hints

import rclpy
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from mreseat.nodes.timer_slack import reduce_timer_slack, timer_slack_ns
from mreseat_core.errors import MreseatError, ParameterError
from mreseat_msgs_py.conversions import diagnostics_to_msg
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import DIAGNOSTICS

__all__ = [
    "GraphNode",
    "SchedulingParameters",
    "apply_scheduling",
    "declare_parameters",
    "make_executor",
    "param",
    "prefer_synchronous_publishing",
    "run_node",
    "spin_nodes",
]

T = TypeVar("T")

_ROS_TYPES: dict[Any, int] = {
    float: ParameterType.PARAMETER_DOUBLE,
    int: ParameterType.PARAMETER_INTEGER,
    bool: ParameterType.PARAMETER_BOOL,
    str: ParameterType.PARAMETER_STRING,
    tuple[str, ...]: ParameterType.PARAMETER_STRING_ARRAY,
    tuple[float, ...]: ParameterType.PARAMETER_DOUBLE_ARRAY,
    tuple[int, ...]: ParameterType.PARAMETER_INTEGER_ARRAY,
}
_ARRAY_TYPES: dict[Any, Any] = {
    tuple[str, ...]: rclpy.Parameter.Type.STRING_ARRAY,
    tuple[float, ...]: rclpy.Parameter.Type.DOUBLE_ARRAY,
    tuple[int, ...]: rclpy.Parameter.Type.INTEGER_ARRAY,
}


def param(
    default: Any,
    description: str,
    *,
    low: float | None = None,
    high: float | None = None,
) -> Any:
    """A dataclass field that is also a ROS parameter (``description``, optional range)."""
    meta = {"description": description, "low": low, "high": high}
    return dataclasses.field(default=default, metadata=meta)


def _ros_hint(hint: Any) -> Any:
    """The ROS-facing type of a field: a ``Literal`` of strings (a mode) is a string."""
    if get_origin(hint) is Literal and all(isinstance(a, str) for a in get_args(hint)):
        return str
    return hint


def _descriptor(name: str, field: dataclasses.Field[Any], hint: Any) -> ParameterDescriptor:
    meta = field.metadata
    desc = ParameterDescriptor(
        name=name,
        type=_ROS_TYPES[hint],
        description=str(meta.get("description", "")),
        read_only=True,
        # A launch file may write 1000 for 1000.0: accept integers for doubles, coerce below.
        dynamic_typing=hint is float,
    )
    low, high = meta.get("low"), meta.get("high")
    if low is not None and high is not None:
        if hint is int:
            desc.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=0)]
        elif hint is float:
            desc.floating_point_range = [
                FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)
            ]
    return desc


def declare_parameters(node: Node, cls: type[T], prefix: str = "") -> T:
    """Declare every field of dataclass ``cls`` as a read-only parameter; build the instance.

    Raises
    ------
    ParameterError
        From the dataclass validation, or when a value is outside a declared range.
    """
    hints = get_type_hints(cls)
    values: dict[str, Any] = {}
    for field in dataclasses.fields(cls):  # type: ignore[arg-type]
        if not field.init:
            continue
        name = prefix + field.name
        hint = _ros_hint(hints[field.name])
        default = field.default
        descriptor = _descriptor(name, field, hint)
        try:
            if isinstance(default, tuple) and not default:
                array_type = _ARRAY_TYPES[hint]
                value = node.declare_parameter(name, array_type, descriptor).value
                value = [] if value is None else value
            else:
                initial = list(default) if isinstance(default, tuple) else default
                value = node.declare_parameter(name, initial, descriptor).value
        except Exception as err:  # rclpy raises InvalidParameterValueException etc.
            msg = f"parameter {name!r} of node {node.get_name()!r} is invalid: {err}"
            raise ParameterError(msg) from err
        if hint is float and isinstance(value, int):
            value = float(value)
        if isinstance(value, list):
            value = tuple(value)
        values[field.name] = value
    return cls(**values)


@dataclasses.dataclass(frozen=True, slots=True)
class SchedulingParameters:
    """OS scheduling of a node's process (every node declares these three).

    They act on every thread of the process, DDS's receive threads included (a loop is only
    as prompt as the thread that hands it its message), and threads started later inherit
    them. In one process (``mreseat launch --single-process``) the nodes share the threads,
    so the last node's non-default values win.
    """

    cpu_affinity: tuple[int, ...] = param(
        (), "CPUs this node's process may run on (taskset); [] = unchanged"
    )
    thread_priority: int = param(
        0, "SCHED_FIFO priority of the process's threads (chrt -f; 1..99); 0 = unchanged",
        low=0, high=99,
    )
    nice: int = param(0, "Nice value of the process's threads (0 = unchanged)", low=-20, high=19)

    def __post_init__(self) -> None:
        cpus = os.cpu_count() or 1
        bad = [c for c in self.cpu_affinity if not 0 <= c < cpus]
        if bad:
            msg = (f"cpu_affinity={list(self.cpu_affinity)!r} names CPU(s) {bad}; expected "
                   f"ids 0..{cpus - 1} of this machine")
            raise ParameterError(msg)


def _thread_ids() -> list[int]:
    try:
        return [int(t) for t in os.listdir("/proc/self/task")]
    except OSError:  # not Linux: the calling thread only
        return [0]


def apply_scheduling(params: SchedulingParameters) -> list[str]:
    """Apply ``params`` to every thread of this process; returns what could not be applied.

    A refused setting (no CAP_SYS_NICE for SCHED_FIFO, a CPU outside the cgroup's set) is
    reported, not raised: the node runs on with the default scheduling and says so.
    """
    problems: list[str] = []
    for tid in _thread_ids():
        try:
            if params.cpu_affinity:
                os.sched_setaffinity(tid, set(params.cpu_affinity))
            if params.thread_priority > 0:
                os.sched_setscheduler(tid, os.SCHED_FIFO,
                                      os.sched_param(params.thread_priority))
            if params.nice:
                os.setpriority(os.PRIO_PROCESS, tid, params.nice)
        except (OSError, AttributeError) as err:  # AttributeError: not Linux
            problems.append(f"thread {tid}: {err}")
    return problems


class GraphNode(Node):
    """Base of the mreseat nodes: ``done`` future, bad-message counting, diagnostics."""

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.done = Future()
        self.in_busy_loop = False
        """True while :func:`spin_nodes` polls this node's executor without sleeping."""
        self._idle_jobs: deque[tuple[float, Callable[[], None]]] | None = None
        self.bad_messages = 0
        self.last_receive_s = time.monotonic()
        self._diag_pub: Any = None
        self.scheduling = declare_parameters(self, SchedulingParameters)
        self.scheduling_problems: list[str] = []
        if self.scheduling.thread_priority > 0 and len(self.scheduling.cpu_affinity) == 1:
            # seen here: three SCHED_FIFO processes pinned to one CPU stalled a lock-step
            # graph (FIFO threads of equal priority do not share a CPU by time slices)
            self.get_logger().warning(
                f"thread_priority={self.scheduling.thread_priority} with cpu_affinity="
                f"{list(self.scheduling.cpu_affinity)}: SCHED_FIFO processes that share one "
                "CPU can starve each other; give the loop's processes a CPU each or no FIFO"
            )
        self._scheduling_requested = self.scheduling != SchedulingParameters()
        self._scheduling_started = False

    def start_scheduling(self) -> None:
        """Apply the scheduling parameters to the process's threads (once; :func:`spin_nodes`
        calls it before spinning, so building a node, e.g. one whose parameters are then
        refused, never changes the process's scheduling)."""
        if self._scheduling_started or not self._scheduling_requested:
            return
        self._scheduling_started = True
        self.scheduling_problems = apply_scheduling(self.scheduling)
        if self.scheduling_problems:
            self.get_logger().warning(
                f"scheduling {self.scheduling} not fully applied (running on with the "
                f"default): {self.scheduling_problems[0]}"
                + (f" (+{len(self.scheduling_problems) - 1} more)"
                   if len(self.scheduling_problems) > 1 else "")
            )

    def bad_message(self, topic: str, err: Exception) -> None:
        """Count and log (throttled) a message that could not be used."""
        self.bad_messages += 1
        self.get_logger().warning(
            f"ignored bad message on {topic!r} ({self.bad_messages} so far): {err}",
            throttle_duration_sec=1.0,
        )

    def diagnostic_values(self) -> dict[str, float | int | str]:
        """Counters published in ``/diagnostics``; subclasses extend it."""
        values: dict[str, float | int | str] = {"bad_messages": self.bad_messages}
        slack = timer_slack_ns()
        if slack is not None:
            values["timer_slack_ns"] = slack
        if self._scheduling_requested:
            values["scheduling_applied"] = "no" if self.scheduling_problems else "yes"
        return values

    def start_diagnostics(self, period_s: float) -> None:
        """Publish ``/diagnostics`` every ``period_s`` seconds of wall time (0 = never)."""
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.clock import Clock, ClockType

        if period_s <= 0.0:
            return
        self._diag_pub = self.create_publisher(
            DiagnosticArray, DIAGNOSTICS.name, qos_profile(DIAGNOSTICS)
        )
        self._wall_clock = Clock(clock_type=ClockType.STEADY_TIME)
        # ~0.1-0.3 ms per message: in a busy-loop process it waits for an idle window
        self.create_timer(period_s, lambda: self.defer(self.publish_diagnostics),
                          clock=self._wall_clock)

    def publish_diagnostics(self) -> None:
        """Publish the current counters once."""
        if self._diag_pub is None:
            return
        values = self.diagnostic_values()
        level = "warn" if self.bad_messages else "ok"
        self._diag_pub.publish(
            diagnostics_to_msg(
                self.get_clock().now().nanoseconds,
                self.get_fully_qualified_name(),
                values,
                level=level,
            )
        )

    linger_s: float = 0.0
    """Seconds to keep spinning after ``done`` (writers stay alive for slow readers)."""

    def wants_busy_loop(self) -> bool:
        """True if the node needs the executor polled without sleeping (:func:`spin_nodes`
        then calls :meth:`poll` between events); the plant's ``realtime_pacing: busy``."""
        return False

    def poll(self) -> None:
        """Called between executor polls while the busy loop runs (default: nothing)."""

    def idle(self) -> bool:
        """Busy loop: True when deferred work may run now (the plant: its loop has closed and
        the next tick is not near); default True."""
        return True

    def defer(self, job: Callable[[], None]) -> None:
        """Run ``job`` now or, in a busy-loop process, in the loop's next idle window.

        For work off the 1 kHz loop's path (diagnostics, floor chunks streamed ahead,
        PSO-FNN's learning): :func:`spin_nodes` runs queued jobs in order, one at a time,
        while every busy node is :meth:`idle`, and any job after at most
        :data:`IDLE_JOB_MAX_WAIT_S` whatever the loop does.
        """
        jobs = self._idle_jobs
        if jobs is None or not self.in_busy_loop:
            job()
        else:
            jobs.append((time.monotonic(), job))

    def wants_drain(self) -> bool:
        """True if the node must keep receiving after a stop (the recorder)."""
        return False

    def close(self) -> None:
        """Release resources (flush files); called once after spinning stops."""


def prefer_synchronous_publishing() -> None:
    """Have FastDDS send from the publishing thread (unless the user chose otherwise).

    rmw_fastrtps publishes asynchronously by default (a flow-controller thread sends the
    sample), which adds a thread hand-off to every hop; synchronous publication made the
    lock-step graph about 1.5x faster across processes here (0.85x -> 1.3x real time with
    skyhook, p50 round trip 0.74 -> 0.58 ms). Must run before ``rclpy.init``.
    """
    os.environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")


def make_executor() -> Executor:
    """The ``EventsExecutor`` (about 10x the SingleThreadedExecutor's message rate here)."""
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


_STOP = {"requested": False}


def _install_signal_handlers() -> None:
    def handler(signum: int, frame: types.FrameType | None) -> None:
        _STOP["requested"] = True

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


def stop_requested() -> bool:
    """True once SIGINT or SIGTERM arrived (our handlers, not rclpy's)."""
    return _STOP["requested"]


def spin_nodes(
    nodes: Sequence[GraphNode],
    *,
    stop_nodes: Sequence[GraphNode] = (),
    drain_idle_s: float = 1.0,
    drain_max_s: float = 4.0,
    timeout_s: float | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> None:
    """Spin ``nodes`` until every node in ``stop_nodes`` is done or a signal arrives.

    Then, if any node wants to drain (the recorder), keep spinning until no message arrived
    for ``drain_idle_s`` (at most ``drain_max_s``), and finally close every node.
    ``timeout_s`` bounds the main phase in wall seconds; ``should_stop`` is polled every
    0.1 s as another stop condition.

    When a node :meth:`~GraphNode.wants_busy_loop`, the main phase polls the executor
    without sleeping (``spin_once(timeout_sec=0)``) and calls that node's
    :meth:`~GraphNode.poll` of every node after every event or empty poll (their
    ``in_busy_loop`` is True meanwhile): no thread hand-off and no wake-up from sleep on the
    loop's path (each costs tens of microseconds on a VM), for one CPU kept busy. Work the
    nodes :meth:`~GraphNode.defer` runs there too, one job at a time, while the busy nodes
    are :meth:`~GraphNode.idle`.
    """
    executor = make_executor()
    for node in nodes:
        executor.add_node(node)
        node.start_scheduling()
    # Start-up garbage (imports, level matrices) is frozen out of the collector, so its
    # generation-2 passes do not stall a real-time loop.
    gc.collect()
    gc.freeze()
    start_s = time.monotonic()
    busy = [n for n in nodes if n.wants_busy_loop()]
    idle_jobs: deque[tuple[float, Callable[[], None]]] = deque()
    if busy and _thread_is_fifo():
        busy[0].get_logger().warning(
            "busy loop in a SCHED_FIFO thread (thread_priority of a node in this process): "
            "it never sleeps and can starve the process's DDS threads; use a default "
            "priority with realtime_pacing: busy"
        )
    try:
        while not stop_requested() and rclpy.ok():
            if should_stop is not None and should_stop():
                break
            if timeout_s is not None and time.monotonic() - start_s > timeout_s:
                break
            if stop_nodes and all(n.done.done() for n in stop_nodes):
                break
            pending = next((n.done for n in stop_nodes if not n.done.done()), None)
            if busy and not all(n.done.done() for n in busy):
                _spin_busy(executor, nodes, busy, idle_jobs, 0.1)
                continue
            _end_busy_loop(nodes, idle_jobs)
            if pending is None:
                executor.spin_once(timeout_sec=0.1)
            else:
                executor.spin_until_future_complete(pending, timeout_sec=0.1)
        _end_busy_loop(nodes, idle_jobs)
        # A finished node keeps its writers alive a little (the plant: 1 s), so a lagging
        # reader, e.g. a recorder in another process, still gets or re-requests the last
        # samples; FastDDS drops what is unread when the writing process goes away.
        linger_s = max((n.linger_s for n in stop_nodes if n.done.done()), default=0.0)
        linger_end = time.monotonic() + linger_s
        while time.monotonic() < linger_end and rclpy.ok() and not stop_requested():
            executor.spin_once(timeout_sec=0.05)
        drainers = [n for n in nodes if n.wants_drain()]
        if drainers and rclpy.ok():
            start = time.monotonic()
            while time.monotonic() - start < drain_max_s:
                executor.spin_once(timeout_sec=0.05)
                idle = time.monotonic() - max(n.last_receive_s for n in drainers)
                if idle > drain_idle_s:
                    break
    finally:
        for node in nodes:
            try:
                node.close()
            except Exception as err:
                print(f"ERROR: closing {node.get_name()}: {err}", file=sys.stderr)
        executor.shutdown()
        for node in nodes:
            node.destroy_node()


IDLE_JOB_MAX_WAIT_S = 0.05
"""A deferred job runs after at most this long [s] even if the loop is never idle."""


def _spin_busy(executor: Executor, nodes: Sequence[GraphNode], busy: Sequence[GraphNode],
               jobs: deque[tuple[float, Callable[[], None]]], period_s: float) -> None:
    """Poll ``executor`` without sleeping for ``period_s``: after each event (or empty poll)
    every node's ``poll()``, then one deferred job if the ``busy`` nodes are idle."""
    for node in nodes:
        node._idle_jobs = jobs
        node.in_busy_loop = True
    clock = time.monotonic
    spin_once = executor.spin_once
    polls = [n.poll for n in nodes]
    idles = [n.idle for n in busy]
    end = clock() + period_s
    while (now := clock()) < end:
        spin_once(timeout_sec=0.0)
        for poll in polls:
            poll()
        if jobs and (now - jobs[0][0] > IDLE_JOB_MAX_WAIT_S or all(i() for i in idles)):
            jobs.popleft()[1]()


def _end_busy_loop(nodes: Sequence[GraphNode],
                   jobs: deque[tuple[float, Callable[[], None]]]) -> None:
    """Leave the busy loop: ``defer`` runs jobs at once again; queued jobs run now."""
    for node in nodes:
        node.in_busy_loop = False
    while jobs:
        jobs.popleft()[1]()


def _thread_is_fifo() -> bool:
    try:
        return os.sched_getscheduler(0) == os.SCHED_FIFO
    except (OSError, AttributeError):  # AttributeError: not Linux
        return False


def run_node(factory: Callable[[], GraphNode], args: Sequence[str] | None = None) -> int:
    """``main()`` of a one-node process: init, build, spin until done or signal, shut down.

    Returns 0 on success, 2 on invalid parameters, 1 on another mreseat error.
    """
    prefer_synchronous_publishing()
    reduce_timer_slack()  # before rclpy.init: the DDS threads inherit it
    rclpy.init(args=list(args) if args is not None else None,
               signal_handler_options=SignalHandlerOptions.NO)
    _install_signal_handlers()
    try:
        try:
            node = factory()
        except ParameterError as err:
            print(f"ERROR: {err}", file=sys.stderr)
            return 2
        spin_nodes([node], stop_nodes=[node])
        return 0
    except MreseatError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 1
    finally:
        rclpy.try_shutdown()
