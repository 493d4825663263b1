"""The base class of the graph's nodes: done future, bad messages, diagnostics, idle window.

:class:`GraphNode` gives every mreseat node

- a ``done`` future, set when the node's job is finished (e.g. the plant reached
  ``duration_s``), that :func:`mreseat.runtime.spin.spin_nodes` waits for;
- a bad-message counter (:meth:`~GraphNode.bad_message`: counted, logged throttled, never a
  crash) and periodic ``/diagnostics`` of :meth:`~GraphNode.diagnostic_values`;
- the scheduling parameters of :class:`~mreseat.runtime.scheduling.SchedulingParameters`,
  applied when spinning starts;
- the hooks of the busy loop (:meth:`~GraphNode.wants_busy_loop`, :meth:`~GraphNode.poll`,
  :meth:`~GraphNode.idle`, :meth:`~GraphNode.defer`) and of the drain after a stop;
- :meth:`~GraphNode.record_path`: which implementation a fast path with a library fallback
  took (the CDR packers of :mod:`mreseat_msgs_py.wire`, the recorder's MCAP appending),
  shown in the diagnostics and the launcher's run summary.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from typing import Any, TypeAlias

from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.task import Future

from mreseat.runtime.input_guard import InputGuard
from mreseat.runtime.parameters import declare_parameters
from mreseat.runtime.scheduling import SchedulingParameters, apply_scheduling
from mreseat.runtime.timer_slack import timer_slack_ns
from mreseat_msgs_py.conversions import diagnostics_to_msg
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import DIAGNOSTICS

__all__ = ["GraphNode", "IdleJobs"]

IdleJobs: TypeAlias = deque[tuple[float, Callable[[], None]]]
"""Work deferred to the busy loop's idle window: ``(monotonic time queued [s], job)``."""

_LOGGED_PATHS: set[tuple[str, str]] = set()
"""``(kind, path)`` choices already logged by a node of this process."""


def _node_name(namespace: str, name: str) -> str:
    """``/ns/name`` of a publishing node, or a placeholder for one not (yet) discovered."""
    if name == "_NODE_NAME_UNKNOWN_":
        return "(a node not yet named)"
    return f"{namespace.rstrip('/')}/{name}"


class GraphNode(Node):
    """Base of the mreseat nodes: ``done`` future, bad-message counting, diagnostics."""

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.done = Future()
        self.in_busy_loop = False
        """True while :func:`~mreseat.runtime.spin.spin_nodes` polls this node's executor
        without sleeping."""
        self.fail_safe_entered = False
        """Set by the runtime once :meth:`enter_fail_safe` has been called."""
        self._idle_jobs: IdleJobs | None = None
        self.input_guards: list[InputGuard] = []
        """The guarded inputs (:meth:`guard_input`): rate limits and publisher censuses."""
        self.bad_messages = 0
        self.last_receive_s = time.monotonic()
        self.paths: dict[str, str] = {}
        """Implementation in use per fast-path kind, e.g. ``{"wire": "struct"}``."""
        self._diag_pub: Publisher | None = None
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
        """Apply the scheduling parameters to the process's threads (once;
        :func:`~mreseat.runtime.spin.spin_nodes` calls it before spinning, so building a
        node, e.g. one whose parameters are then refused, never changes the process's
        scheduling)."""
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

    def record_path(self, kind: str, path: str, fallback_reason: str = "") -> None:
        """Record that ``kind`` (e.g. ``"wire"``) runs on implementation ``path``.

        It shows in :meth:`diagnostic_values` (``<kind>_path``) and in the launcher's run
        summary (``paths``). The choice is logged once per process: at DEBUG level for the
        fast path, at INFO level with ``fallback_reason`` when a fallback was taken.
        """
        self.paths[kind] = path
        if (kind, path) in _LOGGED_PATHS:
            return
        _LOGGED_PATHS.add((kind, path))
        if fallback_reason:
            self.get_logger().info(f"{kind} path: {path} ({fallback_reason})")
        else:
            self.get_logger().debug(f"{kind} path: {path}")

    def reliable_subscription_count(self, publisher: Publisher) -> int:
        """Matched subscriptions of ``publisher`` less the best-effort readers the ROS graph
        shows: a best-effort reader (the live view's bridge) may lose samples, so it must
        not stand in for a reader the run waits for (the recorder). A reader the graph does
        not show yet is still counted (the count errs on the side of waiting longer only
        for readers it sees)."""
        from rclpy.qos import ReliabilityPolicy

        matched = publisher.get_subscription_count()
        if matched == 0:
            return 0
        lossy = sum(1 for info in self.get_subscriptions_info_by_topic(publisher.topic_name)
                    if info.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT)
        return max(0, matched - lossy)

    def bad_message(self, topic: str, err: Exception) -> None:
        """Count and log (throttled) a message that could not be used."""
        self.bad_messages += 1
        self.get_logger().warning(
            f"ignored bad message on {topic!r} ({self.bad_messages} so far): {err}",
            throttle_duration_sec=1.0,
        )

    def guard_input(self, topic: str, max_rate_hz: float | None, *,
                    expected_publishers: int = 1, burst: int = 100) -> InputGuard:
        """A rate limit (``burst`` messages at once) and publisher census for input ``topic``
        (resolved name); the subscriber's callback drops a message when
        ``guard.admit(now_s)`` is False. Both show in ``/diagnostics`` (WARN once a message
        was dropped or a stranger seen)."""
        guard = InputGuard(topic, max_rate_hz, expected_publishers=expected_publishers,
                           burst=burst)
        # a re-configured node guards its topic anew
        self.input_guards = [g for g in self.input_guards if g.topic != topic] + [guard]
        return guard

    def input_problems(self) -> str:
        """The guarded inputs' problems, ``"; "``-joined (``""`` when none)."""
        return "; ".join(p for g in self.input_guards if (p := g.problem()))

    def _census(self) -> None:
        for guard in self.input_guards:
            infos = self.get_publishers_info_by_topic(guard.topic)
            guard.census([_node_name(i.node_namespace, i.node_name) for i in infos])

    def diagnostic_values(self) -> dict[str, float | int | str]:
        """Counters published in ``/diagnostics``; subclasses extend it."""
        values: dict[str, float | int | str] = {"bad_messages": self.bad_messages}
        for guard in self.input_guards:
            key = guard.topic.strip("/").replace("/", "_")
            values[f"{key}_rate_limited"] = guard.rate_limited
            values[f"{key}_admitted"] = guard.admitted
            values[f"{key}_publishers_max"] = guard.most_publishers
        slack = timer_slack_ns()
        if slack is not None:
            values["timer_slack_ns"] = slack
        if self._scheduling_requested:
            values["scheduling_applied"] = "no" if self.scheduling_problems else "yes"
        for kind, path in self.paths.items():
            values[f"{kind}_path"] = path
        return values

    def start_diagnostics(self, period_s: float) -> None:
        """Publish ``/diagnostics`` every ``period_s`` seconds of wall time (0 = never)."""
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.clock import Clock
        from rclpy.clock_type import ClockType

        if period_s <= 0.0:
            return
        self._diag_pub = self.create_publisher(
            DiagnosticArray, DIAGNOSTICS.name, qos_profile(DIAGNOSTICS)
        )
        self._wall_clock = Clock(clock_type=ClockType.STEADY_TIME)
        # off the loop's path: in a busy-loop process it waits for an idle window
        self.create_timer(period_s, lambda: self.defer(self.publish_diagnostics),
                          clock=self._wall_clock)

    def diagnostic_status(self) -> tuple[str, str]:
        """``(level, message)`` of the node's ``/diagnostics`` status: ``"warn"`` once a bad
        message was counted, else ``"ok"``; subclasses raise it for their own faults
        (``"error"`` while a fault lasts). A guarded input's problem (a flood dropped, a
        second publisher) is WARN with its message."""
        problems = self.input_problems()
        return ("warn" if self.bad_messages or problems else "ok"), problems

    def publish_diagnostics(self) -> None:
        """Publish the current counters once."""
        if self._diag_pub is None:
            return
        self._census()
        values = self.diagnostic_values()
        level, message = self.diagnostic_status()
        self._diag_pub.publish(
            diagnostics_to_msg(
                self.get_clock().now().nanoseconds,
                self.get_fully_qualified_name(),
                values,
                level=level,
                message=message,
            )
        )

    linger_s: float = 0.0
    """Seconds to keep spinning after ``done`` (writers stay alive for slow readers)."""

    def wants_busy_loop(self) -> bool:
        """True if the node needs the executor polled without sleeping
        (:func:`~mreseat.runtime.spin.spin_nodes` then calls :meth:`poll` between events);
        the plant's ``realtime_pacing: busy``."""
        return False

    def poll(self) -> None:
        """Called between executor polls while the busy loop runs (default: nothing)."""

    def idle(self) -> bool:
        """Busy loop: True when deferred work may run now (the plant: its loop has closed and
        the next tick is not near); default True."""
        return True

    def enter_busy_loop(self, jobs: IdleJobs) -> None:
        """The busy loop starts: :meth:`defer` queues work in ``jobs`` from now on."""
        self._idle_jobs = jobs
        self.in_busy_loop = True

    def leave_busy_loop(self) -> None:
        """The busy loop ended: :meth:`defer` runs work at once again."""
        self.in_busy_loop = False

    def defer(self, job: Callable[[], None]) -> None:
        """Run ``job`` now or, in a busy-loop process, in the loop's next idle window.

        For work off the 1 kHz loop's path (diagnostics, floor chunks streamed ahead,
        PSO-FNN's learning): :func:`~mreseat.runtime.spin.spin_nodes` runs queued jobs in
        order, one at a time, while every busy node is :meth:`idle`, and any job after at
        most :data:`~mreseat.runtime.spin.IDLE_JOB_MAX_WAIT_S` whatever the loop does.
        """
        jobs = self._idle_jobs
        if jobs is None or not self.in_busy_loop:
            job()
        else:
            jobs.append((time.monotonic(), job))

    def wants_drain(self) -> bool:
        """True if the node must keep receiving after a stop (the recorder)."""
        return False

    def drain_cut(self, drained_s: float, last_receive_ago_s: float) -> None:
        """The drain ended at its bound after ``drained_s`` [s] with messages still arriving
        (the last ``last_receive_ago_s`` [s] before the cut): what the graph sent last may
        not have been taken. Called on the nodes that :meth:`wants_drain`, before
        :meth:`close`; they report it (the recorder: in the bag and on stderr)."""

    def enter_fail_safe(self, reason: str) -> None:
        """Go to the fail-safe state: 0 A, the passive, de-energised seat.

        Called once by :func:`~mreseat.runtime.spin.spin_nodes` when spinning stops, for
        whatever ``reason`` (the run's end, a signal, the launcher's death, a timeout, an
        error), while the node can still publish; the executor keeps spinning until every
        node's :meth:`fail_safe_reached` is True or
        :data:`~mreseat.runtime.spin.FAIL_SAFE_MAX_S` has passed, and only then drains the
        recorder and closes the nodes. The actuation nodes override it (the controller
        commands 0 A, the coil driver ramps the coil to 0 A); the default does nothing.
        """

    def fail_safe_reached(self) -> bool:
        """True once the node is in its fail-safe state (at once for most nodes)."""
        return True

    def close(self) -> None:
        """Release resources (flush files); called once after spinning stops."""
