"""The recorder reads the states only once the writers of the commands and the current are
matched (``states_after_writers``), in a real recorder process.

Why: the plant starts a run when the recorder reads its states, and DDS matches each pair of
participants on its own. Before, a recorder that had matched the plant but not yet the
controller missed the run's first commands: a CI bag held 995 of 1000 commands while the
stand-in driver answered all of them. The reference here is the ROS graph itself (which
readers the recorder has on ``/suspension/state``) while a test node adds the writers one by
one, and the recorder's own log.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from _ros_harness import ros_env, start, stop, wait_for

pytestmark = pytest.mark.ros

STATE = "/suspension/state"
COMMAND = "/coil/current_cmd"
CURRENT = "/coil/current"
QUIET_S = 1.5
"""How long the state reader must stay absent while a writer is missing [s]."""


@pytest.fixture
def probe() -> Iterator[tuple[dict[str, str], Any]]:
    """A test node in the test's own domain: it watches the graph and owns the writers."""
    import rclpy

    env = ros_env()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env["ROS_DOMAIN_ID"]))
    node = rclpy.create_node("recorder_start_probe", context=context)
    try:
        yield env, node
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def _recorder(tmp_path: Path, env: dict[str, str], *extra: str) -> Any:
    return start([sys.executable, "-m", "mreseat.nodes.recorder_node", "--ros-args",
                  "-p", f"output_dir:={tmp_path}", "-p", "bag_name:=run", *extra], env)


def _state_readers(node: Any) -> int:
    """The recorder's readers of the states, as the graph shows them."""
    return sum(1 for info in node.get_subscriptions_info_by_topic(STATE)
               if info.node_name == "recorder")


def _recorder_seen(node: Any) -> bool:
    return any(info.node_name == "recorder"
               for info in node.get_subscriptions_info_by_topic(COMMAND))


def test_the_recorder_reads_states_only_once_command_and_current_writers_are_matched(
        tmp_path: Path, probe: tuple[dict[str, str], Any]) -> None:
    from std_msgs.msg import Float64

    from mreseat_msgs_py.qos import qos_profile
    from mreseat_msgs_py.topics import COIL_CURRENT, COIL_CURRENT_CMD

    env, node = probe
    recorder = _recorder(tmp_path, env)
    try:
        assert wait_for(lambda: _recorder_seen(node), 60.0), "the recorder never came up"
        # no writers: its other readers are there, the state reader is not
        assert not wait_for(lambda: _state_readers(node) > 0, QUIET_S)
        command_writer = node.create_publisher(Float64, COMMAND, qos_profile(COIL_CURRENT_CMD))
        assert not wait_for(lambda: _state_readers(node) > 0, QUIET_S), \
            "states read with the coil driver's writer missing"
        assert wait_for(lambda: command_writer.get_subscription_count() >= 1, 10.0)
        node.create_publisher(Float64, CURRENT, qos_profile(COIL_CURRENT))
        assert wait_for(lambda: _state_readers(node) == 1, 10.0), \
            "no state reader after both writers appeared"
    finally:
        out = stop(recorder)
    assert f"reading {STATE} once writers of {COMMAND} and {CURRENT} are matched" in out, out
    assert f"writers of {COMMAND}, {CURRENT} matched: reading {STATE}" in out, out


def test_without_the_gate_the_states_are_read_at_once(
        tmp_path: Path, probe: tuple[dict[str, str], Any]) -> None:
    """``states_after_writers:=false`` (a recorder of a graph with no controller or driver):
    the state reader is there with no writer at all."""
    env, node = probe
    recorder = _recorder(tmp_path, env, "-p", "states_after_writers:=false")
    try:
        assert wait_for(lambda: _state_readers(node) == 1, 60.0)
    finally:
        out = stop(recorder)
    assert "once writers of" not in out, out
