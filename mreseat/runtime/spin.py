"""Spinning the graph's nodes: the executor, the busy loop, clean stop and drain, ``main()``.

- :func:`spin_nodes` runs nodes on the ``EventsExecutor`` until a stop node is done, a
  signal (SIGINT, SIGTERM, SIGHUP) arrives or the parent process died, brings every node to
  its fail-safe state (0 A), drains in-flight messages (so the recorder loses nothing) and
  closes every node. When a node wants the busy loop (the plant's ``realtime_pacing: busy``)
  it polls the executor without sleeping and runs the nodes' deferred work in the loop's idle
  window.
- :func:`run_node` is the ``main()`` of a one-node process: synchronous publishing and the
  timer slack set before ``rclpy.init``, the parent-death signal
  (:mod:`mreseat.runtime.parent_watch`), our own signal handlers, the exit code, and the
  node's implementation paths written for the launcher
  (:mod:`mreseat.runtime.path_report`).

Bounded times of a stop (a signal, the parent's death, the run's end):

- the stop is seen within :data:`STOP_POLL_S` (10 ms) of the signal, or of the parent's
  death;
- every node's fail-safe: :data:`FAIL_SAFE_MAX_S` (0.5 s) at most;
- a finished stop node's writers linger ``linger_s`` (the plant: at most 1 s, until every
  reliable reader has acknowledged every sample; not after a signal);
- with several nodes in the process, the ones that do not drain are closed (the plant's
  stepping stops) before the drain;
- the recorder drains until the graph has been quiet for ``drain_idle_s`` (0.3 s), at most
  ``drain_max_s`` (4 s); after the parent's death only :data:`ORPHAN_DRAIN_IDLE_S` /
  :data:`ORPHAN_DRAIN_MAX_S` (0.1 s / 0.4 s), since every other node stops at the same time
  and an orphaned process must be gone within 1 s.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import time
import types
from collections import deque
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.duration import Duration
from rclpy.executors import Executor
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.utilities import ok, try_shutdown

from mreseat.runtime.discovery import apply_discovery_default
from mreseat.runtime.graph_node import GraphNode, IdleJobs
from mreseat.runtime.parent_watch import ParentWatch
from mreseat.runtime.path_report import write_path_report
from mreseat.runtime.scheduling import thread_is_fifo
from mreseat.runtime.timer_slack import reduce_timer_slack
from mreseat_core.errors import MreseatError, ParameterError

__all__ = [
    "DRAIN_IDLE_S",
    "FAIL_SAFE_MAX_S",
    "IDLE_JOB_MAX_WAIT_S",
    "ORPHAN_DRAIN_IDLE_S",
    "ORPHAN_DRAIN_MAX_S",
    "STOP_POLL_S",
    "make_executor",
    "prefer_synchronous_publishing",
    "run_node",
    "spin_nodes",
    "stop_requested",
]

IDLE_JOB_MAX_WAIT_S = 0.05
"""A deferred job runs after at most this long [s] even if the loop is never idle."""

FAIL_SAFE_MAX_S = 0.5
"""How long [s] a stop keeps spinning for the nodes to reach their fail-safe state (0 A)
before the recorder is drained and the nodes closed, whether they reached it or not."""

STOP_POLL_S = 0.01
"""The spin loop checks for a stop (signal, parent death, timeout, done) at least this often
[s]: the longest the executor waits before returning to the loop. A signal's Python handler
runs when the main thread next runs Python code, so a stop is seen within this long."""

DRAIN_IDLE_S = 0.3
"""The recorder drains until no message arrived for this long [s]. It is stopped after every
other process of the launch has exited, so what is left is in flight in DDS (milliseconds);
a stalled recorder process finds its queued messages at its first spin, which restarts the
wait. 1 s before: a second per run of pure waiting."""

ORPHAN_DRAIN_IDLE_S = 0.1
"""After the parent's death the recorder drains until quiet for this long [s] (not 1 s)."""

ORPHAN_DRAIN_MAX_S = 0.4
"""... and at most this long [s]: with the fail-safe and the bag's close, an orphaned node
process is gone within 1 s of its launcher."""


def prefer_synchronous_publishing() -> None:
    """Have FastDDS send from the publishing thread (unless the user chose otherwise).

    rmw_fastrtps publishes asynchronously by default (a flow-controller thread sends the
    sample), which adds a thread hand-off to every hop; synchronous publication made the
    lock-step graph faster across processes (docs/node_graph.md). Must run before
    ``rclpy.init``.
    """
    os.environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")


def make_executor() -> Executor:
    """The ``EventsExecutor`` (a higher message rate than the SingleThreadedExecutor's)."""
    from rclpy.experimental.events_executor import EventsExecutor

    return EventsExecutor()


_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
"""Each stops a node process cleanly. SIGHUP too: a node run from a terminal that closes;
the launcher's own nodes run in their own sessions and never get the terminal's SIGHUP."""

_STOP: dict[str, str] = {}
"""``{"reason": "signal SIGINT"}`` once a stop signal arrived."""


def _install_signal_handlers() -> None:
    def handler(signum: int, frame: types.FrameType | None) -> None:
        _STOP.setdefault("reason", f"signal {signal.Signals(signum).name}")

    for signum in _STOP_SIGNALS:
        signal.signal(signum, handler)


def _wake_on_stop_signals(wake: Future) -> dict[int, Any]:
    """Chain to each stop signal's handler a completion of ``wake``; the handlers it
    replaced (restore them with ``signal.signal``).

    rclpy's EventsExecutor returns from ``spin_until_future_complete`` at its timeout only
    when it runs out of events: a lock-step graph in one process never does (each callback
    publishes the next message), so a SIGINT was acted on only at the run's end (34 s
    later, issue 12 follow-up). Completing the future it waits on stops it at once.
    """
    replaced: dict[int, Any] = {}
    for signum in _STOP_SIGNALS:
        previous = signal.getsignal(signum)
        if not callable(previous):
            continue  # the default action (or ignored): left as it is
        replaced[signum] = previous

        def handler(num: int, frame: types.FrameType | None, previous: Any = previous) -> None:
            previous(num, frame)
            if not wake.done():
                wake.set_result(num)

        signal.signal(signum, handler)
    return replaced


def stop_requested() -> bool:
    """True once SIGINT, SIGTERM or SIGHUP arrived (our handlers, not rclpy's)."""
    return "reason" in _STOP


def spin_nodes(
    nodes: Sequence[GraphNode],
    *,
    stop_nodes: Sequence[GraphNode] = (),
    drain_idle_s: float = DRAIN_IDLE_S,
    drain_max_s: float = 4.0,
    timeout_s: float | None = None,
    should_stop: Callable[[], bool | str] | None = None,
    parent: ParentWatch | None = None,
) -> None:
    """Spin ``nodes`` until every node in ``stop_nodes`` is done or a signal arrives.

    Then every node's :meth:`~GraphNode.enter_fail_safe` (at most :data:`FAIL_SAFE_MAX_S`),
    and, if any node wants to drain (the recorder), keep spinning until no message arrived
    for ``drain_idle_s`` (at most ``drain_max_s``), and finally close every node.
    ``timeout_s`` bounds the main phase in wall seconds; ``should_stop`` is polled at least
    every :data:`STOP_POLL_S` as another stop condition (a non-empty string it returns is the
    reason given to the fail-safe); so is ``parent`` (:meth:`ParentWatch.died`: the launcher
    is gone, and the drain is cut to :data:`ORPHAN_DRAIN_IDLE_S` /
    :data:`ORPHAN_DRAIN_MAX_S`).

    When a node :meth:`~GraphNode.wants_busy_loop`, the main phase polls the executor
    without sleeping (``spin_once(timeout_sec=0)``) and calls the :meth:`~GraphNode.poll`
    of every node after every event or empty poll (their ``in_busy_loop`` is True
    meanwhile): no thread hand-off and no wake-up from sleep on the loop's path, for one CPU
    kept busy. Work the nodes :meth:`~GraphNode.defer` runs there too, one job at a time,
    while the busy nodes are :meth:`~GraphNode.idle`.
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
    # what the main phase waits on: a stop node done, or a stop signal
    wake = Future()
    for node in stop_nodes:
        node.done.add_done_callback(lambda _f: None if wake.done() else wake.set_result(0))
    replaced = _wake_on_stop_signals(wake)
    idle_jobs: IdleJobs = deque()
    warned_fifo = False
    reason = ""
    closed: list[GraphNode] = []
    try:
        while not (reason := _stop_reason(stop_nodes, start_s, timeout_s, should_stop, parent)):
            # asked every round: a managed node configured while spinning may want it now
            busy = [n for n in nodes if n.wants_busy_loop()]
            if busy and not warned_fifo and thread_is_fifo():
                warned_fifo = True
                busy[0].get_logger().warning(
                    "busy loop in a SCHED_FIFO thread (thread_priority of a node in this "
                    "process): it never sleeps and can starve the process's DDS threads; use "
                    "a default priority with realtime_pacing: busy"
                )
            pending = wake if stop_nodes else None
            if busy and not all(n.done.done() for n in busy):
                _spin_busy(executor, nodes, busy, idle_jobs, STOP_POLL_S)
                continue
            _end_busy_loop(nodes, idle_jobs)
            if pending is None:
                executor.spin_once(timeout_sec=STOP_POLL_S)
            else:
                executor.spin_until_future_complete(pending, timeout_sec=STOP_POLL_S)
        _end_busy_loop(nodes, idle_jobs)
        if parent is not None and parent.died():  # every other node is stopping too
            drain_idle_s = min(drain_idle_s, ORPHAN_DRAIN_IDLE_S)
            drain_max_s = min(drain_max_s, ORPHAN_DRAIN_MAX_S)
        _reach_fail_safe(executor, nodes, reason)
        # A finished node keeps its writers alive a little (the plant: 1 s), so a lagging
        # reader, e.g. a recorder in another process, still gets or re-requests the last
        # samples; FastDDS drops what is unread when the writing process goes away.
        # It ends as soon as every reliable reader has acknowledged every sample (at once
        # when nobody lags): the rest of the linger would only wait.
        lingering = [n for n in stop_nodes if n.done.done() and n.linger_s > 0.0]
        linger_s = max((n.linger_s for n in lingering), default=0.0)
        linger_end = time.monotonic() + linger_s
        while (time.monotonic() < linger_end and ok() and not stop_requested()
               and not (parent is not None and parent.died())
               and not all(_all_acked(n) for n in lingering)):
            executor.spin_once(timeout_sec=0.01)
        drainers = [n for n in nodes if n.wants_drain()]
        if drainers and ok():
            # One process, several nodes (--single-process): the others stop working first
            # (the plant's stepping: its pacing thread, its timers), as the launcher stops
            # the recorder's process last, so the drain sees the graph go quiet.
            for node in nodes:
                if node not in drainers:
                    _close(node)
                    closed.append(node)
                    executor.remove_node(node)
            start = time.monotonic()
            idle = 0.0
            while time.monotonic() - start < drain_max_s:
                executor.spin_once(timeout_sec=0.05)
                idle = time.monotonic() - max(n.last_receive_s for n in drainers)
                if idle > drain_idle_s:
                    break
            else:  # the bound, not the quiet, ended it: say so, never silently
                for node in drainers:
                    node.drain_cut(time.monotonic() - start, idle)
    finally:
        for signum, previous in replaced.items():
            signal.signal(signum, previous)
        if ok():  # an exception skipped the fail-safe above: still end on 0 A
            _reach_fail_safe(executor, nodes, "error while spinning")
        for node in nodes:
            if node not in closed:
                _close(node)
        executor.shutdown()
        for node in nodes:
            node.destroy_node()


def _close(node: GraphNode) -> None:
    try:
        node.close()
    except Exception as err:
        print(f"ERROR: closing {node.get_name()}: {err}", file=sys.stderr)


def _stop_reason(stop_nodes: Sequence[GraphNode], start_s: float, timeout_s: float | None,
                 should_stop: Callable[[], bool | str] | None,
                 parent: ParentWatch | None) -> str:
    """Why spinning must stop now ("" = go on): the reason given to the fail-safe."""
    if parent is not None and parent.died():
        return parent.describe() + (f" ({_STOP['reason']})" if stop_requested() else "")
    if stop_requested():
        return f"stop requested ({_STOP['reason']})"
    if not ok():
        return "the rclpy context was shut down"
    if should_stop is not None and (wanted := should_stop()):
        return wanted if isinstance(wanted, str) else "stop requested"
    if timeout_s is not None and time.monotonic() - start_s > timeout_s:
        return f"timeout ({timeout_s:g} s)"
    if stop_nodes and all(n.done.done() for n in stop_nodes):
        return "run finished"
    return ""


def _reach_fail_safe(executor: Executor, nodes: Sequence[GraphNode], reason: str) -> None:
    """Every node's :meth:`~GraphNode.enter_fail_safe` once, then spin (timers still fire)
    until all report :meth:`~GraphNode.fail_safe_reached`, at most :data:`FAIL_SAFE_MAX_S`."""
    for node in nodes:
        if node.fail_safe_entered:
            continue
        node.fail_safe_entered = True
        try:
            node.enter_fail_safe(reason)
        except Exception as err:  # one node's failure must not keep the others energised
            print(f"ERROR: {node.get_name()} entering its fail-safe state: {err}",
                  file=sys.stderr)
    deadline = time.monotonic() + FAIL_SAFE_MAX_S
    while (ok() and time.monotonic() < deadline
           and not all(n.fail_safe_reached() for n in nodes)):
        executor.spin_once(timeout_sec=0.005)


def _spin_busy(executor: Executor, nodes: Sequence[GraphNode], busy: Sequence[GraphNode],
               jobs: IdleJobs, period_s: float) -> None:
    """Poll ``executor`` without sleeping for ``period_s``: after each event (or empty poll)
    every node's ``poll()``, then one deferred job if the ``busy`` nodes are idle."""
    for node in nodes:
        node.enter_busy_loop(jobs)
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


def _end_busy_loop(nodes: Sequence[GraphNode], jobs: IdleJobs) -> None:
    """Leave the busy loop: ``defer`` runs jobs at once again; queued jobs run now."""
    for node in nodes:
        node.leave_busy_loop()
    while jobs:
        jobs.popleft()[1]()


def _all_acked(node: GraphNode) -> bool:
    """True once every reliable reader of every publisher of ``node`` has acknowledged
    every sample (``wait_for_all_acked`` without waiting)."""
    zero = Duration(nanoseconds=0)
    return all(bool(pub.wait_for_all_acked(zero)) for pub in node.publishers)


def run_node(factory: Callable[[], GraphNode], args: Sequence[str] | None = None) -> int:
    """``main()`` of a one-node process: init, build, spin until done or signal, shut down.

    Returns 0 on success, 2 on invalid parameters, 1 on another mreseat error or when the
    node's ``failed`` (the plant's failed run, the recorder's unwritable bag) is set. The node's
    :attr:`~GraphNode.paths` are written for the launcher when it asked for them
    (:func:`~mreseat.runtime.path_report.write_path_report`).

    SIGINT, SIGTERM and SIGHUP stop the node cleanly (fail-safe, drain, close). The process
    gets SIGTERM when its parent dies (``PR_SET_PDEATHSIG``), and a parent that died before
    that was armed shows at the first stop check (:class:`ParentWatch`): an orphaned node
    process stops within :data:`STOP_POLL_S` and is gone within 1 s.
    """
    prefer_synchronous_publishing()
    reduce_timer_slack()  # before rclpy.init: the DDS threads inherit it
    parent = ParentWatch.start()
    try:
        apply_discovery_default()  # LOCALHOST unless the network was asked for (issue 12)
    except ParameterError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 2
    rclpy.init(args=list(args) if args is not None else None,
               signal_handler_options=SignalHandlerOptions.NO)
    _install_signal_handlers()
    try:
        try:
            node = factory()
        except ParameterError as err:
            print(f"ERROR: {err}", file=sys.stderr)
            return 2
        name, paths = node.get_fully_qualified_name(), dict(node.paths)
        try:
            spin_nodes([node], stop_nodes=[node], parent=parent)
        finally:
            write_path_report(name, paths | node.paths)
        return 1 if getattr(node, "failed", "") else 0  # the plant's run, the recorder's bag
    except MreseatError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 1
    finally:
        try_shutdown()
