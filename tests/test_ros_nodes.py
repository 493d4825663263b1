"""Node shells in one process: bad input is counted (never a crash), parameters validated.

The controller and coil driver nodes run on an EventsExecutor in this process, in a random
ROS domain with localhost discovery; a probe node publishes well-formed and malformed
messages on the documented topics and listens to the answers and to ``/diagnostics``.
"""

from __future__ import annotations

import math
import time
from typing import Any

import pytest

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402
from trajectory_msgs.msg import JointTrajectory  # noqa: E402

from mreseat_core.errors import ParameterError  # noqa: E402
from mreseat_msgs_py.conversions import (  # noqa: E402
    SuspensionState,
    diagnostics_from_msg,
    state_to_msg,
)

pytestmark = pytest.mark.ros


def _spin_until(executor: Any, predicate: Any, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)
        if predicate():
            return True
    return False


def test_controller_and_coil_driver_survive_bad_messages(context: Any) -> None:
    from rclpy.experimental import EventsExecutor

    from mreseat.nodes.coil_driver_node import CoilDriverNode
    from mreseat.nodes.controller_node import ControllerNode

    params = ["--ros-args", "-p", "controller:=skyhook", "-p", "diagnostics_period_s:=0.2"]
    controller = ControllerNode(context=context, cli_args=params, use_global_arguments=False)
    coil = CoilDriverNode(context=context, use_global_arguments=False,
                          cli_args=["--ros-args", "-p", "diagnostics_period_s:=0.2"])
    probe = rclpy.create_node("probe", context=context)
    qos = QoSProfile(depth=100)
    state_pub = probe.create_publisher(JointTrajectory, "suspension/state", qos)
    cmd_pub = probe.create_publisher(Float64, "coil/current_cmd", qos)
    commands: list[float] = []
    currents: list[float] = []
    diags: dict[str, dict[str, str]] = {}
    probe.create_subscription(Float64, "coil/current_cmd", lambda m: commands.append(m.data), qos)
    probe.create_subscription(Float64, "coil/current", lambda m: currents.append(m.data), qos)
    probe.create_subscription(DiagnosticArray, "/diagnostics",
                              lambda m: diags.update(diagnostics_from_msg(m)), 10)
    executor = EventsExecutor(context=context)
    for node in (controller, coil, probe):
        executor.add_node(node)
    try:
        assert _spin_until(executor, lambda: controller.count_publishers("suspension/state") > 0
                           and coil.count_publishers("coil/current_cmd") > 1, 10.0)
        # seat moving up faster than the floor: skyhook (Eq. 5-18) switches the coil on
        good = state_to_msg(SuspensionState(0, (0.0,) * 4, (0.0, 0.2, 0.0, 0.0), (0.0,) * 4, 0.0))
        bad = state_to_msg(SuspensionState(0, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, 0.0))
        bad.joint_names = ["floor"]
        state_pub.publish(bad)
        state_pub.publish(good)
        cmd_pub.publish(Float64(data=math.nan))
        cmd_pub.publish(Float64(data=7.5))  # beyond the safe range: the model clamps it
        assert _spin_until(executor, lambda: len(currents) >= 3, 10.0)
        assert controller.bad_messages == 1
        assert coil.bad_messages == 1
        assert 2.0 in commands  # the good state got its command
        assert max(currents) == 2.0  # ideal coil clamps 7.5 A to the 0..2 A range
        assert min(currents) >= 0.0
        assert _spin_until(executor, lambda: all(
            diags.get(name, {}).get("bad_messages") == "1"
            for name in ("/controller", "/coil_driver")), 5.0), diags
    finally:
        executor.shutdown()
        for node in (controller, coil, probe):
            node.destroy_node()


@pytest.mark.parametrize(("node", "arg", "message"), [
    ("coil_driver", "command_timeout_s:=0", r"'command_timeout_s' .* is 0.0; expected 0.0005 "),
    ("coil_driver", "max_current_a:='2'", r"'max_current_a' .* is '2' \(str\); expected a "
                                          "number"),
    ("coil_driver", "rate_hz:=0", r"'rate_hz' .* is 0.0; expected 1 <= value <= 100000"),
    ("plant", "initial_current_a:=3", r"'initial_current_a' .* is 3.0; expected 0 <= value"),
    ("plant", "rate_hz:=true", r"'rate_hz' .* is True \(bool\); expected a number"),
], ids=["int-below-range", "string-for-double", "rate-0", "int-above-range", "bool"])
def test_every_value_type_is_range_checked(context: Any, node: str, arg: str,
                                           message: str) -> None:
    """Issue 12: an integer (or a string, a bool) for a double parameter skipped rclpy's
    range check, so ``command_timeout_s:=0`` and ``initial_current_a:=3`` were accepted."""
    from mreseat.nodes.coil_driver_node import CoilDriverNode
    from mreseat.nodes.plant_node import PlantNode

    cls = {"coil_driver": CoilDriverNode, "plant": PlantNode}[node]
    with pytest.raises(ParameterError, match=message):
        cls(context=context, use_global_arguments=False, cli_args=["--ros-args", "-p", arg])


def test_an_output_dir_that_cannot_be_made_is_a_clear_error(context: Any) -> None:
    """Issue 12: ``output_dir:=/proc/x`` ended in a FileNotFoundError traceback."""
    from mreseat.nodes.recorder_node import RecorderNode

    with pytest.raises(ParameterError, match=r"output_dir='/proc/x' cannot be created \(No "
                                             r"such file or directory\); expected a writable"):
        RecorderNode(context=context, use_global_arguments=False,
                     cli_args=["--ros-args", "-p", "output_dir:=/proc/x"])


def test_invalid_parameters_raise_with_the_value(context: Any) -> None:
    from mreseat.nodes.coil_driver_node import CoilDriverNode
    from mreseat.nodes.plant_node import PlantNodeParameters

    with pytest.raises(ParameterError, match=r"time_mode='sometimes' is invalid"):
        PlantNodeParameters(time_mode="sometimes")
    with pytest.raises(ParameterError, match=r"parameter 'max_current_a' .* is invalid"):
        CoilDriverNode(context=context, use_global_arguments=False,
                       cli_args=["--ros-args", "-p", "max_current_a:=3.5"])


def test_string_array_parameter_selects_recorded_topics(context: Any, tmp_path: Any) -> None:
    from mreseat.nodes.recorder_node import RecorderNode

    recorder = RecorderNode(context=context, use_global_arguments=False, cli_args=[
        "--ros-args", "-p", f"output_dir:={tmp_path}", "-p", "bag_name:=sel",
        "-p", "topics:=['suspension/state', 'coil/current']"])
    try:
        assert recorder.params.topics == ("suspension/state", "coil/current")
        assert sorted(recorder.counts) == ["/coil/current", "/suspension/state"]
        # the direct MCAP appending (tests/test_mcap_append.py) writes, and says so
        assert recorder.paths == {"recorder": "mcap-append"}
        assert recorder.diagnostic_values()["recorder_path"] == "mcap-append"
    finally:
        recorder.close()
        recorder.destroy_node()
    # nothing was published: the empty bag is removed (issue 12: no empty bag folder behind)
    assert not (tmp_path / "sel").exists()


def test_nodes_record_their_paths_and_log_each_choice_once(context: Any) -> None:
    """The wire path is in the nodes' diagnostics; a choice is logged once per process, a
    fast path at DEBUG, a fallback at INFO with its reason."""
    from mreseat.nodes.coil_driver_node import CoilDriverNode
    from mreseat.nodes.controller_node import ControllerNode

    nodes = [CoilDriverNode(context=context, use_global_arguments=False),
             ControllerNode(context=context, use_global_arguments=False,
                            cli_args=["--ros-args", "-p", "controller:=skyhook"])]
    try:
        for node in nodes:
            assert node.paths == {"wire": "struct"}
            assert node.diagnostic_values()["wire_path"] == "struct"
        logged: list[tuple[str, str]] = []

        class Logger:
            def debug(self, text: str) -> None:
                logged.append(("debug", text))

            def info(self, text: str) -> None:
                logged.append(("info", text))

        node = nodes[0]
        node.get_logger = Logger  # type: ignore[assignment,method-assign]
        node.record_path("wire", "struct")  # logged when the node was built
        node.record_path("probe_kind", "probe-fast")
        node.record_path("probe_kind", "probe-library", "the library's version differs")
        nodes[1].record_path("probe_kind", "probe-library", "the library's version differs")
        assert logged == [("debug", "probe_kind path: probe-fast"),
                          ("info", "probe_kind path: probe-library (the library's version "
                                   "differs)")]
        assert node.diagnostic_values()["probe_kind_path"] == "probe-library"
    finally:
        for node in nodes:
            node.destroy_node()


def test_the_controller_reports_the_laws_estimates_in_its_diagnostics(context: Any) -> None:
    """A model-based law's rotor speed and occupant estimates are in /diagnostics
    (``law_*``); a law without estimates adds nothing."""
    from mreseat.nodes.controller_node import ControllerNode

    guarded = ControllerNode(context=context, use_global_arguments=False,
                             cli_args=["--ros-args", "-p", "controller:=shock-guard"])
    plain = ControllerNode(context=context, use_global_arguments=False,
                           cli_args=["--ros-args", "-p", "controller:=skyhook"])
    try:
        values = guarded.diagnostic_values()
        assert values["law_rotor_speed_scale"] == 1.0
        assert values["law_occupant_mass_kg"] == pytest.approx(60.67)
        assert values["law_shocks"] == 0.0
        assert not any(key.startswith("law_") for key in plain.diagnostic_values())
    finally:
        guarded.destroy_node()
        plain.destroy_node()


def test_excitation_publishes_messages_on_the_rclpy_wire_path(
        context: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    """With wire's rclpy fallback the excitation sends floor chunk messages (rclpy's
    serialized chunk is padded, which rosbags rejects) and records the path and reason."""
    from mreseat.nodes import excitation_node
    from mreseat_msgs_py.conversions import floor_chunk_to_msg
    from mreseat_msgs_py.wire import floor_chunk_to_cdr

    fast = excitation_node.ExcitationNode(context=context, use_global_arguments=False)
    monkeypatch.setattr(excitation_node, "WIRE_PATH", "rclpy")
    monkeypatch.setattr(excitation_node, "WIRE_FALLBACK_REASON", "another CDR layout")
    slow = excitation_node.ExcitationNode(context=context, use_global_arguments=False)
    try:
        assert fast._floor_message is floor_chunk_to_cdr
        assert fast.paths == {"wire": "struct"}
        assert slow._floor_message is floor_chunk_to_msg
        assert slow.paths == {"wire": "rclpy"}
    finally:
        fast.destroy_node()
        slow.destroy_node()


def test_plant_state_bytes_are_the_documented_state() -> None:
    """The plant's per-step serialization is state_to_cdr(state_from_outputs(...)), the
    documented content of suspension/state (its joints picked by name)."""
    from mreseat.nodes.plant_node import (
        PlantNodeParameters,
        build_stepper,
        state_cdr_from_outputs,
        state_from_outputs,
    )
    from mreseat_msgs_py.wire import state_to_cdr
    from mreseat_plant.excitation import make_excitation

    exc = make_excitation("bell412-noise", 0.01, 1000.0, seed=3)
    stepper = build_stepper(PlantNodeParameters())
    stepper.reset()
    names = stepper.plant.dof_names
    joints = (names.index("seat"), names.index("connector"), names.index("head"))
    assert len(set(joints)) == 3
    for k in range(10):
        out = stepper.step(exc.sample(k), 0.1 * k)
        stamp_ns = k * 1_000_000
        state = state_from_outputs(out, stamp_ns)
        assert state_cdr_from_outputs(out, stamp_ns, joints) == state_to_cdr(state)
    assert state.positions_m[3] == out.displacement_m[names.index("head")]


def test_controller_node_deferred_finish_gives_the_step_commands(context: Any) -> None:
    """In a busy loop the controller node defers PSO-FNN's bookkeeping to the idle window
    (GraphNode.defer) or, if that has not come, to the next state: the published commands
    are still step()'s, to the last bit."""
    from collections import deque

    import numpy as np

    from mreseat.nodes.controller_node import ControllerNode
    from mreseat_control.registry import make_controller
    from mreseat_msgs_py.wire import current_from_cdr, state_values_to_cdr

    node = ControllerNode(context=context, use_global_arguments=False,
                          cli_args=["--ros-args", "-p", "controller:=psofnn"])
    try:
        sent: list[float] = []
        node._pub.publish = lambda data: sent.append(current_from_cdr(data))  # type: ignore[method-assign]
        jobs: deque[Any] = deque()
        node.enter_busy_loop(jobs)
        reference = make_controller("psofnn")
        reference.reset()
        rng = np.random.default_rng(4)
        want = []
        for k in range(3000):
            t = k * 1e-3
            a0 = 0.8 * math.sin(2 * math.pi * 5.0 * t) + 0.1 * rng.normal()
            a4, vs = 0.5 * rng.normal(), 0.02 * rng.normal()
            data = state_values_to_cdr(k * 1_000_000, 0.0, 0.0, 0.0, 0.0, 0.0, vs, 0.0, 0.0,
                                       a0, 0.0, 0.0, a4, 0.0)
            want.append(reference.step(node_measurement(data), 1e-3))
            node._on_state(data)
            assert jobs[-1][1] == node.controller.finish_step  # type: ignore[attr-defined]
            if k % 3 == 0:  # the idle window came: the queued finish runs
                while jobs:
                    jobs.popleft()[1]()
                assert node.controller._pending is None  # type: ignore[attr-defined]
            else:
                assert node.controller._pending is not None  # type: ignore[attr-defined]
        assert sent == want
        assert len(set(sent)) > 100
        # outside a busy loop the finish runs right after the publish
        node.leave_busy_loop()
        node._on_state(data)
        assert node.controller._pending is None  # type: ignore[attr-defined]
    finally:
        node.destroy_node()


def node_measurement(data: bytes) -> Any:
    from mreseat_msgs_py.wire import measurement_from_state_cdr

    return measurement_from_state_cdr(data, 1000.0)


def test_realtime_pairing_survives_a_state_the_controller_never_got(context: Any) -> None:
    """FIFO pairing of commands with states: states left unanswered beyond
    pairing_horizon_s are dropped and counted, so a lost state does not add its age to
    every later latency."""
    from mreseat.nodes.plant_node import PlantNode
    from mreseat_msgs_py.wire import current_to_cdr

    node = PlantNode(context=context, use_global_arguments=False, cli_args=[
        "--ros-args", "-p", "time_mode:=realtime", "-p", "pairing_horizon_s:=0.05"])
    try:
        now = time.monotonic()
        # 20 states published 0.5 s ago were lost (a stall outlasting the history), then a
        # state 1 ms ago that the controller answers now
        node.loop.commands.pending.extend(now - 0.5 + 1e-3 * i for i in range(20))
        node.loop.commands.pending.append(now - 1e-3)
        node._on_command(current_to_cdr(0.5))
        assert node.loop.commands.expired == 20
        assert node.loop.commands.unmatched == 0
        assert 1e-3 <= node.loop.commands.latencies_s[-1] < 0.05  # not ~0.5 s
        # the same for the measured current
        node.loop.replies.pending.extend([now - 0.3, now - 2e-3])
        node._on_current(current_to_cdr(0.5))
        assert node.loop.replies.expired == 1
        assert 2e-3 <= node.loop.replies.latencies_s[-1] < 0.05
        summary = node.summary()
        assert summary["expired_commands"] == 20
        assert summary["expired_replies"] == 1
    finally:
        node.destroy_node()
