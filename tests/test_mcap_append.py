"""The recorder's direct MCAP appending against rosbags' own writer, without rclpy.

The messages are CDR bytes serialized by rosbags' Jazzy typestore (the graph's message
types), so this file needs neither rclpy nor a ROS installation.
"""

from __future__ import annotations

import json
import random
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys import Stores, get_typestore

from mreseat.recording import mcap_append
from mreseat.recording.mcap_append import (
    CHECKED_ROSBAGS_VERSION,
    FAST_PATH,
    LIBRARY_PATH,
    bag_appender,
)
from mreseat.recording.stamps import STAMP, stamp_offset

ROOT = Path(__file__).resolve().parents[1]
STORE = get_typestore(Stores.ROS2_JAZZY)
TOPIC_TYPES = (
    ("/suspension/state", "trajectory_msgs/msg/JointTrajectory"),
    ("/floor/trajectory", "trajectory_msgs/msg/JointTrajectory"),
    ("/coil/current", "std_msgs/msg/Float64"),
    ("/head/accel", "geometry_msgs/msg/AccelStamped"),
)


def _time(stamp_ns: int) -> Any:
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return STORE.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)


def _header(stamp_ns: int) -> Any:
    return STORE.types["std_msgs/msg/Header"](stamp=_time(stamp_ns), frame_id="world")


def _trajectory(stamp_ns: int, points: int, rng: np.random.Generator) -> Any:
    point = STORE.types["trajectory_msgs/msg/JointTrajectoryPoint"]
    duration = STORE.types["builtin_interfaces/msg/Duration"]
    joints = 4 if points == 1 else 1
    return STORE.types["trajectory_msgs/msg/JointTrajectory"](
        header=_header(stamp_ns),
        joint_names=["floor", "seat", "connector", "head"][:joints],
        points=[point(positions=rng.normal(size=joints), velocities=rng.normal(size=joints),
                      accelerations=rng.normal(size=joints), effort=np.zeros(0),
                      time_from_start=duration(sec=0, nanosec=1_000_000 * i))
                for i in range(points)])


def _message(msg_type: str, topic: str, stamp_ns: int, rng: np.random.Generator) -> bytes:
    """CDR bytes of one message of the graph's ``topic``, stamped ``stamp_ns``."""
    if msg_type == "std_msgs/msg/Float64":
        msg = STORE.types[msg_type](data=float(rng.normal()))
    elif msg_type == "geometry_msgs/msg/AccelStamped":
        vector = STORE.types["geometry_msgs/msg/Vector3"]
        accel = STORE.types["geometry_msgs/msg/Accel"](
            linear=vector(x=0.0, y=0.0, z=float(rng.normal())), angular=vector(x=0, y=0, z=0))
        msg = STORE.types[msg_type](header=_header(stamp_ns), accel=accel)
    else:
        msg = _trajectory(stamp_ns, 1 if topic == "/suspension/state" else 50, rng)
    return bytes(STORE.serialize_cdr(msg, msg_type))


def _records(n: int, seed: int) -> list[tuple[int, int, bytes]]:
    """``n`` (connection index, log time [ns], CDR bytes), log times out of order."""
    rng = np.random.default_rng(seed)
    pick = random.Random(seed)
    pool = [[_message(t, topic, 1_000_000 * k, rng) for k in range(12)]
            for topic, t in TOPIC_TYPES]
    return [(i, pick.randrange(10**12), pick.choice(pool[i]))
            for i in (pick.randrange(len(TOPIC_TYPES)) for _ in range(n))]


def _write_bag(path: Path, records: list[tuple[int, int, bytes]], *, fast: bool,
               compressed: bool = False, flush_every: int = 0) -> str:
    """Write ``records`` into a new MCAP bag at ``path`` with ``bag_appender``'s write
    (``fast``) or ``Writer.write``; returns the path that wrote. ``flush_every`` > 0: the
    chunk is closed (the path's own ``flush``) after every that many records, as the
    recorder's ``chunk_period_s`` timer does."""
    writer = Writer(path, version=8, storage_plugin=StoragePlugin.MCAP)
    if compressed:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        conns = [writer.add_connection(topic, t, typestore=STORE)
                 for topic, t in TOPIC_TYPES]
        appender = bag_appender(writer)
        write = appender.write if fast else writer.write
        flush = appender.flush if fast else mcap_append._flush_function(writer, fast=False)
        for k, (i, log_ns, data) in enumerate(records):
            write(conns[i], log_ns, data)
            if flush_every and k % flush_every == flush_every - 1:
                assert flush()
    return appender.path if fast else LIBRARY_PATH


def test_the_pinned_rosbags_is_the_checked_version() -> None:
    pins = (ROOT / "constraints.txt").read_text().splitlines()
    assert f"rosbags=={CHECKED_ROSBAGS_VERSION}" in pins
    assert mcap_append.installed_rosbags_version() == CHECKED_ROSBAGS_VERSION


def test_direct_appending_writes_the_bag_rosbags_writes(tmp_path: Path) -> None:
    """Byte for byte the bag of ``Writer.write``: four connections of the graph's types,
    log times out of order, several 1 MiB chunks closed by the appending path."""
    records = _records(6000, seed=3)
    assert _write_bag(tmp_path / "ref" / "bag", records, fast=False) == LIBRARY_PATH
    assert _write_bag(tmp_path / "fast" / "bag", records, fast=True) == FAST_PATH
    ref = (tmp_path / "ref" / "bag" / "bag.mcap").read_bytes()
    assert len(ref) > 3 * 2**20  # more than one chunk closed by the appending path
    assert (tmp_path / "fast" / "bag" / "bag.mcap").read_bytes() == ref
    assert (tmp_path / "fast" / "bag" / "metadata.yaml").read_text() == (
        tmp_path / "ref" / "bag" / "metadata.yaml").read_text()
    from rosbags.rosbag2 import Reader

    with Reader(tmp_path / "fast" / "bag") as reader:
        got = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    want = sorted(((TOPIC_TYPES[i][0], t, d) for i, t, d in records), key=lambda r: r[1])
    assert sorted(got, key=lambda r: r[1]) == want


def test_time_bounded_chunks_are_the_same_bytes_on_both_paths(tmp_path: Path) -> None:
    """Chunks closed by ``flush`` (the recorder's ``chunk_period_s``) at the same records:
    the direct path and rosbags' ``Writer.write`` + ``McapWriter.close_chunk`` write the same
    bag, and it has one chunk per flush (plus the last)."""
    from mcap.reader import make_reader

    records = _records(3000, seed=11)
    assert _write_bag(tmp_path / "ref" / "bag", records, fast=False,
                      flush_every=97) == LIBRARY_PATH
    assert _write_bag(tmp_path / "fast" / "bag", records, fast=True,
                      flush_every=97) == FAST_PATH
    ref = (tmp_path / "ref" / "bag" / "bag.mcap").read_bytes()
    assert (tmp_path / "fast" / "bag" / "bag.mcap").read_bytes() == ref
    with (tmp_path / "fast" / "bag" / "bag.mcap").open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    assert len(summary.chunk_indexes) == -(-3000 // 97)
    assert _write_bag(tmp_path / "once" / "bag", records, fast=True) == FAST_PATH
    assert (tmp_path / "once" / "bag" / "bag.mcap").read_bytes() != ref  # boundaries matter


def test_another_rosbags_version_falls_back_to_the_writer(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(mcap_append, "installed_rosbags_version", lambda: "0.12.0")
    with Writer(tmp_path / "bag", version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        appender = bag_appender(writer)
        assert appender.path == LIBRARY_PATH
        assert appender.write == writer.write
        assert "rosbags 0.12.0 is not 0.11.9" in appender.fallback_reason


def test_compressed_or_sqlite3_bags_use_the_writer(tmp_path: Path) -> None:
    records = _records(200, seed=5)
    assert _write_bag(tmp_path / "z", records, fast=True, compressed=True) == LIBRARY_PATH
    writer = Writer(tmp_path / "z2", version=8, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        assert "compressed (STORAGE)" in bag_appender(writer).fallback_reason
    with Writer(tmp_path / "s", version=8, storage_plugin=StoragePlugin.SQLITE3) as writer:
        appender = bag_appender(writer)
    assert appender.path == LIBRARY_PATH
    assert "Sqlite3Writer, not an open McapWriter" in appender.fallback_reason
    unopened = Writer(tmp_path / "u", version=8, storage_plugin=StoragePlugin.MCAP)
    assert "NoneType" in bag_appender(unopened).fallback_reason


def test_stamp_offsets_of_the_graphs_types() -> None:
    """The stamp follows the 4-byte encapsulation for Header-first types and Clock."""
    for msg_type in ("trajectory_msgs/msg/JointTrajectory", "geometry_msgs/msg/AccelStamped",
                     "diagnostic_msgs/msg/DiagnosticArray", "sensor_msgs/msg/Imu",
                     "rosgraph_msgs/msg/Clock"):
        assert stamp_offset(msg_type, STORE) == 4, msg_type
    for msg_type in ("std_msgs/msg/Float64", "builtin_interfaces/msg/Time",
                     "unknown_msgs/msg/Nothing"):
        assert stamp_offset(msg_type, STORE) is None, msg_type
    rng = np.random.default_rng(1)
    data = _message("trajectory_msgs/msg/JointTrajectory", "/suspension/state",
                    7_250_000_001, rng)
    sec, nanosec = STAMP.unpack_from(data, 4)
    assert (sec, nanosec) == (7, 250_000_001)


def test_the_recording_modules_load_no_ros(tmp_path: Path) -> None:
    """A fresh interpreter writes a bag through the direct path with no ROS module loaded."""
    code = f"""
import json, sys
from pathlib import Path
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from mreseat.recording.mcap_append import bag_appender
from mreseat.recording.stamps import stamp_offset
store = get_typestore(Stores.ROS2_JAZZY)
with Writer(Path({str(tmp_path / "bag")!r}), version=8,
            storage_plugin=StoragePlugin.MCAP) as writer:
    conn = writer.add_connection("/coil/current", "std_msgs/msg/Float64", typestore=store)
    appender = bag_appender(writer)
    appender.write(conn, 5, b"\\x00\\x01\\x00\\x00" + bytes(8))
stamp_offset("trajectory_msgs/msg/JointTrajectory", store)
ros = sorted(m for m in sys.modules if m.split(".")[0] == "rclpy"
             or m.split(".")[0].endswith("_msgs"))
print(json.dumps({{"path": appender.path, "ros": ros}}))
"""
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True, cwd=ROOT).stdout
    result = json.loads(out)
    assert result == {"path": FAST_PATH, "ros": []}
