"""Bag reading, resampling and the recording decoder (mreseat.bags) on bags written by other tools.

Bags are written here with ``rosbags`` (sqlite3 and MCAP storage) and with ``mcap_ros2``'s
writer (bare .mcap), i.e. not by mreseat, and read back through ``read_series``. Resampling
is checked against ``numpy.interp`` as an independent linear interpolator.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from mreseat.bags import (
    ReplayConfig,
    bag_info,
    load_floor_acceleration,
    read_recording,
    read_series,
    resample,
)
from mreseat_core.errors import BagError, ParameterError
from mreseat_msgs_py.topics import COIL_CURRENT_CMD, STATE_JOINTS, SUSPENSION_STATE

TS = get_typestore(Stores.ROS2_JAZZY)
FS_HZ = 200.0
N = 400


def _signal() -> np.ndarray:
    t = np.arange(N) / FS_HZ
    return 0.7 * np.sin(2 * np.pi * 5.4 * t) + 0.1 * np.cos(2 * np.pi * 17.0 * t)


def _stamp(ns: int):
    Time = TS.types["builtin_interfaces/msg/Time"]
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _header(ns: int, frame: str):
    return TS.types["std_msgs/msg/Header"](stamp=_stamp(ns), frame_id=frame)


def _imu(ns: int, az: float):
    t = TS.types
    v3 = t["geometry_msgs/msg/Vector3"]
    quat = t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
    cov = np.zeros(9)
    return t["sensor_msgs/msg/Imu"](
        header=_header(ns, "floor_imu"),
        orientation=quat,
        orientation_covariance=cov,
        angular_velocity=v3(x=0.0, y=0.0, z=0.0),
        angular_velocity_covariance=cov,
        linear_acceleration=v3(x=0.01, y=-0.02, z=az),
        linear_acceleration_covariance=cov,
    )


def _accel_stamped(ns: int, az: float):
    t = TS.types
    v3 = t["geometry_msgs/msg/Vector3"]
    accel = t["geometry_msgs/msg/Accel"](linear=v3(x=0.0, y=0.0, z=az), angular=v3(x=0, y=0, z=0))
    return t["geometry_msgs/msg/AccelStamped"](header=_header(ns, "floor"), accel=accel)


def _write(path: Path, storage: StoragePlugin, topic: str, msgtype: str, msgs: list) -> Path:
    # Log times deliberately differ from header stamps (a receive delay of 3 ms).
    with Writer(path, version=8, storage_plugin=storage) as writer:
        conn = writer.add_connection(topic, msgtype, typestore=TS)
        for ns, msg in msgs:
            writer.write(conn, ns + 3_000_000, TS.serialize_cdr(msg, msgtype))
    return path


@pytest.fixture
def accel() -> np.ndarray:
    return _signal()


def _stamps_ns(fs_hz: float = FS_HZ) -> list[int]:
    return [round(k * 1e9 / fs_hz) + 5_000_000_000 for k in range(N)]


def test_imu_sqlite3_bag_reads_linear_acceleration_z(tmp_path: Path, accel: np.ndarray) -> None:
    msgs = [(ns, _imu(ns, a)) for ns, a in zip(_stamps_ns(), accel, strict=True)]
    bag = _write(tmp_path / "imu_sqlite", StoragePlugin.SQLITE3, "/rig/floor_imu",
                 "sensor_msgs/msg/Imu", msgs)
    series = read_series(bag, "floor_imu", "linear_acceleration.z")
    np.testing.assert_array_equal(series.values, accel)  # float64 round trip: exact
    assert series.stamp_ns[0] == 5_000_000_000  # header stamp, not the log time
    log = read_series(bag, "/rig/floor_imu", "linear_acceleration.z", time_source="log")
    assert log.stamp_ns[0] == 5_003_000_000
    # at the record's own rate the resampled series is the record, bit for bit
    np.testing.assert_array_equal(resample(series, FS_HZ), accel)


def test_accelstamped_mcap_and_bare_mcap(tmp_path: Path, accel: np.ndarray) -> None:
    msgs = [(ns, _accel_stamped(ns, a)) for ns, a in zip(_stamps_ns(), accel, strict=True)]
    bag = _write(tmp_path / "acc_mcap", StoragePlugin.MCAP, "/floor/accel",
                 "geometry_msgs/msg/AccelStamped", msgs)
    info = bag_info(bag)
    assert info["topics"]["/floor/accel"]["count"] == N
    np.testing.assert_array_equal(read_series(bag, "floor/accel", "accel.linear.z").values, accel)
    # the same .mcap file without metadata.yaml is a bare MCAP file
    (mcap_file,) = bag.glob("*.mcap")
    bare = tmp_path / "bare.mcap"
    shutil.copy(mcap_file, bare)
    np.testing.assert_array_equal(read_series(bare, "floor/accel", "accel.linear.z").values, accel)


def test_float64_written_by_mcap_ros2_writer(tmp_path: Path, accel: np.ndarray) -> None:
    from mcap_ros2.writer import Writer as McapRos2Writer

    path = tmp_path / "float.mcap"
    with path.open("wb") as stream:
        writer = McapRos2Writer(stream)
        schema = writer.register_msgdef("std_msgs/msg/Float64", "float64 data\n")
        for ns, a in zip(_stamps_ns(), accel, strict=True):
            writer.write_message("/floor_accel_g", schema, {"data": a / 9.80665}, log_time=ns,
                                 publish_time=ns)
        writer.finish()
    config = ReplayConfig(str(path), topic="floor_accel_g", field="data", scale=9.80665)
    got = load_floor_acceleration(config, FS_HZ)
    np.testing.assert_allclose(got, accel, rtol=1e-15, atol=1e-15)  # scale round trip only


def test_resample_matches_numpy_interp_and_offset_rate_loop(tmp_path: Path,
                                                            accel: np.ndarray) -> None:
    msgs = [(ns, _accel_stamped(ns, a)) for ns, a in zip(_stamps_ns(), accel, strict=True)]
    bag = _write(tmp_path / "acc", StoragePlugin.MCAP, "/floor/accel",
                 "geometry_msgs/msg/AccelStamped", msgs)
    series = read_series(bag, "floor/accel", "accel.linear.z")
    t_src = np.arange(N) / FS_HZ
    # up-sampling to 1 kHz: linear interpolation, reference numpy.interp
    up = resample(series, 1000.0, duration_s=1.5)
    np.testing.assert_allclose(up, np.interp(np.arange(1500) / 1000.0, t_src, accel),
                               rtol=0, atol=1e-12)
    # start offset 0.25 s and double speed: sample k at source time 0.25 + 2 k / fs
    fast = resample(series, FS_HZ, duration_s=0.5, start_offset_s=0.25, playback_rate=2.0)
    np.testing.assert_array_equal(fast, accel[50:250:2])
    # loop: the record repeats with period N / fs
    looped = resample(series, FS_HZ, duration_s=4.5, loop=True)
    np.testing.assert_array_equal(looped[:N], accel)
    np.testing.assert_array_equal(looped[N:2 * N], accel)
    np.testing.assert_array_equal(looped[2 * N:], accel[:100])
    with pytest.raises(ParameterError, match=r"duration_s=5\.0 needs .* long; shorten it or set"):
        resample(series, FS_HZ, duration_s=5.0)
    with pytest.raises(ParameterError, match=r"playback_rate=0\.0 is out of range"):
        resample(series, FS_HZ, playback_rate=0.0)


def test_bag_errors_name_the_problem(tmp_path: Path, accel: np.ndarray) -> None:
    msgs = [(ns, _imu(ns, a)) for ns, a in zip(_stamps_ns(), accel, strict=True)]
    bag = _write(tmp_path / "imu", StoragePlugin.SQLITE3, "/imu", "sensor_msgs/msg/Imu", msgs)
    with pytest.raises(BagError, match=r"topic 'floor/accel' is not in the bag; it has \['/imu'\]"):
        read_series(bag, "floor/accel", "accel.linear.z")
    with pytest.raises(BagError, match=r"field 'accel.linear.z' does not exist in sensor_msgs"):
        read_series(bag, "imu", "accel.linear.z")
    with pytest.raises(BagError, match=r"does not exist; expected a rosbag2 directory"):
        read_series(tmp_path / "nope", "imu", "data")


def test_bag_cli_info_and_evaluate(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from mreseat.cli import main
    from mreseat_iso2631.evaluation import evaluate

    n = 3000  # 3 s at 1 kHz: enough for the 1 s running rms of MTVV
    t = np.arange(n) / 1000.0
    accel = 0.5 * np.sin(2 * np.pi * 5.4 * t)
    msgs = [(round(k * 1e6), _accel_stamped(round(k * 1e6), a)) for k, a in enumerate(accel)]
    bag = _write(tmp_path / "acc", StoragePlugin.MCAP, "/floor/accel",
                 "geometry_msgs/msg/AccelStamped", msgs)
    assert main(["bag", "info", str(bag), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["topics"]["/floor/accel"] == {"type": "geometry_msgs/msg/AccelStamped",
                                               "count": n}
    assert main(["bag", "evaluate", str(bag), "--topic", "floor/accel", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)["signals"]["floor/accel:accel.linear.z"]
    # reference: the ISO 2631 library on the same samples (the bag round trip is exact)
    assert got == evaluate(accel, 1000.0, "Wk").summary()
    assert main(["bag", "info", str(tmp_path / "missing")]) == 2  # not a bag: the usage code
    assert "does not exist" in capsys.readouterr().err


def _state(ns: int, joints: list[str], pos: list[float], vel: list[float], acc: list[float],
           current_a: float):
    t = TS.types
    duration = t["builtin_interfaces/msg/Duration"](sec=0, nanosec=0)
    point = t["trajectory_msgs/msg/JointTrajectoryPoint"](
        positions=np.asarray(pos), velocities=np.asarray(vel), accelerations=np.asarray(acc),
        effort=np.asarray([0.0, 0.0, current_a, 0.0]), time_from_start=duration)
    return t["trajectory_msgs/msg/JointTrajectory"](header=_header(ns, "world"),
                                                   joint_names=joints, points=[point])


def test_read_recording_decodes_the_topic_contract(tmp_path: Path) -> None:
    """suspension/state + coil topics written by rosbags (not the recorder) read back per step.

    References are the written values: relative velocity = seat - floor velocity, MRE
    deflection = connector - floor position (mreseat_msgs_py.topics.SUSPENSION_STATE).
    """
    n, step_ns = 5, 1_000_000
    rows = [([0.01 * k, 0.02 * k, 0.015 * k, 0.03 * k], [0.1 * k, 0.3 * k, 0.2 * k, 0.4 * k],
             [1.0 + k, 2.0 + k, 1.5 + k, 3.0 + k], 0.1 * k) for k in range(n)]
    path = tmp_path / "run"
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        state = writer.add_connection(SUSPENSION_STATE.name, SUSPENSION_STATE.msg_type,
                                      typestore=TS)
        cmd = writer.add_connection(COIL_CURRENT_CMD.name, COIL_CURRENT_CMD.msg_type,
                                    typestore=TS)
        for k, (pos, vel, acc, current) in enumerate(rows):
            ns = k * step_ns
            msg = _state(ns, list(STATE_JOINTS), pos, vel, acc, current)
            writer.write(state, ns, TS.serialize_cdr(msg, SUSPENSION_STATE.msg_type))
            data = TS.types["std_msgs/msg/Float64"](data=2.0 * current)
            writer.write(cmd, ns, TS.serialize_cdr(data, COIL_CURRENT_CMD.msg_type))
    rec = read_recording(path)
    pos, vel, acc, current = (np.array([r[i] for r in rows]) for i in range(4))
    np.testing.assert_array_equal(rec.stamp_ns, np.arange(n) * step_ns)
    assert rec.fs_hz == pytest.approx(1000.0, rel=1e-12)
    np.testing.assert_array_equal(rec.floor_accel_m_per_s2, acc[:, 0])
    np.testing.assert_array_equal(rec.seat_accel_m_per_s2, acc[:, 1])
    np.testing.assert_array_equal(rec.head_accel_m_per_s2, acc[:, 3])
    np.testing.assert_array_equal(rec.relative_velocity_m_per_s, vel[:, 1] - vel[:, 0])
    np.testing.assert_array_equal(rec.mre_deflection_m, pos[:, 2] - pos[:, 0])
    np.testing.assert_array_equal(rec.coil_current_a, current)
    np.testing.assert_array_equal(rec.command_current_a, 2.0 * current)
    assert rec.measured_current_a.size == 0  # no coil/current topic in this bag: empty

    bad = tmp_path / "bad"
    with Writer(bad, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        state = writer.add_connection(SUSPENSION_STATE.name, SUSPENSION_STATE.msg_type,
                                      typestore=TS)
        msg = _state(0, ["floor", "seat", "mre", "head"], *rows[1][:3], 0.0)
        writer.write(state, 0, TS.serialize_cdr(msg, SUSPENSION_STATE.msg_type))
    with pytest.raises(BagError, match=r"'suspension/state' message has joints \['floor', "
                                       r"'seat', 'mre', 'head'\]; expected \['floor', 'seat', "
                                       r"'connector', 'head'\]"):
        read_recording(bad)


def test_bag_info_counts_the_states_missing_from_the_step_stamps(tmp_path: Path) -> None:
    """Issue 12: 110 ms of states missing from a real-time bag went unnoticed. ``bag info``
    counts them from the gaps in the step stamps (here steps 40..149 and 300 left out)."""
    from mreseat.bags import bag_info

    kept = [k for k in range(400) if not (40 <= k < 150 or k == 300)]
    path = tmp_path / "gappy"
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        state = writer.add_connection(SUSPENSION_STATE.name, SUSPENSION_STATE.msg_type,
                                      typestore=TS)
        for k in kept:
            ns = k * 1_000_000
            msg = _state(ns, list(STATE_JOINTS), [0.0] * 4, [0.0] * 4, [0.0] * 4, 0.0)
            writer.write(state, ns, TS.serialize_cdr(msg, SUSPENSION_STATE.msg_type))
    info = bag_info(path)
    assert info["topics"][SUSPENSION_STATE.name]["count"] == 400 - 111
    assert info["lost_states"] == 111
