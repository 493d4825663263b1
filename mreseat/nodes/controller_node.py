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
value, is clamped / replaced by 0 A and counted in ``clamped_commands``) and, once the coil
driver has declared its limit on the latched ``coil/current_limit`` (remapped like the
command topic), to ``0 .. min(max_current_a, declared limit)``: a 1.8 A amplifier is never
commanded 2 A. The limit in use and the declared one are in ``/diagnostics``
(``current_limit_a``, ``driver_current_limit_a``: NaN while none is declared). A
declaration that is not finite and > 0 A is a counted bad message, ignored. The limit
applies from its arrival on: a driver publishes its declaration before its ``coil/current``
publisher exists and the plant starts stepping ``startup_settle_s`` (1 s) after that one is
matched, so the latched sample is delivered before the first state. A malformed state message is
counted, logged and skipped: the node never crashes on input.

**Lifecycle** (a managed node, :class:`~mreseat.runtime.managed_node.ManagedGraphNode`):
*configure* validates the parameters (a bad one: FAILURE with its message), builds and
prewarms the controller and creates the topics; *inactive* it answers no state; *activate*
answers each state (a re-activation resets the controller and the stale-input watchdog);
*deactivate* is the stop's 0 A below; ``autostart`` (default true) configures and activates
at start-up.

**Fail-safe: 0 A** (the passive, de-energised seat; issue 11):

- **Every stop** (the run's end, SIGINT/SIGTERM, the launcher's death, a timeout, an error:
  whatever makes :func:`~mreseat.runtime.spin.spin_nodes` stop) and the ``deactivate``
  transition (which every stop takes): the node publishes 0 A on ``coil/current_cmd``
  (the same publisher and wire path as every command) :data:`FAIL_SAFE_COMMANDS` times, one
  control period apart (a sample can be lost on the way), logs the reason, and commands
  nothing else from then on. :meth:`~ControllerNode.fail_safe_reached` is True once the last
  one is sent and every reliable reader has acknowledged it (at most
  :data:`FAIL_SAFE_ACK_WAIT_S` after it), so the process does not exit with the command
  unread. 0 A leaves the node within ``(FAIL_SAFE_COMMANDS - 1) / rate_hz`` (2 ms at 1 kHz)
  of the stop.
- **Stale input** (``time_mode: realtime`` only; in lock-step the plant drives the loop and
  detects a silent controller itself): when no valid ``suspension/state`` has arrived for
  ``state_timeout_s`` (default 20 ms), a timer checking every ``state_timeout_s / 4``
  (:func:`mreseat.actuation.stale_input.check_period_s`, 5 ms) publishes 0 A once, logs the
  silent topic (its resolved, remapped name) and the age of its last message, counts
  ``stale_input_trips``, raises ``/diagnostics`` to ERROR (published at once) and holds 0 A
  until a valid state arrives; that state is answered at once and control resumes. The
  0 A goes out within ``state_timeout_s + state_timeout_s / 4`` (25 ms) of the last valid
  state. The controller is **reset** at the trip (off the sensor-to-command path): what it
  remembered (PSO-FNN's frequency history and online-learned weights) is from before a gap
  of unknown length, and feeding it the next states as if they were contiguous would give
  a spurious frequency estimate and a jump; after the gap it starts as at the start of a
  run, from its trained state. After a resume ``/diagnostics`` stays WARN (the trips are
  counted), like a counted bad message. The watchdog is armed by the first valid state:
  before it nothing was commanded. The decision logic is ROS-free
  (:class:`mreseat.actuation.stale_input.StaleInput`); the per-state callback only stamps
  the arrival (no check on the sensor-to-command path).

- **The end of a run** is not a silence: the plant ends its state stream with an
  end-of-run marker (a ``suspension/state`` with no point,
  :func:`mreseat_msgs_py.wire.is_end_of_run_cdr`) however its run ends. The controller then
  commands 0 A at once (``end_of_run_commands``), disarms the stale-input watchdog (no
  trip, ``/diagnostics`` stays OK), resets the controller (the next run starts from its
  trained state) and answers the next state again: a new run of the plant needs no restart
  of the controller.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import yaml
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.duration import Duration
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from mreseat.actuation.stale_input import StaleInput, check_period_s
from mreseat.runtime.input_guard import (
    INPUT_RATE_FACTOR,
    input_burst,
    input_rate_hz,
    join_problems,
)
from mreseat.runtime.managed_node import ManagedGraphNode
from mreseat.runtime.parameters import declare_parameters, param
from mreseat.runtime.spin import run_node
from mreseat_core.errors import MessageError, ParameterError
from mreseat_core.interfaces import Controller, SplitStepController
from mreseat_core.modes import TimeMode, require_time_mode
from mreseat_msgs_py.conversions import current_limit_from_msg
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import COIL_CURRENT_CMD, COIL_CURRENT_LIMIT, SUSPENSION_STATE
from mreseat_msgs_py.wire import (
    WIRE_FALLBACK_REASON,
    WIRE_PATH,
    current_to_cdr,
    is_end_of_run_cdr,
    measurement_from_state_cdr,
)

__all__ = [
    "FAIL_SAFE_ACK_WAIT_S",
    "FAIL_SAFE_COMMANDS",
    "ControllerNode",
    "ControllerNodeParameters",
    "build_controller",
    "create_node",
    "main",
]

FAIL_SAFE_COMMANDS = 3
"""0 A commands published on a stop, one control period apart."""

FAIL_SAFE_ACK_WAIT_S = 0.05
"""After the last 0 A command of a stop, how long [s] :meth:`ControllerNode.fail_safe_reached`
waits for every reliable reader to acknowledge it before reporting the fail-safe reached
anyway (a stalled reader must not hold the stop)."""

_monotonic = time.monotonic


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
        2.0, "Upper limit of the commanded coil current [A] (coil safe range); once the coil "
        "driver declares its limit on coil/current_limit, min(max_current_a, that limit)",
        low=0.0, high=2.0,
    )
    diagnostics_period_s: float = param(
        1.0, "Wall-clock period of /diagnostics [s] (0 = off)", low=0.0, high=60.0
    )
    time_mode: TimeMode = param(
        "lockstep",
        "lockstep (the plant paces the loop and detects a silent controller: no input "
        "watchdog) or realtime (stale suspension/state -> 0 A, state_timeout_s)",
    )
    state_timeout_s: float = param(
        0.02,
        "Real time: no valid suspension/state for this long [s] -> command 0 A once and hold "
        "it until states return (checked every state_timeout_s/4; 20 ms = 20 control periods "
        "at 1 kHz)",
        low=0.001, high=10.0,
    )
    input_rate_factor: float = param(
        INPUT_RATE_FACTOR, "Real time: states admitted at most at input_rate_factor x "
        "rate_hz on average (bursts of 1 s of the loop); more are dropped unparsed, counted, WARN "
        "(0 = no limit; lock-step: none, the plant paces the loop)", low=0.0, high=1000.0,
    )

    def __post_init__(self) -> None:
        require_time_mode(self.time_mode)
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


class ControllerNode(ManagedGraphNode):
    """Publishes one clamped current command per received suspension state while active."""

    _commanding = False
    """True while active: states are answered (module docstring)."""
    _stopped = False
    """True from a deactivate (the 0 A commands of the fail-safe) to the next activate."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("controller", **kwargs)  # autostart: configure + activate

    # -- lifecycle -------------------------------------------------------------------------
    def configure_node(self) -> None:
        """Parameters, the controller (prewarmed), the topics and timers; no state is
        answered until :meth:`activate_node`."""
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
        """The limit in use [A]: min(max_current_a, the driver's declared limit)."""
        self.driver_limit_a: float | None = None
        """The coil driver's declared limit [A] (None: none declared yet)."""
        split = isinstance(self.controller, SplitStepController)
        self._step = self.controller.command if split else self.controller.step  # type: ignore[attr-defined]
        self._finish_step = self.controller.finish_step if split else None  # type: ignore[attr-defined]
        self.commands = 0
        self.clamped_commands = 0
        self.stale_zero_commands = 0
        """0 A commands published on a stale-input trip."""
        self.fail_safe_commands = 0
        """0 A commands published since :meth:`enter_fail_safe`."""
        self.end_of_run_commands = 0
        """0 A commands published on the plant's end-of-run markers."""
        self._commanding = False
        self._stopped = False
        self._fail_safe_reason = ""
        self._fail_safe_last_s = 0.0
        self._pub = self.create_publisher(
            Float64, COIL_CURRENT_CMD.name, qos_profile(COIL_CURRENT_CMD)
        )
        self._state_sub = self.create_subscription(
            JointTrajectory, SUSPENSION_STATE.name, self._on_state,
            qos_profile(SUSPENSION_STATE), raw=True,  # parsed by mreseat_msgs_py.wire
        )
        self._state_guard = self.guard_input(
            self._state_sub.topic_name,
            input_rate_hz(self.params.input_rate_factor, self._rate_hz,
                          self.params.time_mode == "realtime"),
            burst=input_burst(self._rate_hz))
        self._limit_sub = self.create_subscription(
            Float64, COIL_CURRENT_LIMIT.name, self._on_limit, qos_profile(COIL_CURRENT_LIMIT))
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        # The fail-safe's 0 A commands after the first, one control period apart; started by
        # enter_fail_safe (created here: no entity is added while the executor spins).
        self._fail_safe_timer = self.create_timer(self._dt_s, self._send_fail_safe,
                                                  clock=self._steady)
        self._fail_safe_timer.cancel()
        self._stale: StaleInput | None = None
        if self.params.time_mode == "realtime":
            self._stale = StaleInput(self.params.state_timeout_s)
            self.create_timer(check_period_s(self.params.state_timeout_s), self._check_input,
                              clock=self._steady)
        self.record_path("wire", WIRE_PATH, WIRE_FALLBACK_REASON)
        self.start_diagnostics(self.params.diagnostics_period_s)

    def activate_node(self) -> None:
        """Answer states from now on; a re-activation (after a deactivate) starts the
        controller and the stale-input watchdog afresh, as at the start of a run."""
        if self._stopped:
            self.controller.reset()
            self.fail_safe_commands = 0
            self._fail_safe_timer.cancel()
            if self._stale is not None:
                self._stale = StaleInput(self.params.state_timeout_s)
            self._stopped = False
        self._commanding = True

    def deactivate_node(self, reason: str) -> None:
        """The fail-safe: 0 A commanded, no state answered any more (:meth:`_command_zero`)."""
        self._command_zero(reason)

    def _on_state(self, data: bytes) -> None:
        if not self._commanding:
            return  # stopped: 0 A was commanded and stays (enter_fail_safe)
        if not self._state_guard.admit(_monotonic()):
            return  # a flood: dropped unparsed, counted (/diagnostics WARN)
        try:
            measurement = measurement_from_state_cdr(data, self._rate_hz)
        except MessageError as err:
            if is_end_of_run_cdr(data):
                self._end_of_run()
            else:
                self.bad_message(SUSPENSION_STATE.name, err)
            return
        stale = self._stale
        if stale is not None and stale.feed(_monotonic()):
            self._log_resume()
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

    def _on_limit(self, msg: Float64) -> None:
        """The coil driver declared its current limit: command within min(own, declared)."""
        try:
            limit_a = current_limit_from_msg(msg)
        except MessageError as err:
            self.bad_message(self._limit_sub.topic_name, err)
            return
        self.driver_limit_a = limit_a
        self._max_current_a = min(self.params.max_current_a, limit_a)
        self.get_logger().info(
            f"coil driver declares {limit_a:g} A on {self._limit_sub.topic_name!r}: commands "
            f"limited to 0..{self._max_current_a:g} A (max_current_a="
            f"{self.params.max_current_a:g}; limited commands counted in clamped_commands)")

    # -- stale input (real time) -----------------------------------------------------------
    def _check_input(self) -> None:
        """The watchdog's timer: 0 A once when the state input has just gone stale."""
        stale = self._stale
        if stale is None or not self._commanding:
            return
        trip = stale.check(_monotonic())
        if trip is None:
            return
        self._pub.publish(current_to_cdr(0.0))
        self.stale_zero_commands += 1
        # what the controller remembers is from before a gap of unknown length (module doc)
        self.controller.reset()
        self.get_logger().error(
            f"no valid state on {self._state_sub.topic_name!r} for {1e3 * trip.age_s:.1f} ms "
            f"(state_timeout_s={self.params.state_timeout_s:g}): commanded 0 A on "
            f"{self._pub.topic_name!r}, held until states return (stale_input_trips="
            f"{trip.trip}); controller reset"
        )
        self.defer(self.publish_diagnostics)

    def _end_of_run(self) -> None:
        """The plant's end-of-run marker: 0 A now, no stale trip, a fresh controller for the
        next run (module docstring)."""
        self._pub.publish(current_to_cdr(0.0))
        self.end_of_run_commands += 1
        if self._stale is not None:
            self._stale.disarm()
        self.controller.reset()
        self.get_logger().info(
            f"end of run on {self._state_sub.topic_name!r}: commanded 0 A on "
            f"{self._pub.topic_name!r}; the next state starts a new run"
        )

    def _log_resume(self) -> None:
        stale = self._stale
        assert stale is not None
        self.get_logger().warning(
            f"states on {self._state_sub.topic_name!r} are back after the silence of trip "
            f"{stale.trips} (longest silence {1e3 * stale.max_age_s:.1f} ms so far): control "
            "resumes"
        )

    # -- fail-safe: 0 A on every stop ------------------------------------------------------
    def _command_zero(self, reason: str) -> None:
        """Stop commanding; publish 0 A :data:`FAIL_SAFE_COMMANDS` times, a period apart
        (the ``deactivate`` transition, which every stop takes:
        :meth:`~mreseat.runtime.managed_node.ManagedGraphNode.enter_fail_safe`)."""
        if self._stopped:
            return
        self._commanding = False
        self._stopped = True
        self._fail_safe_reason = reason
        self._send_fail_safe()  # first: a log call can take milliseconds
        if self.fail_safe_commands < FAIL_SAFE_COMMANDS:
            self._fail_safe_timer.reset()
        self.get_logger().info(
            f"fail-safe ({reason}): commanding 0 A on {self._pub.topic_name!r} "
            f"{FAIL_SAFE_COMMANDS} times, {1e3 * self._dt_s:g} ms apart; no further commands"
        )

    def _send_fail_safe(self) -> None:
        if self.fail_safe_commands < FAIL_SAFE_COMMANDS:
            self._pub.publish(current_to_cdr(0.0))
            self.fail_safe_commands += 1
            self._fail_safe_last_s = _monotonic()
        if self.fail_safe_commands >= FAIL_SAFE_COMMANDS:
            self._fail_safe_timer.cancel()

    def fail_safe_reached(self) -> bool:
        """True once every 0 A command of the stop is sent and acknowledged by the reliable
        readers (or :data:`FAIL_SAFE_ACK_WAIT_S` passed since the last one); at once for a
        controller that was never activated (it commanded nothing)."""
        if not self._stopped and not self._commanding:
            return True
        if self.fail_safe_commands < FAIL_SAFE_COMMANDS:
            return False
        if _monotonic() - self._fail_safe_last_s >= FAIL_SAFE_ACK_WAIT_S:
            return True
        return bool(self._pub.wait_for_all_acked(Duration(nanoseconds=0)))

    # -- diagnostics -----------------------------------------------------------------------
    def diagnostic_status(self) -> tuple[str, str]:
        """ERROR while the state input is stale (0 A held), WARN once it tripped and came
        back (or for bad messages), else OK; after a stop the message names the fail-safe."""
        level, message = super().diagnostic_status()
        stale = self._stale
        if stale is not None and stale.stale and self._commanding:
            age = stale.age_s(_monotonic()) or 0.0
            level, message = "error", (f"no valid state on {self._state_sub.topic_name} "
                                       f"for {age:.3f} s: holding 0 A")
        elif stale is not None and stale.trips:
            level, message = "warn", (f"{stale.trips} stale-input trips on "
                                      f"{self._state_sub.topic_name}")
        message = join_problems(message, self.input_problems())
        if self._stopped:
            message = "; ".join(m for m in (f"fail-safe: 0 A ({self._fail_safe_reason})",
                                            message) if m)
        return level, message

    def diagnostic_values(self) -> dict[str, float | int | str]:
        values = super().diagnostic_values()
        values.update(
            controller=self.params.controller,
            commands=self.commands,
            clamped_commands=self.clamped_commands,
            current_limit_a=self._max_current_a,
            driver_current_limit_a=(math.nan if self.driver_limit_a is None
                                    else self.driver_limit_a),
            fail_safe_commands=self.fail_safe_commands,
            end_of_run_commands=self.end_of_run_commands,
        )
        # a model-based law's estimates (rotor speed, occupant, shocks), as it runs them
        estimates = getattr(getattr(self, "controller", None), "estimates", None)
        if callable(estimates):
            values.update({f"law_{key}": value for key, value in estimates().items()})
        stale = self._stale
        if stale is not None:
            age = stale.age_s(_monotonic())
            values.update(
                state_timeout_s=stale.timeout_s,
                input_stale=int(stale.stale),
                stale_input_trips=stale.trips,
                stale_input_resumes=stale.resumes,
                state_age_max_s=stale.max_age_s,
            )
            if age is not None:  # None before the first state
                values["state_age_s"] = age
        return values


def create_node(**kwargs: Any) -> ControllerNode:
    """Build the node (used by the in-process launcher)."""
    return ControllerNode(**kwargs)


def main(args: Sequence[str] | None = None) -> int:
    """Run the controller alone (``ros2 run mreseat controller``)."""
    return run_node(ControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
