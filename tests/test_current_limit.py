"""The coil driver's declared current limit over DDS (issue 11): real processes.

A 0..1.8 A amplifier (the stand-in driver, ``--max-current-a 1.8``, written only from the
docs) declares its limit, latched, on its own topic, remapped through ``hil.launch.yaml``;
the skyhook controller wants 2 A. Checked against an independent reference: Eq. 5-18's
switching condition evaluated here on the recorded states (on: 2 A wanted, 1.8 A expected),
the controller's ``clamped_commands`` against the count of those, the plant's summary. A
driver that declares nothing makes the plant WARN naming the topic; the latched declaration
reaches a recorder that subscribes seconds after it was published.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rclpy")

from _ros_harness import ROOT, launch, ros_env, start, stop, wait_for

from mreseat.bags import bag_info, read_recording
from mreseat.bags.reader import iter_messages

pytestmark = [pytest.mark.ros, pytest.mark.slow]

STANDIN = str(ROOT / "tests" / "standin_coil_driver.py")
LIMIT_A = 1.8
SKYHOOK_ON_A = 2.0  # Eq. 5-18's I_on, what the controller wants
N = 2000  # 2 s at 1 kHz: the controller publishes /diagnostics mid-run (1 s period)


def _hil_run(tmp_path: Path, prefix: str, driver_args: list[str]) -> dict[str, Any]:
    """The stand-in on ``/<prefix>/...`` and hil.launch.yaml in lock-step with skyhook."""
    env = ros_env()
    cmd, cur, lim = f"/{prefix}/setpoint_a", f"/{prefix}/current_a", f"/{prefix}/current_limit"
    driver = start([sys.executable, STANDIN, "--command-topic", cmd, "--current-topic", cur,
                    *driver_args], env)
    try:
        result, err = launch("hil.launch.yaml", {
            "driver_command_topic": cmd, "driver_current_topic": cur,
            "driver_current_limit_topic": lim, "time_mode": "lockstep",
            "controller": "skyhook", "duration_s": N / 1000.0, "bag_dir": tmp_path,
            "bag_name": "hil", "summary_path": tmp_path / "s.json",
        }, env)
    finally:
        driver_out = stop(driver)
    assert result["returncode"] == 0, err[-3000:] + driver_out[-2000:]
    return {"summary": json.loads((tmp_path / "s.json").read_text()), "bag": tmp_path / "hil",
            "cmd": cmd, "cur": cur, "lim": lim, "err": err}


def _statuses(bag: Path, node: str) -> list[tuple[int, str, dict[str, str]]]:
    """``(level, message, values)`` of every ``/diagnostics`` status of ``node`` in the bag."""
    out = []
    for _, _, msg in iter_messages(bag, "/diagnostics"):
        for status in msg.status:
            if status.name.endswith(f"/{node}"):
                out.append((int(status.level), status.message,
                            {kv.key: kv.value for kv in status.values}))
    return out


@pytest.mark.lockstep
def test_a_1_8_a_driver_is_never_commanded_more_and_everyone_knows_its_limit(
        tmp_path: Path) -> None:
    run = _hil_run(tmp_path, "amp18", ["--max-current-a", str(LIMIT_A),
                                       "--limit-topic", "/amp18/current_limit"])
    summary, bag = run["summary"], run["bag"]
    assert summary["steps"] == N, summary
    rec = read_recording(bag, command_topic=run["cmd"], current_topic=run["cur"])
    commands = rec.command_current_a
    # no command above the declared limit, before, during or after the run
    assert commands.max() == LIMIT_A, commands.max()
    # the reference: Eq. 5-18 on the recorded states; on = 2 A wanted = 1.8 A commanded
    vs, v0 = rec.seat_velocity_m_per_s, rec.floor_velocity_m_per_s
    on = vs * (vs - v0) >= 0.0
    assert 100 < on.sum() < N - 100  # the rule switches: a real test of the clamp
    np.testing.assert_array_equal(commands[:N], np.where(on, min(SKYHOOK_ON_A, LIMIT_A), 0.0))
    assert np.all(commands[N:] == 0.0)  # the fail-safe's 0 A
    # the stand-in rejected nothing: every command was within its range, so it followed
    # each one (lag of 5 ms, from 0 A): its answers never exceed the limit
    assert rec.measured_current_a.max() <= LIMIT_A
    # the controller counted each limited command: at every /diagnostics it published,
    # clamped_commands = the on-states among the commands it had sent by then
    controller = _statuses(bag, "controller")
    mid_run = [v for _, _, v in controller if 0 < int(v["commands"]) <= N]
    assert mid_run, controller
    for values in mid_run:
        sent = int(values["commands"])
        assert int(values["clamped_commands"]) == int(on[:sent].sum()), values
        assert float(values["current_limit_a"]) == LIMIT_A
        assert float(values["driver_current_limit_a"]) == LIMIT_A
    # the plant knows the limit and the driver kept to it: OK
    assert summary["driver_current_limit_a"] == LIMIT_A, summary
    assert summary["current_limit_topic"] == run["lim"]
    assert summary["over_limit_currents"] == 0
    assert summary["max_measured_current_a"] <= LIMIT_A
    assert (summary["level"], summary["status"]) == ("ok", ""), summary
    # the recorder has the latched declaration (published before the recorder subscribed)
    limits = [msg.data for _, _, msg in iter_messages(bag, run["lim"])]
    assert limits == [LIMIT_A]


@pytest.mark.lockstep
def test_a_driver_that_declares_nothing_is_warn_naming_the_topic(tmp_path: Path) -> None:
    run = _hil_run(tmp_path, "oldamp", [])  # the stand-in without --limit-topic
    summary = run["summary"]
    assert summary["steps"] == N, summary
    assert summary["driver_current_limit_a"] is None  # null in the JSON
    assert summary["current_limit_a"] == 2.0  # the model coil's, assumed
    assert summary["level"] == "warn", summary
    assert summary["status"] == ("no current limit declared on /oldamp/current_limit; "
                                 "assuming 2 A"), summary
    # the plant's /diagnostics say it too, once the run has started
    plant = _statuses(run["bag"], "plant")
    assert any(level == 1 and "no current limit declared on /oldamp/current_limit" in message
               for level, message, _ in plant), plant
    # the controller commands within its own max_current_a (2 A): nothing declared
    rec = read_recording(run["bag"], command_topic=run["cmd"], current_topic=run["cur"])
    assert rec.command_current_a.max() == SKYHOOK_ON_A
    controller = [v for _, _, v in _statuses(run["bag"], "controller")]
    assert controller
    assert all(math.isnan(float(v["driver_current_limit_a"])) for v in controller), controller
    assert all(float(v["current_limit_a"]) == 2.0 for v in controller), controller


def _wait_for_line(proc: subprocess.Popen[str], text: str, timeout_s: float) -> str:
    """Read ``proc``'s output until a line containing ``text``; return what was read."""
    lines: list[str] = []
    found = threading.Event()

    def read() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.append(line)
            if text in line:
                found.set()
                return

    threading.Thread(target=read, daemon=True).start()
    assert found.wait(timeout_s), "".join(lines)[-3000:]
    return "".join(lines)


def test_a_recorder_started_late_records_the_latched_declaration(tmp_path: Path) -> None:
    """The simulated driver declares 1.5 A at its start; a recorder subscribing 2 s later
    still gets it (transient local, depth 1)."""
    env = ros_env()
    driver = start([sys.executable, "-m", "mreseat.nodes.coil_driver_node", "--ros-args",
                    "-p", "max_current_a:=1.5", "-r", "coil/current_limit:=/late/limit"], env)
    recorder = None
    try:
        # the constructor publishes the declaration, then logs this line
        _wait_for_line(driver, "declared on '/late/limit'", 60.0)
        declared_s = time.monotonic()
        time.sleep(2.0)
        recorder = start([sys.executable, "-m", "mreseat.nodes.recorder_node", "--ros-args",
                          "-p", f"output_dir:={tmp_path}", "-p", "bag_name:=late",
                          "-p", "topics:=['coil/current_limit']",
                          "-r", "coil/current_limit:=/late/limit"], env)
        assert wait_for(lambda: (tmp_path / "late").is_dir(), 60.0)
        assert time.monotonic() - declared_s >= 2.0
        time.sleep(3.0)  # discovery and the historical sample
        recorder_out = stop(recorder)
        recorder = None
    finally:
        if recorder is not None:
            stop(recorder)
        stop(driver)
    info = bag_info(tmp_path / "late")
    assert info["topics"]["/late/limit"]["count"] == 1, (info, recorder_out[-2000:])
    assert [msg.data for _, _, msg in iter_messages(tmp_path / "late", "/late/limit")] == [1.5]


LYING_DRIVER = """
import signal, sys
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64
cmd, cur, lim, declared, measured = sys.argv[1:4] + [float(a) for a in sys.argv[4:6]]
rclpy.init()
node = rclpy.create_node("lying_driver")
pub = node.create_publisher(Float64, cur, QoSProfile(depth=100))
latched = node.create_publisher(Float64, lim, QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL))
latched.publish(Float64(data=declared))
node.create_subscription(Float64, cmd, lambda m: pub.publish(Float64(data=measured)),
                         QoSProfile(depth=100))
signal.signal(signal.SIGTERM, lambda *a: sys.exit(0))
try:
    rclpy.spin(node)
except (KeyboardInterrupt, SystemExit):
    pass
"""


def test_a_driver_measuring_above_its_own_declaration_is_error_and_counted(
        tmp_path: Path) -> None:
    """A driver that declares 1.0 A and answers every setpoint with a measured 1.5 A: the
    plant counts every answer above the limit and ends the run ERROR naming the driver."""
    env = ros_env()
    cmd, cur, lim = "/liar/setpoint_a", "/liar/current_a", "/liar/current_limit"
    driver = start([sys.executable, "-c", LYING_DRIVER, cmd, cur, lim, "1.0", "1.5"], env)
    try:
        result, err = launch("hil.launch.yaml", {
            "driver_command_topic": cmd, "driver_current_topic": cur,
            "driver_current_limit_topic": lim, "time_mode": "lockstep",
            "controller": "skyhook", "duration_s": 0.5, "record": "false",
            "summary_path": tmp_path / "s.json",
        }, env)
    finally:
        driver_out = stop(driver)
    assert result["returncode"] == 0, err[-3000:] + driver_out[-2000:]  # reported, not fatal
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["steps"] == 500, summary
    assert summary["driver_current_limit_a"] == 1.0
    # every reply of the run was 1.5 A: the 499 that started a step, and the one to the
    # last state (counted once the run had ended too)
    assert summary["over_limit_currents"] == summary["replies"] == 500, summary
    assert summary["max_measured_current_a"] == 1.5
    assert summary["level"] == "error", summary
    assert summary["status"] == (
        "coil_driver above its declared current limit 1 A: 500 measured current(s) on "
        f"{cur} above it (max 1.5 A)"), summary
    # reported at once (a log line), not only at the end
    assert f"coil_driver above its declared current limit 1 A: 1 measured current(s) on {cur}" \
        in err, err[-3000:]


# The simulated driver's declaration of 2 A (and a healthy run staying OK) is checked on the
# recorded skyhook run of tests/test_ros_graph.py::test_lockstep_graph_reproduces_offline.


def test_realtime_a_1_8_a_driver_is_never_commanded_more(tmp_path: Path) -> None:
    """The same amplifier in real time (its own 1 kHz timer and watchdog): no command above
    1.8 A, the plant's summary says 1.8 and counts no current above it. (Timing quality
    under load is not judged here: the level may be WARN or ERROR on a loaded VM.)"""
    env = ros_env()
    cmd, cur, lim = "/rt18/setpoint_a", "/rt18/current_a", "/rt18/current_limit"
    driver = start([sys.executable, STANDIN, "--command-topic", cmd, "--current-topic", cur,
                    "--time-mode", "realtime", "--max-current-a", str(LIMIT_A),
                    "--limit-topic", lim], env)
    try:
        result, err = launch("hil.launch.yaml", {
            "driver_command_topic": cmd, "driver_current_topic": cur,
            "driver_current_limit_topic": lim, "controller": "skyhook", "duration_s": 1.0,
            "prewarm_levels": "true", "bag_dir": tmp_path, "bag_name": "rt",
            "summary_path": tmp_path / "s.json",
        }, env)
    finally:
        driver_out = stop(driver)
    assert result["returncode"] == 0, err[-3000:] + driver_out[-2000:]
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["time_mode"] == "realtime"
    assert summary["driver_current_limit_a"] == LIMIT_A, summary
    assert summary["over_limit_currents"] == 0, summary
    assert summary["max_measured_current_a"] <= LIMIT_A
    rec = read_recording(tmp_path / "rt", command_topic=cmd, current_topic=cur)
    assert rec.command_current_a.size > 500
    assert rec.command_current_a.max() == LIMIT_A  # skyhook switched on, limited
    assert rec.measured_current_a.max() <= LIMIT_A
    assert [msg.data for _, _, msg in iter_messages(tmp_path / "rt", lim)] == [LIMIT_A]
