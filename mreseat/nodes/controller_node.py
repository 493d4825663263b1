"""Controller node: ``suspension/state`` in, ``coil/current_cmd`` out, one command per state.

A thin shell around :func:`mreseat_control.registry.make_controller`: every state message is
converted to a :class:`~mreseat_core.interfaces.Measurement`, handed to the controller's
``step(measurement, dt_s)`` and the returned current is published. A controller with the
split step (:class:`~mreseat_core.interfaces.SplitStepController`, PSO-FNN) gives its command
first and finishes the step (online learning) after the publish, off the
sensor-to-command path; the results are the same to the last bit. In a process whose
executor runs the busy loop (the plant's ``realtime_pacing: busy``), where the command's own
deliveries are handled after this callback, the finish waits for the loop's idle window
(:meth:`~mreseat.runtime.graph_node.GraphNode.defer`) or for the next state, whichever
comes first. The command is limited to
``0 .. max_current_a`` (the coil's safe range; a controller returning more, or a non-finite
value, is clamped / replaced by 0 A and counted). A malformed state message is counted, logged
and skipped: the node never crashes on input.

Parameters are ROS parameters of the names in :class:`ControllerNodeParameters`; controller
specific options come as a YAML mapping in ``options`` (e.g. ``"{gain_n_s_per_m: 800}"``) and
PSO-FNN's trained parameters from ``parameters_file``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import yaml
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from mreseat.runtime.graph_node import GraphNode
from mreseat.runtime.parameters import declare_parameters, param
from mreseat.runtime.spin import run_node
from mreseat_core.errors import MessageError, ParameterError
from mreseat_core.interfaces import Controller, SplitStepController
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import COIL_CURRENT_CMD, SUSPENSION_STATE
from mreseat_msgs_py.wire import (
    WIRE_FALLBACK_REASON,
    WIRE_PATH,
    current_to_cdr,
    measurement_from_state_cdr,
)

__all__ = ["ControllerNode", "ControllerNodeParameters", "build_controller", "create_node", "main"]


@dataclass(frozen=True, slots=True)
class ControllerNodeParameters:
    """Parameters of the controller node."""

    controller: str = param(
        "psofnn", "Controller name in mreseat_control.registry (passive, skyhook, psofnn, ...)"
    )
    options: str = param("{}", "YAML mapping of controller options passed to make_controller")
    parameters_file: str = param(
        "", "Trained parameter file (PSO-FNN JSON); '' = the packaged default"
    )
    rate_hz: float = param(
        1000.0, "Control rate [Hz]; dt_s = 1/rate_hz is passed to step()", low=1.0, high=100000.0
    )
    max_current_a: float = param(
        2.0, "Upper limit of the commanded coil current [A] (coil safe range)", low=0.0, high=2.0
    )
    diagnostics_period_s: float = param(
        1.0, "Wall-clock period of /diagnostics [s] (0 = off)", low=0.0, high=60.0
    )

    def __post_init__(self) -> None:
        if not self.controller:
            msg = "controller='' is invalid; expected a registered controller name"
            raise ParameterError(msg)
        if not (0.0 < self.max_current_a <= 2.0):
            msg = (
                f"max_current_a={self.max_current_a!r} is out of range; "
                "expected 0 < value <= 2 A"
            )
            raise ParameterError(msg)

    @property
    def dt_s(self) -> float:
        """Control interval [s]."""
        return 1.0 / self.rate_hz

    def option_mapping(self) -> dict[str, Any]:
        """``options`` parsed, plus ``parameters_path`` from ``parameters_file`` if given."""
        try:
            options = yaml.safe_load(self.options) if self.options.strip() else {}
        except yaml.YAMLError as err:
            msg = f"options={self.options!r} is not valid YAML: {err}"
            raise ParameterError(msg) from err
        if options is None:
            options = {}
        if not isinstance(options, dict):
            msg = f"options={self.options!r} is invalid; expected a YAML mapping"
            raise ParameterError(msg)
        if self.parameters_file:
            options["parameters_path"] = self.parameters_file
        return options


def build_controller(params: ControllerNodeParameters) -> Controller:
    """The library controller these node parameters describe."""
    from mreseat_control.registry import make_controller

    return make_controller(params.controller, **params.option_mapping())


class ControllerNode(GraphNode):
    """Publishes one clamped current command per received suspension state."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("controller", **kwargs)
        self.params = declare_parameters(self, ControllerNodeParameters)
        self.controller = build_controller(self.params)
        self.controller.reset()
        # Build lazily initialised parts now, not in the loop (PSO-FNN's desired-current map
        # on first use would stall a real-time loop for hundreds of steps).
        if isinstance(getattr(type(self.controller), "best_current_map", None), property):
            _ = self.controller.best_current_map  # type: ignore[attr-defined]
        # PSO-FNN: FNN kernels and the estimator's tables (slow on first use).
        prewarm = getattr(self.controller, "prewarm", None)
        if callable(prewarm):
            prewarm(self.params.dt_s)
        self._rate_hz = self.params.rate_hz
        self._dt_s = self.params.dt_s
        self._max_current_a = self.params.max_current_a
        split = isinstance(self.controller, SplitStepController)
        self._step = self.controller.command if split else self.controller.step  # type: ignore[attr-defined]
        self._finish_step = self.controller.finish_step if split else None  # type: ignore[attr-defined]
        self.commands = 0
        self.clamped_commands = 0
        self._pub = self.create_publisher(
            Float64, COIL_CURRENT_CMD.name, qos_profile(COIL_CURRENT_CMD)
        )
        self.create_subscription(
            JointTrajectory, SUSPENSION_STATE.name, self._on_state,
            qos_profile(SUSPENSION_STATE), raw=True,  # parsed by mreseat_msgs_py.wire
        )
        self.record_path("wire", WIRE_PATH, WIRE_FALLBACK_REASON)
        self.start_diagnostics(self.params.diagnostics_period_s)

    def _on_state(self, data: bytes) -> None:
        try:
            measurement = measurement_from_state_cdr(data, self._rate_hz)
        except MessageError as err:
            self.bad_message(SUSPENSION_STATE.name, err)
            return
        command = float(self._step(measurement, self._dt_s))
        limited = min(max(command, 0.0), self._max_current_a) if math.isfinite(
            command
        ) else 0.0
        if limited != command:
            self.clamped_commands += 1
        self._pub.publish(current_to_cdr(limited))
        self.commands += 1
        if self._finish_step is not None:
            # in a busy-loop process: once the loop has closed (or the next command() does it)
            self.defer(self._finish_step)

    def diagnostic_values(self) -> dict[str, float | int | str]:
        values = super().diagnostic_values()
        values.update(
            controller=self.params.controller,
            commands=self.commands,
            clamped_commands=self.clamped_commands,
        )
        return values


def create_node(**kwargs: Any) -> ControllerNode:
    """Build the node (used by the in-process launcher)."""
    return ControllerNode(**kwargs)


def main(args: Sequence[str] | None = None) -> int:
    """Run the controller alone (``ros2 run mreseat controller``)."""
    return run_node(ControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
