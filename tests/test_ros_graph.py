"""End-to-end tests of the node graph over DDS (our launcher, separate processes).

Reference: the offline :func:`mreseat_plant.simulation.run.simulate` with the step engine,
i.e. the same library loop without ROS. The graph must reproduce it within 1e-9 (the
residual is last-bit rounding of the 14x16 matrix-vector product, ~1e-13 m/s^2), record a
complete bag, replay it exactly, and close the loop with a stand-in "real" coil driver.

Every test runs in its own random ROS_DOMAIN_ID with discovery limited to this host, and
every process it starts is stopped (process groups, bounded timeouts).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rclpy")

from _ros_harness import (
    ROOT,
    launch,
    random_domain_id,
    ros_env,
    start,
    state_stream_ends_with_the_marker,
    stop,
)

from mreseat.bags import (
    ReplayConfig,
    bag_info,
    iter_messages,
    load_floor,
    read_recording,
    read_series,
)
from mreseat_control.registry import controller_names, make_controller
from mreseat_plant.excitation.profiles import make_excitation
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.run import simulate

pytestmark = [pytest.mark.ros, pytest.mark.slow]

DURATION_S = 2.0
FS_HZ = 1000.0
N = round(DURATION_S * FS_HZ)
TOL = {"rtol": 1e-9, "atol": 1e-9}  # issue 5: identical to offline within 1e-9


def _offline(controller: str, excitation: Any) -> Any:
    return simulate(excitation, make_controller(controller), SimulationConfig(), engine="step")


def _assert_fail_safe_tail(commands: Any, n_steps: int) -> None:
    """After the last step's command only 0 A (issue 11): the controller's answer to the
    plant's end-of-run marker and its fail-safe 0 A on its stop: none in a bag whose
    recorder stopped first, 1 + FAIL_SAFE_COMMANDS when it is stopped last."""
    from mreseat.nodes.controller_node import FAIL_SAFE_COMMANDS

    tail = commands[n_steps:]
    assert tail.size <= 1 + FAIL_SAFE_COMMANDS, tail
    assert np.all(tail == 0.0), tail


def _assert_matches_offline(rec: Any, res: Any) -> None:
    assert rec.time_s.size == res.n_samples
    np.testing.assert_array_equal(rec.floor_accel_m_per_s2, res.floor_accel_m_per_s2)
    np.testing.assert_allclose(rec.head_accel_m_per_s2, res.head_accel_m_per_s2, **TOL)
    np.testing.assert_allclose(rec.seat_accel_m_per_s2, res.accel("seat"), **TOL)
    np.testing.assert_allclose(rec.relative_velocity_m_per_s, res.relative_velocity_m_per_s,
                               **TOL)
    np.testing.assert_allclose(rec.mre_deflection_m, res.mre_deflection_m, **TOL)
    np.testing.assert_allclose(rec.command_current_a[:res.n_samples], res.command_current_a,
                               **TOL)
    _assert_fail_safe_tail(rec.command_current_a, res.n_samples)
    np.testing.assert_allclose(rec.coil_current_a, res.coil_current_a, **TOL)


@pytest.fixture(scope="module")
def skyhook_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The scenario graph with skyhook, one process per node, recorded."""
    out = tmp_path_factory.mktemp("skyhook")
    summary_path = out / "summary.json"
    result, err = launch("scenario.launch.yaml", {
        "controller": "skyhook", "profile": "bell412-noise", "duration_s": DURATION_S,
        "bag_dir": out, "bag_name": "run", "summary_path": summary_path,
    }, ros_env())
    assert result["returncode"] == 0, err[-3000:]
    import json

    return {"bag": out / "run", "summary": json.loads(summary_path.read_text()), "err": err}


@pytest.mark.lockstep
@pytest.mark.parametrize("controller", ["skyhook", "psofnn", "passive"])
def test_lockstep_graph_reproduces_offline(controller: str, skyhook_run: dict[str, Any],
                                           tmp_path: Path) -> None:
    if controller not in controller_names():
        pytest.skip(f"controller {controller!r} is not registered yet")
    if controller == "skyhook":
        bag, summary = skyhook_run["bag"], skyhook_run["summary"]
    else:
        result, err = launch("scenario.launch.yaml", {
            "controller": controller, "profile": "bell412-noise", "duration_s": DURATION_S,
            "bag_dir": tmp_path, "bag_name": "run", "summary_path": tmp_path / "s.json",
        }, ros_env())
        assert result["returncode"] == 0, err[-3000:]
        import json

        bag, summary = tmp_path / "run", json.loads((tmp_path / "s.json").read_text())
    assert summary["steps"] == N, summary
    assert summary["late_commands"] == 0, summary
    assert summary["bad_messages"] == 0, summary
    counts = {t: v["count"] for t, v in bag_info(bag)["topics"].items()}
    # the recorder lost nothing: one state, command and measured current per step, and the
    # plant's end-of-run marker last on the state stream
    assert counts["/suspension/state"] == N + 1, (counts, summary)
    assert state_stream_ends_with_the_marker(bag)
    # ... plus the controller's 0 A on the marker and its fail-safe 0 A (checked below)
    assert N <= counts["/coil/current_cmd"] <= N + 4, (counts, summary)
    # ... plus the coil driver's answers to those and its own ramp to 0 A (ideal coil: one
    # sample), as many as it sent before its own stop
    assert N <= counts["/coil/current"] <= N + 5, (counts, summary)
    # the simulated driver declares the model's 2 A (latched), a healthy run stays OK
    assert summary["driver_current_limit_a"] == 2.0, summary
    assert summary["current_limit_topic"] == "/coil/current_limit"
    assert (summary["level"], summary["status"]) == ("ok", ""), summary
    assert [m.data for _, _, m in iter_messages(bag, "/coil/current_limit")] == [2.0]
    # the accelerometers are on by default, one message per step: no topic recorded empty
    for name in ("/floor/accel", "/seat/accel", "/head/accel"):
        assert counts[name] == N, (name, counts)
    assert all(counts.values()), counts
    excitation = make_excitation("bell412-noise", DURATION_S, FS_HZ, 0)
    rec = read_recording(bag)
    _assert_matches_offline(rec, _offline(controller, excitation))
    # ... and they carry the state's accelerations, bit for bit
    for name, want in (("floor/accel", rec.floor_accel_m_per_s2),
                       ("seat/accel", rec.seat_accel_m_per_s2),
                       ("head/accel", rec.head_accel_m_per_s2)):
        np.testing.assert_array_equal(read_series(bag, name, "accel.linear.z").values, want)
    assert np.all(rec.measured_current_a[N:] == 0.0)  # the coil ends on 0 A


@pytest.mark.lockstep
def test_lockstep_graph_runs_the_shock_guard_through_the_bump(tmp_path: Path) -> None:
    """The controller node runs ``shock-guard`` (registry name, prewarmed: clipped-optimal's
    gains for every rotor speed) as offline does on Eq. 5-52's bump, and its 0 A window is
    in the bag: from the onset (0.6 s) to the end (0.8 s) + the 0.12 s hold."""
    from mreseat_control.shock_guard import DEFAULT_HOLD_S

    result, err = launch("scenario.launch.yaml", {
        "controller": "shock-guard", "profile": "bump", "duration_s": DURATION_S,
        "bag_dir": tmp_path, "bag_name": "run", "summary_path": tmp_path / "s.json",
    }, ros_env())
    assert result["returncode"] == 0, err[-3000:]
    rec = read_recording(tmp_path / "run")
    offline = simulate(make_excitation("bump", DURATION_S, FS_HZ, 0),
                       make_controller("shock-guard"), SimulationConfig(), engine="step")
    _assert_matches_offline(rec, offline)
    onset, release = 600, round((0.8 + DEFAULT_HOLD_S) * FS_HZ)
    assert np.all(rec.command_current_a[onset:release] == 0.0)
    assert np.any(rec.command_current_a[release:N] > 0.0)  # clipped-optimal again after it


@pytest.mark.lockstep
def test_the_plotjuggler_layout_plots_diagnostics_the_bag_holds(
        skyhook_run: dict[str, Any]) -> None:
    """Every /diagnostics series of layouts/mreseat.plotjuggler.xml is one PlotJuggler
    builds from the recorded bag (its ROS parser names a value
    ``/diagnostics/<hardware_id>/<status name>/<key>``) and holds a number."""
    import xml.etree.ElementTree as ET

    series: dict[str, list[str]] = {}
    for _, _, msg in iter_messages(skyhook_run["bag"], "/diagnostics"):
        for status in msg.status:
            for kv in status.values:
                name = f"/diagnostics/{status.hardware_id}/{status.name}/{kv.key}"
                series.setdefault(name, []).append(kv.value)
    layout = ET.parse(ROOT / "layouts" / "mreseat.plotjuggler.xml").getroot()
    curves = [c.get("name", "") for c in layout.iter("curve")
              if c.get("name", "").startswith("/diagnostics/")]
    assert curves
    for curve in curves:
        assert curve in series, (curve, sorted(series))
        assert all(math.isfinite(float(v)) for v in series[curve]), curve


@pytest.mark.lockstep
def test_recorded_bag_replays_floor_exactly(skyhook_run: dict[str, Any], tmp_path: Path) -> None:
    original = skyhook_run["bag"]
    result, err = launch("replay.launch.yaml", {
        "bag_path": original, "controller": "skyhook", "bag_dir": tmp_path, "bag_name": "replay",
    }, ros_env(), single_process=True)
    assert result["returncode"] == 0, err[-3000:]
    replay = tmp_path / "replay"
    for field in ("positions", "velocities", "accelerations"):
        a = read_series(original, "floor/trajectory", field)
        b = read_series(replay, "floor/trajectory", field)
        np.testing.assert_array_equal(b.stamp_ns, a.stamp_ns)
        np.testing.assert_array_equal(b.values, a.values)  # exactly the same floor input
    first, second = read_recording(original), read_recording(replay)
    np.testing.assert_allclose(second.head_accel_m_per_s2, first.head_accel_m_per_s2, **TOL)
    n = first.time_s.size
    np.testing.assert_array_equal(second.command_current_a[:n], first.command_current_a[:n])
    _assert_fail_safe_tail(second.command_current_a, n)


@pytest.mark.lockstep
def test_replay_of_a_foreign_sqlite3_imu_bag(tmp_path: Path) -> None:
    """A floor IMU bag written by rosbags (sqlite3 storage, sensor_msgs/Imu, 500 Hz)."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    t = ts.types
    fs_src, n_src = 500.0, 600
    accel = 1.2 * np.sin(2 * np.pi * 5.4 * np.arange(n_src) / fs_src)
    bag = tmp_path / "imu_bag"
    with Writer(bag, version=8, storage_plugin=StoragePlugin.SQLITE3) as writer:
        conn = writer.add_connection("/floor_imu/data", "sensor_msgs/msg/Imu", typestore=ts)
        v3, cov = t["geometry_msgs/msg/Vector3"], np.zeros(9)
        for k, a in enumerate(accel):
            ns = 1_000_000_000 + k * 2_000_000
            msg = t["sensor_msgs/msg/Imu"](
                header=t["std_msgs/msg/Header"](
                    stamp=t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9),
                    frame_id="floor_imu"),
                orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                orientation_covariance=cov, angular_velocity=v3(x=0.0, y=0.0, z=0.0),
                angular_velocity_covariance=cov, linear_acceleration=v3(x=0.0, y=0.0, z=a),
                linear_acceleration_covariance=cov)
            writer.write(conn, ns, ts.serialize_cdr(msg, "sensor_msgs/msg/Imu"))
    result, err = launch("replay.launch.yaml", {
        "bag_path": bag, "bag_topic": "floor_imu/data", "bag_field": "linear_acceleration.z",
        "controller": "skyhook", "bag_dir": tmp_path, "bag_name": "out",
    }, ros_env(), single_process=True)
    assert result["returncode"] == 0, err[-3000:]
    expected = load_floor(ReplayConfig(str(bag), topic="floor_imu/data",
                                       field="linear_acceleration.z"), FS_HZ)
    rec = read_recording(tmp_path / "out")
    assert rec.time_s.size == expected.n_samples == 1199  # (600 - 1) / 500 Hz at 1 kHz, + 1
    np.testing.assert_array_equal(rec.floor_accel_m_per_s2, expected.accel_m_per_s2)
    _assert_matches_offline(rec, _offline("skyhook", expected))


@pytest.mark.lockstep
def test_standin_real_coil_driver_closes_the_loop(tmp_path: Path) -> None:
    """hil.launch.yaml without the simulated driver; a separate script is the driver."""
    env = ros_env()
    cmd_topic, cur_topic, tau_s = "/standin/setpoint_a", "/standin/current_a", 0.005
    driver = start([sys.executable, str(ROOT / "tests" / "standin_coil_driver.py"),
                    "--command-topic", cmd_topic, "--current-topic", cur_topic,
                    "--tau-s", str(tau_s)], env)
    try:
        result, err = launch("hil.launch.yaml", {
            "driver_command_topic": cmd_topic, "driver_current_topic": cur_topic,
            "time_mode": "lockstep", "controller": "skyhook", "duration_s": 1.0,
            "bag_dir": tmp_path, "bag_name": "hil", "summary_path": tmp_path / "s.json",
        }, env)
    finally:
        driver_out = stop(driver)
    assert result["returncode"] == 0, err[-3000:] + driver_out[-2000:]
    import json

    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["steps"] == 1000
    assert summary["late_commands"] == 0
    rec = read_recording(tmp_path / "hil", command_topic=cmd_topic, current_topic=cur_topic)
    _assert_fail_safe_tail(rec.command_current_a, 1000)
    assert rec.measured_current_a.size == rec.command_current_a.size  # one answer each
    # the current the plant applied at step k+1 is the driver's answer to command k
    np.testing.assert_array_equal(rec.coil_current_a[1:], rec.measured_current_a[:999])
    # independent model of the stand-in: first-order lag of tau, sampled at 1 ms
    decay = math.exp(-1e-3 / tau_s)
    model = np.empty(rec.command_current_a.size)  # the fail-safe's 0 A too
    current = 0.0
    for k, command in enumerate(rec.command_current_a):
        target = min(max(command, 0.0), 2.0)
        current = target + (current - target) * decay
        model[k] = current
    np.testing.assert_allclose(rec.measured_current_a, model, rtol=0, atol=1e-12)
    assert rec.measured_current_a.min() >= 0.0
    assert rec.measured_current_a.max() <= 2.0
    assert rec.command_current_a.max() == 2.0  # skyhook switched on: the loop is closed


def test_realtime_mode_keeps_simulated_time_on_the_wall_clock(tmp_path: Path) -> None:
    """1 s at 1 kHz in real time: every step is taken, counters and latencies are reported.

    Timing quality (p99 latency, deadline misses) depends on the machine's load and is the
    subject of bench/bench_graph.py, not of this test.
    """
    import json

    result, err = launch("scenario.launch.yaml", {
        "controller": "skyhook", "duration_s": 1.0, "time_mode": "realtime", "record": "false",
        "summary_path": tmp_path / "s.json",
    }, ros_env(), single_process=True)
    assert result["returncode"] == 0, err[-3000:]
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["time_mode"] == "realtime"
    assert summary["steps"] == 1000
    # simulated time tracks wall time: 1 s of steps took about 1 s (catch-up, no drift)
    assert summary["wall_s"] == pytest.approx(1.0, abs=0.1)
    assert summary["replies"] > 0
    assert 0.0 < summary["latency_p50_s"] <= summary["latency_p99_s"] <= summary["latency_max_s"]
    assert summary["late_commands"] == 0  # a lock-step-only counter


@pytest.mark.lockstep
def test_run_default_graph_returns_the_recorded_bag(tmp_path: Path) -> None:
    """The entry point of ``mreseat demo``: run, return the bag, read it back."""
    from mreseat.launcher.demo import read_demo_bag, run_default_graph

    bag = run_default_graph(tmp_path, controller="passive", duration_s=0.5, bag_name="demo",
                            domain_id=random_domain_id())  # this worker's range
    assert bag == tmp_path / "demo"
    rec = read_demo_bag(bag)
    assert rec.time_s.size == 500
    assert rec.fs_hz == pytest.approx(1000.0, rel=1e-12)
    expected = make_excitation("bell412-noise", 0.5, FS_HZ, 0)
    np.testing.assert_array_equal(rec.floor_accel_m_per_s2, expected.accel_m_per_s2)


def _group_gone(pgid: int) -> bool:
    import os

    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return True
    return False
