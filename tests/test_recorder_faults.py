"""The recorder under faults, in real processes: SIGKILLed mid-stream, and fed bad messages.

A publisher process (:data:`PUBLISHER`) streams the graph's message types in real time at
500 Hz per topic, each stamped with the wall clock when it is published, to a recorder
process (``mreseat.nodes.recorder_node``). The reference for what a kill may lose is that
wall clock: the test notes ``time.time_ns()`` right before the SIGKILL, and the recovered
bag's last log time (the stamp of the last message salvaged) must be within
:data:`MAX_LOSS_S` of it. The injecting mode sends garbage bytes and stamps that cannot be a
log time (-1, 2038, nanosec >= 1e9) between good messages.
"""

from __future__ import annotations

import os
import random
import re
import signal
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from _ros_harness import ros_env, start, stop, wait_for
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from mreseat.bags import bag_info, damage, iter_messages, recover_bag
from mreseat.bags.reader import UndecodableMessages

pytestmark = pytest.mark.ros

MAX_LOSS_S = 0.25
STALL_S = 0.3
"""What a SIGKILL may lose (issue 12), against the recorder's chunk_period_s of 0.1 s."""
TOPICS = ("/head/accel", "/coil/current", "/suspension/state")

PUBLISHER = r"""
import sys, time
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import AccelStamped
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

mode = sys.argv[1]
rclpy.init()
node = rclpy.create_node("stream")
qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
accel = node.create_publisher(AccelStamped, "/head/accel", qos)
current = node.create_publisher(Float64, "/coil/current", qos)
state = node.create_publisher(JointTrajectory, "/suspension/state", qos)
while accel.get_subscription_count() == 0 or state.get_subscription_count() == 0:
    rclpy.spin_once(node, timeout_sec=0.05)
time.sleep(0.5)
print("streaming", flush=True)

def stamped(msg, ns):
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
    return msg

def good(k):
    ns = time.time_ns()
    a = stamped(AccelStamped(), ns)
    a.accel.linear.z = float(k)
    accel.publish(a)
    current.publish(Float64(data=0.001 * (k % 2000)))
    s = stamped(JointTrajectory(), ns)
    s.joint_names = ["floor", "seat", "connector", "head"]
    s.points = [JointTrajectoryPoint(positions=[0.0] * 4, velocities=[0.0] * 4,
                                     accelerations=[0.0] * 4, effort=[0.0, 0.0, 1.0, 0.0])]
    state.publish(s)

def bad():
    a = AccelStamped()
    a.header.stamp.sec = -1  # the stamp -1 of issue 12
    accel.publish(a)
    a.header.stamp.sec = 2**31 - 1  # 2038: far ahead of the wall clock
    accel.publish(a)
    accel.publish(b"\x00\x01\x00\x00" + bytes.fromhex("ffffffff") + b"garbage bytes")
    accel.publish(b"\x00\x01\x00\x00\x05\x00\x00\x00\x00\xca\x9a\x3b")  # nanosec 1e9
    print("injected", flush=True)

k = 0
period = 0.002
next_t = time.monotonic()
end = time.monotonic() + float(sys.argv[2])
while time.monotonic() < end:
    good(k)
    k += 1
    if mode == "inject" and k == 300:
        bad()
    next_t += period
    time.sleep(max(0.0, next_t - time.monotonic()))
print("done", k, flush=True)
rclpy.shutdown()
"""


def _recorder(out: Path, name: str, env: dict[str, str], *extra: str) -> Any:
    topics = "[" + ",".join(f"'{t}'" for t in (*TOPICS, "/diagnostics")) + "]"
    return start([sys.executable, "-m", "mreseat.nodes.recorder_node", "--ros-args",
                  "-p", f"output_dir:={out}", "-p", f"bag_name:={name}",
                  "-p", f"topics:={topics}", "-p", "diagnostics_period_s:=0.2", *extra], env)


def _bytes_on_disk(bag: Path) -> int:
    files = list(bag.glob("*.mcap"))
    return files[0].stat().st_size if files else 0


def _readable_by_both(bag: Path) -> tuple[int, int]:
    """(messages, last log time [ns]) through rosbags' AnyReader; the mcap reader agrees."""
    with AnyReader([bag]) as reader:
        times = [t for _, t, _ in reader.messages(
            connections=[c for c in reader.connections if c.topic != "/diagnostics"])]
        total = reader.message_count
    with next(bag.glob("*.mcap")).open("rb") as f:
        assert sum(1 for _ in make_reader(f).iter_messages()) == total
    return total, max(times)


def _kill_and_recover(tmp_path: Path, env: dict[str, str], name: str, wait_s: float,
                      *extra: str) -> float:
    """Start a recorder, let it record ``wait_s`` of the stream, SIGKILL it; returns the
    log time lost before the kill [s], after checking the recovered bag."""
    rec = _recorder(tmp_path, name, env, *extra)
    bag = tmp_path / name
    try:
        assert wait_for(lambda: _bytes_on_disk(bag) > 20_000, 20.0), stop(rec)
        time.sleep(wait_s)
        kill_ns = time.time_ns()
        os.killpg(rec.pid, signal.SIGKILL)
        rec.wait(timeout=5)
    finally:
        out = stop(rec)
    assert rec.returncode == -signal.SIGKILL, out
    assert not (bag / "metadata.yaml").exists()
    assert "no metadata.yaml" in damage(bag)
    report = recover_bag(bag)
    assert report.message_count > 0, report
    count, last_ns = _readable_by_both(Path(report.output))
    assert count == report.message_count
    assert set(TOPICS) <= set(report.topics)
    return (kill_ns - last_ns) * 1e-9


@pytest.mark.slow
def test_a_sigkilled_recorder_leaves_a_bag_recover_salvages_to_the_last_tenth(
        tmp_path: Path) -> None:
    """Three kills at seeded random times: at most 0.25 s of log time lost each; with the
    old size-only chunks (``chunk_period_s:=0``) the same kill loses far more."""
    env = ros_env()
    pub = start([sys.executable, "-c", PUBLISHER, "stream", "60"], env)
    pick = random.Random(12)
    try:
        losses = [_kill_and_recover(tmp_path, env, f"kill{i}", pick.uniform(0.3, 1.5))
                  for i in range(3)]
        assert all(0.0 <= loss <= MAX_LOSS_S for loss in losses), losses
        old = _kill_and_recover(tmp_path, env, "size_only", 1.2, "-p", "chunk_period_s:=0.0")
    finally:
        stop(pub)
    print(f"lost per kill: {[f'{x:.3f}' for x in losses]} s; size-only chunks: {old:.3f} s")
    assert old > MAX_LOSS_S  # the test tells the two apart


def test_bad_messages_are_recorded_counted_and_reported_never_fatal(tmp_path: Path) -> None:
    """Garbage bytes, stamp -1, a 2038 stamp and nanosec 1e9 on ``/head/accel``: the recorder
    records them, counts them (``bad_stamps``, ``bad_messages``), says WARN in
    ``/diagnostics``, keeps recording and closes the bag on SIGINT."""
    env = ros_env()
    rec = _recorder(tmp_path, "bad", env)
    pub = start([sys.executable, "-c", PUBLISHER, "inject", "2.5"], env)
    bag = tmp_path / "bag_unused"
    try:
        pub_out = ""
        assert wait_for(lambda: pub.poll() is not None, 40.0)
        pub_out = stop(pub)
        assert "injected" in pub_out, pub_out
        assert "done" in pub_out, pub_out
        time.sleep(0.6)  # a diagnostics period or two after the last message
        assert rec.poll() is None, stop(rec)  # alive
        os.killpg(rec.pid, signal.SIGINT)
        rec.wait(timeout=15)
    finally:
        stop(pub)
        out = stop(rec)
    assert rec.returncode == 0, out
    assert "Traceback" not in out, out
    bag = tmp_path / "bad"
    info = bag_info(bag)  # closed: metadata.yaml and summary written
    sent = int(pub_out.split("done")[1].split()[0])
    accel = info["topics"]["/head/accel"]["count"]
    assert accel == sent + 4, (accel, sent)  # every good one and the four bad ones
    assert info["topics"]["/suspension/state"]["count"] == sent
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == "/head/accel"]
        raw = [(t, bytes(d)) for _, t, d in reader.messages(connections=conns)]
        diag = [reader.deserialize(d, c.msgtype) for c, _, d in reader.messages(
            connections=[c for c in reader.connections if c.topic == "/diagnostics"])]
    assert any(b"garbage bytes" in d for _, d in raw)
    # the bag's readers skip the two that do not decode, and say so (a warning, counted)
    with pytest.warns(UndecodableMessages, match=r"skipped 2 messages"):
        decoded = list(iter_messages(bag, "/head/accel"))
    assert len(decoded) == sent + 2  # stamp -1 and 2038 decode: their bytes are a message
    assert all(0 < t < time.time_ns() for t, _ in raw)  # every log time a usable one
    statuses = [s for arr in diag for s in arr.status if s.name.endswith("recorder")]
    last = statuses[-1]
    values = {kv.key: kv.value for kv in last.values}
    assert values["bad_stamps"] == "4", values
    assert values["bad_messages"] == "4", values
    assert last.level == 1  # WARN
    assert "ignored bad message on '/head/accel'" in out or "bad message" in out, out
    assert values["drain_cut"] == "no", values  # the stream had ended: the drain went quiet
    assert not info["drain_cut"]


def test_a_drain_cut_by_its_bound_is_reported_in_the_bag(tmp_path: Path) -> None:
    """SIGINT while the stream goes on: the recorder drains until its bound (4 s,
    ``spin_nodes``), then says so as its last ``/diagnostics`` status (WARN, ``drain_cut``)
    in the bag, ``bag info`` reports it, and the bag is closed (rc 0)."""
    env = ros_env()
    rec = _recorder(tmp_path, "cut", env)
    pub = start([sys.executable, "-c", PUBLISHER, "stream", "20"], env)
    try:
        assert wait_for(lambda: _bytes_on_disk(tmp_path / "cut") > 20_000, 20.0), stop(rec)
        stopped = time.monotonic()
        os.killpg(rec.pid, signal.SIGINT)
        rec.wait(timeout=15)
        exit_s = time.monotonic() - stopped
    finally:
        stop(pub)
        out = stop(rec)
    assert rec.returncode == 0, out
    assert 4.0 <= exit_s < 4.0 + 3.0, (exit_s, out[-2000:])
    assert "the drain was cut at its bound after 4." in out, out[-2000:]
    info = bag_info(tmp_path / "cut")
    assert info["drain_cut"], info
    with AnyReader([tmp_path / "cut"]) as reader:
        diag = [reader.deserialize(d, c.msgtype) for c, _, d in reader.messages(
            connections=[c for c in reader.connections if c.topic == "/diagnostics"])]
    last = [st for arr in diag for st in arr.status if st.name.endswith("recorder")][-1]
    assert last.level == 1, last  # WARN
    assert "the drain was cut at its bound" in last.message
    assert {kv.key: kv.value for kv in last.values}["drain_cut"] == "yes"


STATE_MONITOR = r"""
import sys
import rclpy
from rclpy.serialization import deserialize_message
from trajectory_msgs.msg import JointTrajectory
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import SUSPENSION_STATE
rclpy.init()
node = rclpy.create_node("state_monitor")
out = open(sys.argv[1], "w")

def seen(data):
    msg = deserialize_message(data, JointTrajectory)
    out.write(f"{msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec}\n")
    out.flush()

node.create_subscription(JointTrajectory, SUSPENSION_STATE.name, seen,
                         qos_profile(SUSPENSION_STATE), raw=True)
rclpy.spin(node)
"""


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1])  # the synthetic-stream test kills at 3 seeded times
def test_a_recorder_sigkilled_in_a_real_time_graph_run_loses_at_most_a_quarter_second(
        tmp_path: Path, seed: int) -> None:
    """The scenario graph in real time (skyhook, 1 kHz, separate processes): the recorder
    SIGKILLed at a seeded random time; the reference is the latest ``suspension/state`` stamp
    a separate monitor process had received at the kill. The launcher stops the graph naming
    the recorder, and the recovered bag holds the states up to at most 0.25 s before it."""
    from test_process_faults import _graph, _run_args

    with _graph(tmp_path, _run_args(tmp_path, "realtime", "rt")) as graph:
        log = tmp_path / "states.txt"
        monitor = start([sys.executable, "-c", STATE_MONITOR, str(log)], graph.env)
        try:
            assert wait_for(lambda: log.exists() and log.stat().st_size > 20_000, 90.0), (
                graph.stderr())
            nodes = graph.wait_running()
            pid = next(p for p, r in nodes.items() if r == "recorder")
            # first a stall (the 0.3 s that lost 134 of 352 messages unnoticed)
            os.kill(pid, signal.SIGSTOP)
            time.sleep(STALL_S)
            os.kill(pid, signal.SIGCONT)
            time.sleep(random.Random(seed).uniform(0.5, 2.5))
            os.kill(pid, signal.SIGKILL)
            seen_ns = int(log.read_text().split()[-1])
            graph.launcher.wait(30)
        finally:
            stop(monitor)
        graph_err = (graph.tmp / "launch.err").read_text()
        assert graph.launcher.returncode == 1
        assert graph.summary()["failed"] == ["recorder"]
    bag = tmp_path / "rt"
    assert "no metadata.yaml" in damage(bag)
    report = recover_bag(bag)
    out = Path(report.output)
    _readable_by_both(out)
    with AnyReader([out]) as reader:
        conns = [c for c in reader.connections if c.topic == "/suspension/state"]
        stamps = np.array(sorted(t for _, t, _ in reader.messages(connections=conns)))
        states = sum(c.msgcount for c in conns)
    last_ns = int(stamps[-1])
    loss_s = (seen_ns - last_ns) * 1e-9
    # the stall: whatever it lost is counted, live (the recorder's log) and by bag info
    steps = np.diff(np.round(stamps / 1e6).astype(np.int64))
    missing = int(np.sum(steps[steps > 1] - 1))
    print(f"recorder SIGKILL at state {seen_ns * 1e-9:.3f} s: recovered {states} states, "
          f"lost {loss_s:.3f} s; {missing} states missing after a {STALL_S} s SIGSTOP")
    assert states > 1000
    assert loss_s <= MAX_LOSS_S
    assert bag_info(out)["lost_states"] == missing
    if missing:
        logged = [int(m) for m in re.findall(r"\((\d+) so far\)", graph_err)]
        assert logged, graph_err[-3000:]
        assert 0 < logged[-1] <= missing, (logged, missing)  # the log line is throttled


def _mount_tmpfs(path: Path, size: str) -> str:
    """Mount a tmpfs of ``size`` at ``path``; '' on success, else why it cannot be done."""
    import shutil
    import subprocess

    if os.geteuid() != 0 or shutil.which("mount") is None:
        return "needs root and mount(8) to make a small filesystem"
    path.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                          capture_output=True, text=True, check=False)
    return "" if done.returncode == 0 else f"mount -t tmpfs failed: {done.stderr.strip()}"


def test_a_full_disk_stops_recording_cleanly_with_error_and_status_1(tmp_path: Path) -> None:
    """Issue 12: on a full disk the recorder died with an OSError traceback. Now it stops
    writing, reports ERROR (its log; /diagnostics), ends with status 1 (the launcher then
    stops the graph, actuation first), and what reached the disk is recoverable."""
    import subprocess

    small = tmp_path / "small"
    why = _mount_tmpfs(small, "192k")
    if why:
        pytest.skip(why)
    env = ros_env()
    try:
        pub = start([sys.executable, "-c", PUBLISHER, "good", "20"], env)
        rec = _recorder(small, "full", env)
        try:
            assert wait_for(lambda: rec.poll() is not None, 30.0), "the recorder did not stop"
        finally:
            rec_out = stop(rec)
            stop(pub)
        assert rec.returncode == 1, rec_out[-3000:]
        assert "Traceback" not in rec_out, rec_out[-3000:]
        assert "No space left on device" in rec_out, rec_out[-3000:]
        assert "recording stopped (recover what is on disk: mreseat bag recover" in rec_out
        bag = small / "full"
        assert "no metadata.yaml" in damage(bag)
        report = recover_bag(bag, tmp_path / "recovered")  # out of the full filesystem
        assert report.message_count > 0, report
        assert set(TOPICS) <= set(report.topics)
    finally:
        subprocess.run(["umount", "-l", str(small)], check=False)


def test_a_bag_that_recorded_nothing_is_removed(tmp_path: Path) -> None:
    """A run that fails before anything is published leaves no empty bag folder behind."""
    env = ros_env()
    rec = _recorder(tmp_path, "empty", env, "-p", "diagnostics_period_s:=0.0")
    time.sleep(3.0)
    out = stop(rec)
    assert rec.returncode == 0, out[-3000:]
    assert not (tmp_path / "empty").exists(), out[-3000:]
    assert "no message was recorded: removed" in out


GAPPY = r"""
import time
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

rclpy.init()
node = rclpy.create_node("gappy")
state = node.create_publisher(JointTrajectory, "/suspension/state",
                              QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
# the coil driver's writer, idle: the recorder reads states once it is matched
driver = node.create_publisher(Float64, "/coil/current", QoSProfile(depth=100))
while state.get_subscription_count() == 0:
    rclpy.spin_once(node, timeout_sec=0.05)
time.sleep(0.5)
for k in [k for k in range(300) if not 100 <= k < 150]:  # 50 states never sent
    s = JointTrajectory()
    s.header.stamp.sec, s.header.stamp.nanosec = divmod(k * 1_000_000, 1_000_000_000)
    s.joint_names = ["floor", "seat", "connector", "head"]
    s.points = [JointTrajectoryPoint(positions=[0.0] * 4, velocities=[0.0] * 4,
                                     accelerations=[0.0] * 4, effort=[0.0] * 4)]
    state.publish(s)
    time.sleep(0.001)
time.sleep(1.0)
print("sent", flush=True)
rclpy.shutdown()
"""


def test_lost_states_are_counted_and_reported(tmp_path: Path) -> None:
    """Issue 12: losses were silent. States missing from the stream (50 of 300, a gap in
    the step stamps) are counted live (``lost_states``, WARN, a log line naming the topic)
    and by ``bag info`` (``lost_states``) from the bag."""
    env = ros_env()
    rec = _recorder(tmp_path, "gappy", env, "-p", "diagnostics_period_s:=0.2")
    pub = start([sys.executable, "-c", GAPPY], env)
    try:
        assert wait_for(lambda: pub.poll() is not None, 40.0)
    finally:
        pub_out = stop(pub)
        rec_out = stop(rec)
    assert "sent" in pub_out, pub_out
    assert "50 message(s) lost on '/suspension/state' before the state stamped 0.150 s" in (
        rec_out), rec_out[-3000:]
    bag = tmp_path / "gappy"
    assert bag_info(bag)["lost_states"] == 50
    diagnostics = [m for _, _, m in iter_messages(bag, "/diagnostics")]
    last = next(s for m in reversed(diagnostics) for s in m.status if s.name == "/recorder")
    values = {v.key: v.value for v in last.values}
    assert (values["lost_states"], values["state_gaps"]) == ("50", "1"), values
    assert last.level in (1, b"\x01"), last  # WARN
