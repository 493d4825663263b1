"""How ``mreseat launch`` drives its managed nodes: which, in what order, how long (no ROS).

The launcher is the graph's lifecycle manager, as nav2's ``lifecycle_manager`` (and
launch_ros's lifecycle events) drive managed nodes through the standard services
``/<node>/change_state`` (``lifecycle_msgs/srv/ChangeState``); the rclpy side is
:mod:`mreseat.launcher.lifecycle_client`. The managed nodes are the ``mreseat`` plant,
coil driver and controller (:data:`MANAGED_EXECUTABLES`), started with
``autostart:=false`` (:data:`AUTOSTART_OFF`).

**Start-up** (:class:`Startup`, polled by the launcher's loop, never blocking it):
*configure* each managed node as soon as it offers its ``change_state`` service (so the
nodes build their models in parallel, as they did in their constructors before they were
managed; every service within :data:`SERVICE_WAIT_S`, every configure answered within
:data:`CONFIGURE_TIMEOUT_S` after that: the plant discretises its levels, PSO-FNN
prewarms), then, once all are configured, *activate* in :data:`ACTIVATE_ORDER`: the coil
driver, then the controller, then the plant (each stage at most :data:`ACTIVATE_TIMEOUT_S`),
so nothing steps before the actuation path answers. A transition that fails (a bad parameter makes
configure return FAILURE, the node logs why) or times out ends the launch with an error
naming the node and the transition.

**Stop** (:func:`stop_stages`): before any signal, the active actuation path is deactivated:
the requests go out at once in :data:`DEACTIVATE_ORDER`, the controller's (it commands 0 A
and answers no more states) before the coil driver's (it ramps the coil to 0 A at its slew
limit and ignores commands), and their answers are awaited together; then the processes are
signalled as without lifecycle (plant and excitation, the recorder drained last). A node
that refuses or does not answer within :data:`DEACTIVATE_TIMEOUT_S` (stalled or dead) gets
its SIGINT at once (each node also goes to 0 A on its signal): the driver's 0 A never waits
for the controller, and a node's signal comes at most :data:`DEACTIVATE_TIMEOUT_S` later
than on the signal path alone.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from mreseat.runtime.lifecycle_states import TransitionName

__all__ = [
    "ACTIVATE_ORDER",
    "ACTIVATE_TIMEOUT_S",
    "AUTOSTART_OFF",
    "CONFIGURE_TIMEOUT_S",
    "DEACTIVATE_ORDER",
    "DEACTIVATE_TIMEOUT_S",
    "MANAGED_EXECUTABLES",
    "SERVICE_WAIT_S",
    "ManagedNode",
    "Startup",
    "stop_stages",
]

MANAGED_EXECUTABLES = ("coil_driver", "controller", "plant")
"""``exec`` names of package ``mreseat`` that are lifecycle nodes."""

ACTIVATE_ORDER = ("coil_driver", "controller", "plant")
"""Activation stages by ``exec`` name: the actuation path first, the plant (which starts
stepping) last."""

DEACTIVATE_ORDER = ("controller", "coil_driver")
"""Deactivation stages of a stop: the controller (0 A commanded), then the driver (ramp)."""

AUTOSTART_OFF = ("--ros-args", "-p", "autostart:=false")
"""Appended to a managed node's command line: the launcher drives its transitions."""

SERVICE_WAIT_S = 60.0
"""Longest wait [s] for the managed nodes' ``change_state`` services at start-up (the node
processes import numpy, scipy and rclpy first: seconds on a loaded host)."""

CONFIGURE_TIMEOUT_S = 60.0
"""Longest wait [s] for the configure of every managed node (``prewarm_levels`` and
PSO-FNN's tables are built there)."""

ACTIVATE_TIMEOUT_S = 10.0
"""Longest wait [s] for one activation stage."""

DEACTIVATE_TIMEOUT_S = 0.1
"""Longest wait [s] for the deactivate answers of a stop before the silent nodes are
signalled. A healthy round trip takes 1-10 ms here, up to ~30 ms at a load average of 13,
and 25 ms was crossed by a healthy stop in a full test-suite run: a threshold a healthy
stop crosses would report a fault that is none. The coil's 0 A does not wait for it (the
driver acts on its request at once; its own watchdog covers a stalled controller)."""


@dataclass(frozen=True, slots=True)
class ManagedNode:
    """A managed node of the launch: its process, its ``exec`` name, its full name."""

    key: str
    """The launcher's name of its process (the node's name, made unique)."""
    executable: str
    fqn: str
    """The fully qualified node name, ``/<namespace>/<name>``: its services are
    ``<fqn>/change_state`` and ``<fqn>/get_state``."""

    @staticmethod
    def full_name(namespace: str, name: str) -> str:
        """``/ns/name`` (``/name`` without a namespace)."""
        return f"{namespace.rstrip('/')}/{name}" if namespace.strip("/") else f"/{name}"


@dataclass
class Startup:
    """The start-up sequence as a state machine the launcher's loop polls (module doc).

    Call :meth:`due` each round with the nodes' service readiness and the time; send the
    transitions it returns, and report each answer with :meth:`answered` (``ok`` False for
    FAILURE or an error). :attr:`error` is set (and :attr:`done` stays False) when a
    transition fails or a wait times out; :attr:`done` once every node is active.
    """

    nodes: Sequence[ManagedNode]
    start_s: float
    stages: list[tuple[TransitionName, list[ManagedNode]]] = field(init=False)
    stage: int = 0
    """The index in :attr:`stages` (0: configure, node by node as their services appear)."""
    stage_start_s: float = field(init=False)
    unsent: list[ManagedNode] = field(default_factory=list)
    """Configure: the nodes whose service has not appeared yet."""
    waiting: dict[str, ManagedNode] = field(default_factory=dict)
    """Sent, not yet answered, by process key."""
    active: list[str] = field(default_factory=list)
    """Process keys of the nodes activated so far (the ones a stop deactivates)."""
    error: str = ""
    done: bool = False

    def __post_init__(self) -> None:
        configure: TransitionName = "configure"
        activate: TransitionName = "activate"
        self.stages = [(configure, list(self.nodes))] + [
            (activate, group) for exe in ACTIVATE_ORDER
            if (group := [n for n in self.nodes if n.executable == exe])]
        self.stage_start_s = self.start_s
        self.unsent = list(self.nodes)
        self.waiting = {}
        if not self.nodes:
            self.done = True

    def _timeout_s(self) -> float:
        if self.stage == 0:
            return SERVICE_WAIT_S + CONFIGURE_TIMEOUT_S
        return ACTIVATE_TIMEOUT_S

    def due(self, ready: Callable[[ManagedNode], bool],
            now_s: float) -> list[tuple[ManagedNode, TransitionName]]:
        """The transitions to request now (each node's once per stage)."""
        if self.done or self.error:
            return []
        if self.unsent and now_s - self.start_s > SERVICE_WAIT_S:
            missing = [n.fqn for n in self.unsent]
            self.error = (f"lifecycle: no change_state service of {missing} after "
                          f"{SERVICE_WAIT_S:g} s")
            return []
        if now_s - self.stage_start_s > self._timeout_s():
            transition = self.stages[self.stage][0]
            late = sorted(n.fqn for n in self.waiting.values())
            self.error = (f"lifecycle: {transition} of {late} not answered within "
                          f"{self._timeout_s():g} s")
            return []
        if self.stage == 0 and self.unsent:
            now_ready = [n for n in self.unsent if ready(n)]
            for node in now_ready:
                self.unsent.remove(node)
                self.waiting[node.key] = node
            return [(n, "configure") for n in now_ready]
        return []

    def _next_stage(self, now_s: float) -> list[tuple[ManagedNode, TransitionName]]:
        self.stage += 1
        self.stage_start_s = now_s
        if self.stage >= len(self.stages):
            self.done = True
            return []
        transition, group = self.stages[self.stage]
        self.waiting = {n.key: n for n in group}
        return [(n, transition) for n in group]

    def answered(self, node: ManagedNode, ok: bool,
                 now_s: float) -> list[tuple[ManagedNode, TransitionName]]:
        """``node`` answered the current stage's transition; returns the next stage's
        requests once the whole stage succeeded."""
        if self.error or node.key not in self.waiting:
            return []
        transition = self.stages[self.stage][0]
        del self.waiting[node.key]
        if not ok:
            self.error = (f"lifecycle: {transition} of {node.fqn} failed (the node's log "
                          "says why)")
            return []
        if transition == "activate":
            self.active.append(node.key)
        if self.waiting or self.unsent:
            return []
        return self._next_stage(now_s)


def stop_stages(active: Iterable[ManagedNode]) -> list[list[ManagedNode]]:
    """The deactivation stages of a stop over the ``active`` nodes: controllers, then coil
    drivers (empty stages dropped; the plant is stopped by its signal)."""
    nodes = list(active)
    stages = [[n for n in nodes if n.executable == exe] for exe in DEACTIVATE_ORDER]
    return [stage for stage in stages if stage]
