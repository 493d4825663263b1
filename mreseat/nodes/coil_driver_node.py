"""Simulated coil driver node: ``coil/current_cmd`` in, ``coil/current`` (measured) out.

The node a real coil driver replaces (same two ``std_msgs/Float64`` topics, nothing else
changes; see ``docs/node_graph.md``). It wraps the coil model of the simulation core
(:mod:`mreseat_plant.simulation.coil`: first-order lag, slew limit, 0..2 A limit), so the
closed loop of the graph is the closed loop of the offline simulation. ``coil/current``
carries the *step-mean* current of each interval, the current the plant holds for the step
(what an averaging current sensor of a real driver reports).

Time modes (``time_mode``):

``lockstep``
    One measured current per received command: the model advances one control interval
    ``1/rate_hz`` per command, and the reply is published at once.
``realtime``
    A wall-clock timer at ``rate_hz`` advances the model with the latest command (held when
    none arrived, counted as ``held_commands``) and publishes the measured current.

A non-finite command is counted and ignored (the last command is held); the model itself
limits the current to its safe range.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rclpy.clock import Clock, ClockType
from std_msgs.msg import Float64

from mreseat.runtime.graph_node import GraphNode
from mreseat.runtime.parameters import declare_parameters, param
from mreseat.runtime.spin import run_node
from mreseat_core.errors import MessageError, ParameterError
from mreseat_core.modes import TimeMode, require_time_mode
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import COIL_CURRENT, COIL_CURRENT_CMD
from mreseat_msgs_py.wire import (
    WIRE_FALLBACK_REASON,
    WIRE_PATH,
    current_from_cdr,
    current_to_cdr,
)

__all__ = ["CoilDriverNode", "CoilDriverNodeParameters", "build_coil", "create_node", "main"]

COIL_MODELS = ("lag", "ideal")


@dataclass(frozen=True, slots=True)
class CoilDriverNodeParameters:
    """Parameters of the simulated coil driver (see :mod:`mreseat_plant.simulation.coil`)."""

    model: str = param(
        "ideal", "Coil model: ideal (thesis: the command at once) or lag (L/R lag, slew, limit)"
    )
    time_constant_s: float = param(
        0.02, "L/R time constant of the lag model [s]", low=0.0, high=10.0
    )
    slew_rate_a_per_s: float = param(
        200.0, "Largest |dI/dt| of the lag model [A/s] (.inf = no limit)"
    )
    max_current_a: float = param(2.0, "Upper current limit [A] (coil safe range)", low=0.0,
                                 high=2.0)
    rate_hz: float = param(1000.0, "Driver update rate [Hz]", low=1.0, high=100000.0)
    time_mode: TimeMode = param("lockstep", "lockstep (one reply per command) or realtime (timer)")
    diagnostics_period_s: float = param(
        1.0, "Wall-clock period of /diagnostics [s] (0 = off)", low=0.0, high=60.0
    )

    def __post_init__(self) -> None:
        require_time_mode(self.time_mode)
        if self.model not in COIL_MODELS:
            msg = f"model={self.model!r} is invalid; expected one of {COIL_MODELS}"
            raise ParameterError(msg)
        if not (0.0 < self.max_current_a <= 2.0):
            msg = (f"max_current_a={self.max_current_a!r} is out of range; "
                   "expected 0 < value <= 2 A")
            raise ParameterError(msg)


def build_coil(params: CoilDriverNodeParameters) -> Any:
    """The library coil driver model these parameters describe."""
    from mreseat_plant.simulation.coil import CoilDriverParameters, make_coil_driver

    if params.model == "ideal":
        return make_coil_driver(None, params.max_current_a)
    return make_coil_driver(
        CoilDriverParameters(
            time_constant_s=params.time_constant_s,
            slew_rate_a_per_s=params.slew_rate_a_per_s,
            max_current_a=params.max_current_a,
        )
    )


class CoilDriverNode(GraphNode):
    """Applies the coil model to each command and publishes the measured current."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("coil_driver", **kwargs)
        self.params = declare_parameters(self, CoilDriverNodeParameters)
        self.coil = build_coil(self.params)
        self.coil.reset()
        self.dt_s = 1.0 / self.params.rate_hz
        self.command_a = 0.0
        self.commands = 0
        self.updates = 0
        self.held_commands = 0
        self._fresh = False
        self._pub = self.create_publisher(Float64, COIL_CURRENT.name, qos_profile(COIL_CURRENT))
        self.create_subscription(
            Float64, COIL_CURRENT_CMD.name, self._on_command, qos_profile(COIL_CURRENT_CMD),
            raw=True,  # parsed by mreseat_msgs_py.wire
        )
        self.record_path("wire", WIRE_PATH, WIRE_FALLBACK_REASON)
        if self.params.time_mode == "realtime":
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(self.dt_s, self._on_tick, clock=wall)
        self.start_diagnostics(self.params.diagnostics_period_s)

    def _update(self) -> None:
        # The step-mean current is what acts on the MRE during the interval (and what an
        # averaging current sensor reports); see mreseat_plant.simulation.coil.
        current_a = float(self.coil.advance(self.command_a, self.dt_s).mean_current_a)
        self._pub.publish(current_to_cdr(current_a))
        self.updates += 1

    def _on_command(self, data: bytes) -> None:
        try:
            self.command_a = current_from_cdr(data)
        except MessageError as err:
            self.bad_message(COIL_CURRENT_CMD.name, err)
            if self.params.time_mode == "lockstep":
                self.held_commands += 1
                self._update()  # keep the loop closed with the held command
            return
        self.commands += 1
        if self.params.time_mode == "lockstep":
            self._update()
        else:
            self._fresh = True

    def _on_tick(self) -> None:
        if not self._fresh:
            self.held_commands += 1
        self._fresh = False
        self._update()

    def diagnostic_values(self) -> dict[str, float | int | str]:
        values = super().diagnostic_values()
        values.update(
            commands=self.commands,
            updates=self.updates,
            held_commands=self.held_commands,
            command_a=self.command_a,
        )
        return values


def create_node(**kwargs: Any) -> CoilDriverNode:
    """Build the node (used by the in-process launcher)."""
    return CoilDriverNode(**kwargs)


def main(args: Sequence[str] | None = None) -> int:
    """Run the simulated coil driver alone (``ros2 run mreseat coil_driver``)."""
    return run_node(CoilDriverNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
