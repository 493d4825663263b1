"""The managed (lifecycle) variant of :class:`~mreseat.runtime.graph_node.GraphNode`.

:class:`ManagedGraphNode` is a :class:`GraphNode` with rclpy's lifecycle state machine
(``rclpy.lifecycle.LifecycleNodeMixin``: the standard services ``/<node>/change_state``,
``/<node>/get_state``, ``/<node>/get_available_states``, ``/<node>/get_available_transitions``
and the ``/<node>/transition_event`` topic of ``lifecycle_msgs``), the way ros2_control's
hardware components and nav2's servers are driven. The plant, the coil driver and the
controller are managed nodes; the states (:mod:`mreseat.runtime.lifecycle_states`) map onto
what they do:

``unconfigured``
    Only the lifecycle services exist: no parameter of the node is read, nothing is
    published or received.
``configure`` -> ``inactive``
    :meth:`ManagedGraphNode.configure_node`: the parameters are read and validated, the
    model built, the publishers, subscriptions and timers created. A bad parameter (or any
    error) makes the transition return FAILURE, logged as an error with the message of the
    :class:`~mreseat_core.errors.ParameterError` (kept in :attr:`configure_error`); whatever
    the failed configure created is destroyed and the node is ``unconfigured`` again.
    Inactive nodes energise nothing: the driver publishes no current (0 A after a
    deactivate), the controller answers no state, the plant does not step.
``activate`` -> ``active``
    :meth:`~ManagedGraphNode.activate_node`: normal operation.
``deactivate`` -> ``inactive``
    :meth:`~ManagedGraphNode.deactivate_node`: the way to 0 A, the nodes' fail-safe (the
    controller commands 0 A and answers no more, the driver ramps the coil to 0 A at its
    slew limit and ignores commands, the plant stops stepping).
``cleanup`` -> ``unconfigured``
    What configure created is destroyed (:meth:`~ManagedGraphNode.cleanup_node` first).
``shutdown`` (from any state) -> ``finalized``
    From ``active`` it deactivates first (0 A first), then the node's ``done`` future is set,
    so a node process run by :func:`~mreseat.runtime.spin.run_node` stops (its usual stop:
    fail-safe wait, drain, close) and exits.

**Every stop ends on 0 A.** :func:`~mreseat.runtime.spin.spin_nodes` calls
:meth:`~ManagedGraphNode.enter_fail_safe` on every stop (a signal, the run's end, the
launcher's death, an error): an active node takes the ``deactivate`` transition there (a
lifecycle manager sees it in ``transition_event``), an inactive or unconfigured one is at
0 A already. The fail-safe's bounded times are the nodes' own (the controller: 0 A within
2 ms, the driver: the ramp at its slew limit; at most
:data:`~mreseat.runtime.spin.FAIL_SAFE_MAX_S` = 0.5 s of waiting).

**Stand-alone use** (``python -m mreseat.nodes.<x>``, ``--single-process`` launches, a node
built in a test): the ``autostart`` parameter (nav2's name, default true) configures and
activates the node at the end of its constructor, before anything spins; a configure that
fails there raises its error (a bad parameter: :class:`ParameterError`, exit status 2 of
the node process, as before the nodes were managed). ``mreseat launch`` starts its managed
nodes with ``autostart:=false`` and drives the transitions itself
(:mod:`mreseat.launcher.lifecycle_plan`).
"""

from __future__ import annotations

import sys
import traceback
from dataclasses import dataclass
from typing import Any

from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn

from mreseat.runtime.graph_node import GraphNode
from mreseat.runtime.lifecycle_states import path
from mreseat.runtime.parameters import declare_parameters, param
from mreseat_core.errors import MreseatError

__all__ = ["LifecycleParameters", "ManagedGraphNode"]

_SUCCESS = TransitionCallbackReturn.SUCCESS
_FAILURE = TransitionCallbackReturn.FAILURE


@dataclass(frozen=True, slots=True)
class LifecycleParameters:
    """Parameters every managed node has."""

    autostart: bool = param(
        True,
        "Configure and activate the node at start-up (nav2's name); false: stay "
        "unconfigured until a lifecycle manager (mreseat launch) drives /<node>/change_state",
    )


class ManagedGraphNode(LifecycleNodeMixin, GraphNode):
    """A :class:`GraphNode` with the lifecycle state machine (module docstring).

    Subclasses implement :meth:`configure_node`, :meth:`activate_node`,
    :meth:`deactivate_node` (the way to 0 A) and optionally :meth:`cleanup_node`, and keep
    their constructor to ``super().__init__(name, **kwargs)``: the autostart runs at its end.
    """

    configured = False
    """True in ``inactive`` and ``active``."""
    active = False
    """True in ``active`` only: the node may energise the coil."""
    finalized = False
    configure_error = ""
    """Why the last configure failed ('' if it did not)."""

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        GraphNode.__init__(self, node_name, **kwargs)
        LifecycleNodeMixin.__init__(self, enable_communication_interface=True)
        self.lifecycle = declare_parameters(self, LifecycleParameters)
        self._transition_reason = ""
        self._configure_exception: BaseException | None = None
        self._entities: list[Any] = []
        """Publishers, subscriptions and timers the last configure created."""
        if self.lifecycle.autostart:
            self.autostart()

    # -- the subclass's part -----------------------------------------------------------------
    def configure_node(self) -> None:
        """Read and validate the parameters, build the model, create the entities; raise
        (:class:`~mreseat_core.errors.ParameterError`, ...) to refuse."""

    def activate_node(self) -> None:
        """Start normal operation; raise to refuse."""

    def deactivate_node(self, reason: str) -> None:
        """Go to 0 A and stop energising (the node's fail-safe), for ``reason``."""

    def cleanup_node(self) -> None:
        """Release what :meth:`configure_node` built besides its entities (destroyed after)."""

    # -- transitions ---------------------------------------------------------------------------
    @property
    def lifecycle_state(self) -> str:
        """The current state's label (``unconfigured``, ``inactive``, ``active``,
        ``finalized``, or a transition state while one runs)."""
        return str(self._state_machine.current_state[1])

    def autostart(self) -> None:
        """Configure and activate now (``autostart``); re-raise what made configure fail."""
        for transition in path(self.lifecycle_state, "active"):
            result = (self.trigger_configure() if transition == "configure"
                      else self.trigger_activate())
            if result != _SUCCESS:
                if self._configure_exception is not None:
                    raise self._configure_exception
                msg = f"{self.get_name()}: autostart: {transition} returned {result.name}"
                raise RuntimeError(msg)

    def _entity_ids(self) -> set[int]:
        return {id(e) for e in (*self.publishers, *self.subscriptions, *self.timers)}

    def _destroy_entities(self, entities: list[Any]) -> None:
        for entity in entities:
            if entity in self.timers:
                self.destroy_timer(entity)
            elif entity in self.subscriptions:
                self.destroy_subscription(entity)
            elif entity in self.publishers:
                self.destroy_publisher(entity)
        self._diag_pub = None  # created by configure (start_diagnostics), if at all

    def _new_entities(self, before: set[int]) -> list[Any]:
        return [e for e in (*self.publishers, *self.subscriptions, *self.timers)
                if id(e) not in before]

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        before = self._entity_ids()
        self._configure_exception = None
        try:
            self.configure_node()
        except Exception as err:  # any refusal: FAILURE with its message, never a crash
            self._configure_exception = err
            self.configure_error = str(err) or type(err).__name__
            self.get_logger().error(f"configure failed: {self.configure_error}")
            if not isinstance(err, MreseatError):  # a bug, not a refusal: its traceback
                traceback.print_exc(file=sys.stderr)
            self._destroy_entities(self._new_entities(before))
            return _FAILURE
        self._entities = self._new_entities(before)
        self.configure_error = ""
        self.configured = True
        return _SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.activate_node()
        except Exception as err:
            self.get_logger().error(f"activate refused: {err}")
            return _FAILURE
        self.active = True
        self.get_logger().info("activated")
        return _SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._deactivate()
        return _SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.cleanup_node()
        finally:
            self._destroy_entities(self._entities)
            self._entities = []
            self.configured = False
        return _SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        if self.active:
            self._transition_reason = self._transition_reason or "shutdown transition"
            self._deactivate()  # 0 A first
        self.finalized = True
        if not self.done.done():
            self.done.set_result(True)  # run_node stops: fail-safe wait, drain, close
        return _SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        if self.active:  # an error in a transition from active: still end on 0 A
            self._transition_reason = "error in a lifecycle transition"
            self._deactivate()
        return _SUCCESS

    def _deactivate(self) -> None:
        reason = self._transition_reason or "deactivate transition"
        self._transition_reason = ""
        self.active = False
        try:
            self.deactivate_node(reason)
        except Exception as err:  # logged; the caller's fail-safe wait still bounds the stop
            print(f"ERROR: {self.get_name()} deactivating ({reason}): {err}", file=sys.stderr)
            traceback.print_exc(file=sys.stderr)

    def diagnostic_values(self) -> dict[str, float | int | str]:
        """The base's counters and ``lifecycle_state``."""
        values = super().diagnostic_values()
        values["lifecycle_state"] = self.lifecycle_state
        return values

    # -- the runtime's fail-safe hook --------------------------------------------------------
    def enter_fail_safe(self, reason: str) -> None:
        """Every stop: an active node takes the ``deactivate`` transition (its 0 A); an
        inactive or unconfigured one is at 0 A already."""
        if not self.active:
            return
        self._transition_reason = reason
        try:
            self.trigger_deactivate()
        finally:
            if self.active:  # the state machine refused: 0 A all the same
                self._transition_reason = reason
                self._deactivate()
