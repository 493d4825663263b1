"""The launcher's lifecycle client: ``change_state`` calls to the managed nodes (rclpy).

:class:`LifecycleDriver` carries out :mod:`mreseat.launcher.lifecycle_plan` over the standard
``lifecycle_msgs`` services, from an rclpy context of its own in the launcher process
(created after every node process was started: no fork after rclpy's threads exist; no
signal handler of rclpy's: the launcher's own stay). Start-up is polled by the launcher's
loop (:meth:`LifecycleDriver.poll`, never blocking); the stop's deactivation blocks at most
:data:`~mreseat.launcher.lifecycle_plan.DEACTIVATE_TIMEOUT_S` (every request sent at once),
a node that does not answer in time being signalled at once
(:meth:`LifecycleDriver.deactivate_actuation`).
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

from mreseat.launcher.lifecycle_plan import (
    DEACTIVATE_TIMEOUT_S,
    ManagedNode,
    Startup,
    stop_stages,
)
from mreseat.runtime.lifecycle_states import TransitionName

__all__ = ["TRANSITION_IDS", "LifecycleDriver"]

_DEBUG = bool(os.environ.get("MRESEAT_LIFECYCLE_DEBUG"))
"""Log every transition request with its time (``MRESEAT_LIFECYCLE_DEBUG=1``)."""

TRANSITION_IDS: dict[str, int] = {"configure": 1, "cleanup": 2, "activate": 3, "deactivate": 4}
"""``lifecycle_msgs/msg/Transition`` ids; ``shutdown`` (three ids, one per start state) is
requested by its label."""


class LifecycleDriver:
    """Drives ``nodes`` through start-up and the stop's deactivation (module docstring)."""

    def __init__(self, nodes: Sequence[ManagedNode], say: Callable[[str], None]) -> None:
        import rclpy
        from lifecycle_msgs.srv import ChangeState
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        self._say = say
        self.nodes = list(nodes)
        self._context = Context()
        rclpy.init(args=["mreseat_launch"], context=self._context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self._node = rclpy.create_node(f"mreseat_launch_{os.getpid()}", context=self._context,
                                       start_parameter_services=False)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._request_type = ChangeState.Request
        self._clients = {n.key: self._node.create_client(ChangeState, f"{n.fqn}/change_state")
                         for n in self.nodes}
        self.startup = Startup(self.nodes, time.monotonic())
        self._pending: dict[str, tuple[ManagedNode, Any]] = {}
        self.deactivated_s: dict[str, float] = {}
        """Seconds from the start of the stop to each node's deactivate answer."""
        self.stop_note = ""
        """The nodes whose deactivate was refused or late, signalled at once ('' if none)."""

    # -- requests ----------------------------------------------------------------------------
    def _ready(self, node: ManagedNode) -> bool:
        return bool(self._clients[node.key].service_is_ready())

    def _request(self, node: ManagedNode, transition: TransitionName) -> Any:
        request = self._request_type()
        if transition == "shutdown":
            request.transition.label = "shutdown"
        else:
            request.transition.id = TRANSITION_IDS[transition]
        return self._clients[node.key].call_async(request)

    def _send(self, requests: Sequence[tuple[ManagedNode, TransitionName]]) -> None:
        for node, transition in requests:
            self._pending[node.key] = (node, self._request(node, transition))

    # -- start-up ----------------------------------------------------------------------------
    def poll(self) -> str:
        """One round of start-up (no wait): returns the error that ends the launch, or ''."""
        startup = self.startup
        if startup.done or startup.error:
            return startup.error
        now = time.monotonic()
        sent = startup.due(self._ready, now)
        if _DEBUG:
            for node, transition in sent:
                self._say(f"lifecycle: {transition} {node.fqn} at {now - startup.start_s:.3f} s")
        self._send(sent)
        if not self._pending:
            return startup.error
        self._executor.spin_once(timeout_sec=0.0)
        for key, (node, future) in list(self._pending.items()):
            if not future.done():
                continue
            del self._pending[key]
            response = future.result()
            ok = response is not None and bool(response.success)
            self._send(startup.answered(node, ok, now))
        if startup.done:
            self._say(f"lifecycle: {len(self.nodes)} managed nodes configured and active "
                      f"({now - startup.start_s:.2f} s after the launcher's client started)")
        return startup.error

    @property
    def starting(self) -> bool:
        """True while start-up is under way (poll often)."""
        return not (self.startup.done or self.startup.error)

    # -- the stop ----------------------------------------------------------------------------
    def deactivate_actuation(self, alive: Callable[[str], bool], t0_s: float,
                             interrupt: Callable[[str], None]) -> None:
        """Deactivate the active controller(s) and coil driver(s) (live processes only):
        the requests go out at once in :func:`stop_stages` order (controllers first), and
        the answers are awaited together, at most :data:`DEACTIVATE_TIMEOUT_S`, so the
        driver's 0 A never waits for a stalled controller's answer.

        A node that refuses or does not answer in time is ``interrupt``-ed at once (the
        launcher's SIGINT to its process: its own fail-safe) and named in :attr:`stop_note`.
        ``t0_s``: the stop's start (monotonic) for :attr:`deactivated_s`."""
        active = [n for n in self.nodes if n.key in self.startup.active and alive(n.key)]
        self._pending.clear()
        futures = {n.key: (n, self._request(n, "deactivate"))
                   for stage in stop_stages(active) for n in stage}
        deadline = time.monotonic() + DEACTIVATE_TIMEOUT_S
        while True:
            for key, (_, future) in futures.items():
                if key not in self.deactivated_s and future.done() and (
                        (response := future.result()) is not None and response.success):
                    self.deactivated_s[key] = time.monotonic() - t0_s
            if all(f.done() for _, f in futures.values()) or time.monotonic() >= deadline:
                break
            self._executor.spin_once(timeout_sec=0.001)
        if _DEBUG:
            self._say(f"lifecycle: deactivate {[n.fqn for n, _ in futures.values()]} "
                      f"answered {1e3 * (time.monotonic() - t0_s):.1f} ms after the stop began")
        notes: list[str] = []
        for key, (node, future) in futures.items():
            if key in self.deactivated_s:
                continue
            interrupt(key)
            what = "refused" if future.done() else (
                f"not answered within {1e3 * DEACTIVATE_TIMEOUT_S:g} ms")
            notes.append(f"deactivate of {node.fqn} {what}: signalled at once")
        if notes:
            self.stop_note = "; ".join(notes)
            self._say(f"lifecycle: {self.stop_note}")

    def close(self) -> None:
        """Destroy the client node and shut its context down."""
        from rclpy.utilities import try_shutdown

        with contextlib.suppress(Exception):
            self._executor.shutdown(timeout_sec=0.1)
            self._node.destroy_node()
        with contextlib.suppress(Exception):
            try_shutdown(context=self._context)
