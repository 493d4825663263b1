"""Real-time plumbing: scheduling parameters, the excitation's start, the latency pairing.

The timing *quality* (p99, deadline misses) depends on the machine and is measured by
``bench/bench_graph.py``; these tests check the mechanisms: that the scheduling parameters
reach every thread of the node's process (read back from the OS), that the real-time floor
stream waits for the plant and not for the first subscriber, and that the latency series
are paired state by state (each measured current is caused by its command, so its latency is
never shorter).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

rclpy = pytest.importorskip("rclpy")

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from trajectory_msgs.msg import JointTrajectory  # noqa: E402

from mreseat_core.errors import ParameterError  # noqa: E402
from tests._ros_harness import (  # noqa: E402
    ROOT,
    launch,
    random_domain_id,
    ros_env,
    state_stream_ends_with_the_marker,
)

pytestmark = pytest.mark.ros


def test_scheduling_parameters_reject_a_cpu_this_machine_lacks() -> None:
    from mreseat.runtime.scheduling import SchedulingParameters

    cpus = os.cpu_count() or 1
    with pytest.raises(ParameterError, match=rf"cpu_affinity=\[0, {cpus}\] names CPU\(s\) "
                                             rf"\[{cpus}\]; expected ids 0..{cpus - 1}"):
        SchedulingParameters(cpu_affinity=(0, cpus))


_PROBE = r"""
import json, os, sys, rclpy
from mreseat.nodes.coil_driver_node import CoilDriverNode
rclpy.init(args=sys.argv[1:])
node = CoilDriverNode()
before = sorted({os.sched_getscheduler(t) for t in map(int, os.listdir("/proc/self/task"))})
node.start_scheduling()  # what spin_nodes does before spinning
tids = [int(t) for t in os.listdir("/proc/self/task")]
print(json.dumps({
    "threads": len(tids),
    "nice": sorted({os.getpriority(os.PRIO_PROCESS, t) for t in tids}),
    "affinity": sorted({tuple(sorted(os.sched_getaffinity(t))) for t in tids}),
    "policy": sorted({os.sched_getscheduler(t) for t in tids}),
    "priority": sorted({os.sched_getparam(t).sched_priority for t in tids}),
    "problems": node.scheduling_problems,
    "diag": node.diagnostic_values().get("scheduling_applied"),
    "policy_before_start": before,
}))
node.destroy_node()
rclpy.shutdown()
"""


def _probe(*params: str) -> dict[str, Any]:
    args = ["--ros-args", *(x for p in params for x in ("-p", p))]
    out = subprocess.run([sys.executable, "-c", _PROBE, *args], cwd=ROOT, env=ros_env(),
                         capture_output=True, text=True, timeout=60, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_scheduling_parameters_reach_every_thread_of_the_process() -> None:
    """nice and affinity on all threads (DDS's included), read back from the OS."""
    baseline = _probe()
    assert baseline["threads"] > 1  # rclpy/FastDDS threads exist before the node's own
    assert baseline["nice"] == [os.getpriority(os.PRIO_PROCESS, 0)]  # the parent's, unchanged
    assert baseline["diag"] is None
    cpu = max(os.sched_getaffinity(0))
    got = _probe("nice:=7", f"cpu_affinity:=[{cpu}]")
    assert got["problems"] == []
    assert got["diag"] == "yes"
    assert got["nice"] == [7]
    assert got["affinity"] == [[cpu]]


def test_fifo_priority_is_applied_or_reported() -> None:
    """SCHED_FIFO needs CAP_SYS_NICE: applied to every thread, or a reported problem."""
    got = _probe("thread_priority:=5")
    if got["problems"]:
        assert got["diag"] == "no"
        assert "thread" in got["problems"][0]
    else:
        assert got["policy_before_start"] == [os.SCHED_OTHER]  # building the node: unchanged
        assert got["policy"] == [os.SCHED_FIFO]
        assert got["priority"] == [5]
        assert got["diag"] == "yes"


def test_realtime_floor_stream_waits_for_the_plant_not_the_first_subscriber(
        context: Any) -> None:
    """A recorder that subscribes first must not start the wall clock: by the time a slow
    plant arrives, the chunks it needs would have left the transient-local history."""
    from rclpy.experimental import EventsExecutor

    from mreseat.nodes.excitation_node import ExcitationNode

    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    excitation = ExcitationNode(context=context, use_global_arguments=False, cli_args=[
        "--ros-args", "-p", "time_mode:=realtime", "-p", "duration_s:=2.0",
        "-p", "diagnostics_period_s:=0.0"])
    recorder = rclpy.create_node("recorder", context=context)
    plant = rclpy.create_node("plant", context=context)
    executor = EventsExecutor(context=context)
    for node in (excitation, recorder, plant):
        executor.add_node(node)
    got: list[int] = []
    try:
        recorder.create_subscription(JointTrajectory, "floor/trajectory",
                                     lambda m: got.append(len(m.points)), qos)
        deadline = time.monotonic() + 1.5
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        assert excitation._wall_start is None
        assert excitation.chunks == 0
        assert got == []
        plant.create_subscription(JointTrajectory, "floor/trajectory", lambda m: None, qos)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and excitation.chunks == 0:
            executor.spin_once(timeout_sec=0.02)
        assert excitation._wall_start is not None
        assert excitation.chunks >= 1  # lookahead_s = 0.2 s of 50-sample chunks at once
    finally:
        executor.shutdown()
        for node in (excitation, recorder, plant):
            node.destroy_node()


@pytest.mark.parametrize(("pacing", "single_process"), [("thread", False), ("busy", True)])
def test_realtime_latencies_are_paired_state_by_state(tmp_path: Path, pacing: str,
                                                      single_process: bool) -> None:
    """Every state is answered once, in order: no reply or command is unmatched, none is
    dropped from the statistics, and a measured current never comes before its command.
    With busy pacing (the plant ticked from the executor's loop) simulated time still keeps
    up with the wall clock and every state is recorded."""
    result, err = launch("scenario.launch.yaml", {
        "controller": "skyhook", "duration_s": 2.0, "time_mode": "realtime", "record": "true",
        "realtime_pacing": pacing, "bag_dir": tmp_path, "bag_name": "rt",
        "summary_path": tmp_path / "s.json",
    }, ros_env(), single_process=single_process, timeout_s=120.0)
    assert result["returncode"] == 0, err[-3000:]
    s = json.loads((tmp_path / "s.json").read_text())
    assert s["steps"] == 2000
    assert 1.9 <= s["wall_s"] <= 2.5  # paced by the wall clock, not run flat out
    from mreseat.bags import bag_info

    topics = bag_info(tmp_path / "rt")["topics"]
    assert topics["/suspension/state"]["count"] == 2000 + 1  # + the end-of-run marker
    assert state_stream_ends_with_the_marker(tmp_path / "rt")
    assert s["unmatched_replies"] == 0
    assert s["unmatched_commands"] == 0
    # the last replies may still be in flight when the run ends: every state is accounted for
    assert s["replies"] + s["awaiting_replies"] == s["steps"]
    assert s["awaiting_commands"] <= s["awaiting_replies"]
    for q in ("p50", "p99", "max"):
        assert 0.0 < s[f"command_latency_{q}_s"] <= s[f"latency_{q}_s"]


def test_busy_pacing_refuses_a_fifo_priority(context: Any) -> None:
    """A SCHED_FIFO thread that never sleeps would starve the process: refused, named."""
    from mreseat.nodes.plant_node import PlantNode

    with pytest.raises(ParameterError, match=r"realtime_pacing='busy' with thread_priority=50"):
        PlantNode(context=context, use_global_arguments=False, cli_args=[
            "--ros-args", "-p", "time_mode:=realtime", "-p", "realtime_pacing:=busy",
            "-p", "thread_priority:=50"])
    # refused before any scheduling reached this (the test) process
    assert os.sched_getscheduler(0) == os.SCHED_OTHER


def test_busy_loop_polls_the_node_between_events(monkeypatch: pytest.MonkeyPatch) -> None:
    """spin_nodes with a node wanting the busy loop: poll() runs continuously (not once per
    0.1 s wait) and the executor still delivers messages."""
    from std_msgs.msg import Float64

    from mreseat.runtime.graph_node import GraphNode
    from mreseat.runtime.spin import spin_nodes

    assert not rclpy.ok()  # spin_nodes runs on the default context, as the nodes' processes
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rclpy.init(domain_id=random_domain_id())

    class Busy(GraphNode):
        def __init__(self) -> None:
            super().__init__("busy_probe")
            self.polls = 0
            self.got: list[float] = []
            self.pub = self.create_publisher(Float64, "busy_probe", 10)
            self.create_subscription(Float64, "busy_probe", lambda m: self.got.append(m.data), 10)
            self.start = math.inf  # the busy loop's first poll (spin_nodes' set-up may be slow)

            self.ran: dict[str, float] = {}
            self.queued: dict[str, float] = {}

        def wants_busy_loop(self) -> bool:
            return True

        def idle(self) -> bool:  # busy until 0.2 s, idle after
            return time.monotonic() - self.start > 0.2

        def job(self, name: str) -> None:
            self.queued[name] = time.monotonic()
            self.defer(lambda: self.ran.__setitem__(name, time.monotonic()))

        def poll(self) -> None:
            self.polls += 1
            if self.polls == 1:
                self.start = time.monotonic()
            if self.polls % 1000 == 0 and len(self.got) < 5:
                self.pub.publish(Float64(data=float(self.polls)))
            age = time.monotonic() - self.start
            if self.polls == 1:
                self.job("while busy")
            if age > 0.3 and "while idle" not in self.queued:
                self.job("while idle")
            if age > 0.5 and not self.done.done():
                self.done.set_result(True)

    try:
        node = Busy()
        spin_nodes([node], stop_nodes=[node], timeout_s=5.0)
    finally:
        rclpy.try_shutdown()
    assert node.polls > 2000  # a blocking loop would poll a handful of times in 0.5 s
    assert len(node.got) >= 1
    from mreseat.runtime.spin import IDLE_JOB_MAX_WAIT_S

    # a job deferred while the node is busy waits (but at most IDLE_JOB_MAX_WAIT_S + a poll)
    waited = node.ran["while busy"] - node.queued["while busy"]
    assert IDLE_JOB_MAX_WAIT_S <= waited < 0.2
    # once idle, a deferred job runs at the next poll
    assert node.ran["while idle"] - node.queued["while idle"] < 0.01
