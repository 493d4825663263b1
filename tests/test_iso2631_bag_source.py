"""`mreseat iso2631 evaluate` on a bag topic equals the same samples evaluated from a CSV."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from mreseat.cli import main
from mreseat_iso2631.weighting import weighting_magnitude

TS = get_typestore(Stores.ROS2_JAZZY)
FS_HZ = 1000.0
AMPLITUDE_M_S2 = 1.2
FREQ_HZ = 5.0


def _samples(duration_s: float = 10.0) -> np.ndarray:
    t = np.arange(round(duration_s * FS_HZ)) / FS_HZ
    return AMPLITUDE_M_S2 * np.sin(2 * np.pi * FREQ_HZ * t)


def _write_bag(path: Path, storage: StoragePlugin, msgtype: str, values: np.ndarray) -> Path:
    types = TS.types
    with Writer(path, version=8, storage_plugin=storage) as writer:
        conn = writer.add_connection("/rig/head/accel", msgtype, typestore=TS)
        for k, value in enumerate(values):
            ns = 1_000_000_000 + round(k * 1e9 / FS_HZ)
            stamp = types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
            header = types["std_msgs/msg/Header"](stamp=stamp, frame_id="head")
            v3 = types["geometry_msgs/msg/Vector3"]
            if msgtype == "geometry_msgs/msg/AccelStamped":
                accel = types["geometry_msgs/msg/Accel"](linear=v3(x=0.0, y=0.0, z=value),
                                                         angular=v3(x=0.0, y=0.0, z=0.0))
                msg = types[msgtype](header=header, accel=accel)
            else:
                cov = np.zeros(9)
                msg = types[msgtype](
                    header=header,
                    orientation=types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                    orientation_covariance=cov, angular_velocity=v3(x=0.0, y=0.0, z=0.0),
                    angular_velocity_covariance=cov, linear_acceleration=v3(x=0.0, y=0.0, z=value),
                    linear_acceleration_covariance=cov)
            writer.write(conn, ns, TS.serialize_cdr(msg, msgtype))
    return path


def _evaluate(capsys: pytest.CaptureFixture[str], *argv: str) -> dict[str, float]:
    assert main(["iso2631", "evaluate", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize(
    ("storage", "msgtype"),
    [(StoragePlugin.MCAP, "geometry_msgs/msg/AccelStamped"),
     (StoragePlugin.SQLITE3, "sensor_msgs/msg/Imu")],
    ids=["mcap-accelstamped", "sqlite3-imu"],
)
def test_bag_topic_equals_csv_and_closed_form(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], storage: StoragePlugin, msgtype: str
) -> None:
    values = _samples()
    bag = _write_bag(tmp_path / "run", storage, msgtype, values)
    csv = tmp_path / "run.csv"
    np.savetxt(csv, np.column_stack([np.arange(values.size) / FS_HZ, values]), delimiter=",",
               header="time_s,accel_m_per_s2", comments="", fmt="%.17g")
    from_bag = _evaluate(capsys, str(bag), "--topic", "head/accel", "--discard", "3")
    from_csv = _evaluate(capsys, str(csv), "--discard", "3")
    assert from_bag["comfort"] == from_csv["comfort"]
    numeric = [key for key, value in from_csv.items() if isinstance(value, float)]
    assert numeric
    for key in numeric:
        assert from_bag[key] == pytest.approx(from_csv[key], rel=1e-12), key
    # Closed form of a pure sine after settling: aw = A |Wk(f)| / sqrt(2) (ISO 2631-1 Eq. 1).
    expected = AMPLITUDE_M_S2 * float(weighting_magnitude("Wk", [FREQ_HZ])[0]) / np.sqrt(2)
    assert from_bag["aw_m_s2"] == pytest.approx(expected, rel=2e-3)


def test_bag_without_topic_or_with_unknown_field_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = _write_bag(tmp_path / "run", StoragePlugin.MCAP, "geometry_msgs/msg/AccelStamped",
                     _samples(2.0))
    assert main(["iso2631", "evaluate", str(bag)]) == 2
    assert "is a bag; pass --topic" in capsys.readouterr().err
    assert main(["iso2631", "evaluate", str(bag), "--topic", "head/accel",
                 "--field", "accel.linear.w"]) == 1
    assert "accel.linear.w" in capsys.readouterr().err
