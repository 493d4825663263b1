"""The interface contract (mreseat_msgs_py): topic table, paired conversions, bad messages.

Also walks the ROS-free core modules and fails if any imports rclpy or a message package.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from mreseat_core.errors import MessageError, ParameterError
from mreseat_msgs_py.topics import STATE_JOINTS, TOPICS, markdown_table

ROOT = Path(__file__).resolve().parents[1]
# The ROS-free rule of the libraries is enforced by tests/test_architecture.py.


def test_topic_table_lists_every_topic_with_a_type_that_exists() -> None:
    pytest.importorskip("rclpy")
    from mreseat_msgs_py.conversions import message_class

    table = markdown_table()
    for spec in TOPICS.values():
        assert f"`{spec.name}`" in table
        cls = message_class(spec.msg_type)
        assert cls.__name__ == spec.msg_type.split("/")[-1]
        assert spec.units
    # relative names so a namespace moves the rig; ROS-global ones stay at the root
    assert {n for n in TOPICS if n.startswith("/")} == {"/clock", "/diagnostics"}


conv = pytest.importorskip("mreseat_msgs_py.conversions")


def test_floor_chunk_round_trip_is_exact() -> None:
    rng = np.random.default_rng(4)
    stamps = 7_000_000_000 + np.arange(50, dtype=np.int64) * 1_000_000
    chunk = conv.FloorChunk(stamps, rng.normal(size=50), rng.normal(size=50), rng.normal(size=50))
    back = conv.floor_chunk_from_msg(conv.floor_chunk_to_msg(chunk))
    np.testing.assert_array_equal(back.stamp_ns, stamps)
    np.testing.assert_array_equal(back.displacement_m, chunk.displacement_m)
    np.testing.assert_array_equal(back.velocity_m_per_s, chunk.velocity_m_per_s)
    np.testing.assert_array_equal(back.accel_m_per_s2, chunk.accel_m_per_s2)


def test_state_round_trip_and_measurement() -> None:
    state = conv.SuspensionState(
        stamp_ns=1_234_000_000,
        positions_m=(0.001, 0.004, 0.0025, 0.006),
        velocities_m_per_s=(0.02, -0.03, 0.01, 0.05),
        accels_m_per_s2=(1.5, -0.7, 0.2, 0.9),
        coil_current_a=1.25,
    )
    msg = conv.state_to_msg(state)
    assert list(msg.joint_names) == list(STATE_JOINTS)
    back = conv.state_from_msg(msg)
    assert back == state
    m = back.measurement()
    assert m.time_s == pytest.approx(1.234, abs=1e-12)
    # with the plant rate, the time is k / fs exactly as the offline loop's np.arange(n) / fs
    assert back.measurement(1000.0).time_s == (np.arange(1235) / 1000.0)[1234]
    assert m.relative_velocity_m_per_s == -0.03 - 0.02  # seat minus floor, same arithmetic
    assert m.mre_deflection_m == 0.0025 - 0.001  # connector minus floor
    assert m.head_accel_m_per_s2 == 0.9
    assert m.coil_current_a == 1.25


def test_bad_messages_raise_parameter_error_naming_the_field() -> None:
    from std_msgs.msg import Float64

    with pytest.raises(MessageError, match=r"coil current data=nan is not finite"):
        conv.current_from_msg(Float64(data=math.nan))
    msg = conv.state_to_msg(conv.SuspensionState(0, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, 0.0))
    msg.joint_names = ["floor", "seat"]
    with pytest.raises(MessageError, match=r"suspension/state joint_names=\['floor', 'seat'\]"):
        conv.state_from_msg(msg)
    msg = conv.state_to_msg(conv.SuspensionState(0, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, 0.0))
    msg.points[0].accelerations = [0.0, math.inf, 0.0, 0.0]
    with pytest.raises(MessageError, match=r"accelerations=.*contains a non-finite value"):
        conv.state_from_msg(msg)
    chunk = conv.floor_chunk_to_msg(conv.FloorChunk(
        np.array([0, 1000], dtype=np.int64), np.zeros(2), np.zeros(2), np.zeros(2)))
    chunk.joint_names = ["base"]
    with pytest.raises(MessageError, match=r"expected to contain 'floor'"):
        conv.floor_chunk_from_msg(chunk)


def test_scalar_and_diagnostics_round_trips() -> None:
    assert conv.current_from_msg(conv.current_to_msg(1.75)) == 1.75
    assert conv.clock_from_msg(conv.clock_to_msg(3_000_000_001)) == 3_000_000_001
    assert conv.accel_from_msg(conv.accel_to_msg(5, "seat", -2.5)) == (5, -2.5)
    diag = conv.diagnostics_to_msg(10, "/plant", {"late_commands": 3, "steps": 100})
    assert conv.diagnostics_from_msg(diag) == {"/plant": {"late_commands": "3", "steps": "100"}}
    with pytest.raises(ParameterError, match=r"msg_type='Float64' is invalid"):
        conv.message_class("Float64")
    with pytest.raises(ParameterError, match=r"'std_msgs/msg/Missing' is not installed"):
        conv.message_class("std_msgs/msg/Missing")
    with pytest.raises(ParameterError, match=r"names a str, not a message class"):
        conv.message_class("std_msgs/msg/__name__")


def test_node_graph_doc_contains_the_generated_tables() -> None:
    pytest.importorskip("rclpy")
    from mreseat.nodes.docs import all_tables

    doc = (ROOT / "docs" / "node_graph.md").read_text()
    assert all_tables() in doc, "regenerate with: python -m mreseat.nodes.docs"


def test_recorder_stamp_offsets_follow_the_message_classes() -> None:
    """mreseat.recording.stamps reads the typestore; the rclpy message classes agree: the
    stamp is at byte 4 for Clock and for a type whose first field is a Header."""
    from mreseat.recording.stamps import stamp_offset

    types = {spec.msg_type for spec in TOPICS.values()} | {
        "sensor_msgs/msg/Imu", "std_msgs/msg/String", "builtin_interfaces/msg/Time"}
    for msg_type in sorted(types):
        fields = list(conv.message_class(msg_type).get_fields_and_field_types().values())
        header_first = bool(fields) and fields[0] == "std_msgs/Header"
        want = 4 if msg_type == "rosgraph_msgs/msg/Clock" or header_first else None
        assert stamp_offset(msg_type, _TYPESTORE) == want, msg_type


def test_measurement_from_state_msg_equals_state_from_msg_measurement() -> None:
    """The controller node's one-pass conversion: the same Measurement to the last bit, and
    the same MessageError for a malformed message."""
    rng = np.random.default_rng(11)
    for k in (0, 1, 999, 1234, 987_654):
        vals = rng.normal(0.0, 1.0, 13).tolist()
        state = conv.SuspensionState(
            stamp_ns=k * 1_000_000, positions_m=tuple(vals[0:4]),
            velocities_m_per_s=tuple(vals[4:8]), accels_m_per_s2=tuple(vals[8:12]),
            coil_current_a=vals[12])
        msg = conv.state_to_msg(state)
        for rate in (None, 1000.0):
            assert conv.measurement_from_state_msg(msg, rate) == state.measurement(rate)
    msg = conv.state_to_msg(conv.SuspensionState(0, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, 0.0))
    msg.points[0].velocities = [0.0, math.nan, 0.0, 0.0]
    with pytest.raises(MessageError, match=r"velocities=.*contains a non-finite value"):
        conv.measurement_from_state_msg(msg, 1000.0)
    msg.points[0].velocities = [0.0, 0.0, 0.0]
    with pytest.raises(MessageError, match=r"velocities has 3 values; expected 4"):
        conv.measurement_from_state_msg(msg, 1000.0)
    msg.points = []
    with pytest.raises(MessageError, match=r"has 0 points; expected exactly 1"):
        conv.measurement_from_state_msg(msg)
    msg = conv.state_to_msg(conv.SuspensionState(0, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, 0.0))
    msg.joint_names = ["floor", "seat"]
    with pytest.raises(MessageError, match=r"suspension/state joint_names=\['floor', 'seat'\]"):
        conv.measurement_from_state_msg(msg)


def test_end_of_run_marker_is_recognised_and_nothing_else_is() -> None:
    """The plant's end-of-run marker (the state joints, no point): the controller's fast
    path refuses it (so the node looks for the marker), the marker check accepts exactly
    it, and a bag reader gets no step from it."""
    from rclpy.serialization import deserialize_message, serialize_message
    from trajectory_msgs.msg import JointTrajectory

    from mreseat_msgs_py import wire

    marker = wire.end_of_run_to_cdr(2_000_000_001)
    msg = deserialize_message(marker, JointTrajectory)
    assert (list(msg.joint_names), len(msg.points)) == (list(STATE_JOINTS), 0)
    assert msg.header.frame_id == conv.END_OF_RUN_FRAME == "end_of_run"
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (2, 1)
    assert marker == bytes(serialize_message(conv.end_of_run_to_msg(2_000_000_001)))
    assert wire.is_end_of_run_cdr(marker)
    assert conv.is_end_of_run_msg(msg)
    with pytest.raises(MessageError, match="0 points"):
        wire.measurement_from_state_cdr(marker, 1000.0)
    state = wire.state_values_to_cdr(5, *([0.0] * 13))
    other = conv.end_of_run_to_msg(0)
    other.joint_names = ["floor"]  # no point, but not the state's joints: malformed
    empty = conv.end_of_run_to_msg(0)
    empty.header.frame_id = "world"  # an empty state is not an end: explicit signal only
    for data in (state, bytes(serialize_message(other)), bytes(serialize_message(empty)),
                 b"\x00\x01\x00\x00garbage"):
        assert not wire.is_end_of_run_cdr(data)


def test_wire_state_and_current_equal_rclpy_serialization() -> None:
    """mreseat_msgs_py.wire against rclpy's own (de)serialization: the state bytes
    deserialise to ``state_to_msg(state)``; rclpy's bytes parse to the Measurement of
    ``measurement_from_state_msg``, bit for bit; other layouts and bad data take the
    general path with its errors."""
    from rclpy.serialization import deserialize_message, serialize_message
    from std_msgs.msg import Float64
    from trajectory_msgs.msg import JointTrajectory

    from mreseat_msgs_py import wire

    rng = np.random.default_rng(12)
    for k in (0, 1, 999, 2_000_001):
        vals = rng.normal(0.0, 1.0, 13).tolist()
        state = conv.SuspensionState(
            stamp_ns=k * 1_000_000 + 3, positions_m=tuple(vals[0:4]),
            velocities_m_per_s=tuple(vals[4:8]), accels_m_per_s2=tuple(vals[8:12]),
            coil_current_a=vals[12])
        msg = conv.state_to_msg(state)
        ours = wire.state_to_cdr(state)
        assert deserialize_message(ours, JointTrajectory) == msg
        assert wire.state_values_to_cdr(state.stamp_ns, *vals) == ours
        # byte for byte what rosbags (an independent CDR implementation) writes
        assert bytes(_TYPESTORE.serialize_cdr(_TYPESTORE.deserialize_cdr(
            ours, "trajectory_msgs/msg/JointTrajectory"),
            "trajectory_msgs/msg/JointTrajectory")) == ours
        for rate in (None, 1000.0):
            want = conv.measurement_from_state_msg(msg, rate)
            assert wire.measurement_from_state_cdr(serialize_message(msg), rate) == want
            assert wire.measurement_from_state_cdr(wire.state_to_cdr(state), rate) == want
        # another frame_id (a different layout): the general path, same values
        msg.header.frame_id = "base_link"
        assert wire.measurement_from_state_cdr(serialize_message(msg), 1000.0) == (
            conv.measurement_from_state_msg(msg, 1000.0))
        # finite values whose sum overflows: the general path, same values
        msg.header.frame_id = "world"
        msg.points[0].positions = [1.7e308, 1.7e308, -1.0, 2.0]
        assert wire.measurement_from_state_cdr(serialize_message(msg), 1000.0) == (
            conv.measurement_from_state_msg(msg, 1000.0))
        current = vals[12]
        assert deserialize_message(wire.current_to_cdr(current), Float64).data == current
        assert wire.current_from_cdr(serialize_message(Float64(data=current))) == current
    bad = conv.state_to_msg(conv.SuspensionState(0, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, 0.0))
    bad.points[0].accelerations = [0.0, math.inf, 0.0, 0.0]
    with pytest.raises(MessageError, match=r"accelerations=.*contains a non-finite value"):
        wire.measurement_from_state_cdr(serialize_message(bad))
    bad.joint_names = ["floor", "seat"]
    with pytest.raises(MessageError, match=r"joint_names=\['floor', 'seat'\]"):
        wire.measurement_from_state_cdr(serialize_message(bad))
    with pytest.raises(MessageError, match=r"suspension/state of 3 bytes cannot be"):
        wire.measurement_from_state_cdr(b"\x00\x01\x00")
    with pytest.raises(MessageError, match=r"coil current data=nan is not finite"):
        wire.current_from_cdr(serialize_message(Float64(data=math.nan)))
    with pytest.raises(MessageError, match=r"coil current message of 2 bytes"):
        wire.current_from_cdr(b"\x00\x01")


# --- wire: floor/trajectory chunks against rclpy ----------------------------------------------


def _irregular_chunk(n: int, start_ns: int, seed: int) -> conv.FloorChunk:
    """n samples from start_ns with irregular steps (1 ns to ~1.5 s, crossing seconds) and
    random values, a few of them awkward doubles (-0.0, subnormal, huge)."""
    rng = np.random.default_rng(seed)
    steps = rng.integers(1, 1_500_000_000, n - 1) if n > 1 else np.zeros(0, np.int64)
    if n > 2:
        steps[0] = 1
    stamps = start_ns + np.concatenate(([0], np.cumsum(steps))).astype(np.int64)
    data = rng.normal(0.0, 1.0, (3, n)) * 10.0 ** rng.integers(-9, 3, (3, n))
    awkward = np.array([-0.0, 5e-324, -1.7e308])
    data.flat[: min(data.size, 3)] = awkward[: min(data.size, 3)]
    return conv.FloorChunk(stamps, data[0], data[1], data[2])


def _assert_same_chunk(got: conv.FloorChunk, want: conv.FloorChunk) -> None:
    for name in ("stamp_ns", "displacement_m", "velocity_m_per_s", "accel_m_per_s2"):
        a, b = getattr(got, name), getattr(want, name)
        assert np.array_equal(a, b), name
        assert a.dtype == b.dtype, name
        assert a.tobytes() == b.tobytes(), name  # bit for bit (-0.0)


def _reference_chunk(data: bytes) -> conv.FloorChunk:
    """The library path: rclpy's deserialize_message + floor_chunk_from_msg."""
    from rclpy.serialization import deserialize_message
    from trajectory_msgs.msg import JointTrajectory

    return conv.floor_chunk_from_msg(deserialize_message(data, JointTrajectory))


FLOOR_STARTS_NS = (0, 123, 7_250_000_001)


_TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


@pytest.mark.parametrize("n", [1, 2, 3, 50, 51])
def test_wire_floor_chunk_equals_rclpy_serialization(n: int) -> None:
    """floor_chunk_to_cdr deserialises (rclpy) to floor_chunk_to_msg(chunk) and is, byte for
    byte, what rosbags serialises for that message (the wire form: rclpy's serialize_message
    appends padding that rosbags rejects); floor_chunk_from_cdr of rclpy's bytes and of ours
    is floor_chunk_from_msg's chunk bit for bit, and floor_message_from_cdr gives the header
    stamp with it."""
    from rclpy.serialization import deserialize_message, serialize_message
    from trajectory_msgs.msg import JointTrajectory

    from mreseat_msgs_py import wire

    for seed, start_ns in enumerate(FLOOR_STARTS_NS):
        chunk = _irregular_chunk(n, start_ns, seed + 100 * n)
        msg = conv.floor_chunk_to_msg(chunk)
        ref = serialize_message(msg)
        ours = wire.floor_chunk_to_cdr(chunk)
        assert isinstance(ours, bytes)
        rosbags_msg = _TYPESTORE.deserialize_cdr(ours, "trajectory_msgs/msg/JointTrajectory")
        assert bytes(_TYPESTORE.serialize_cdr(
            rosbags_msg, "trajectory_msgs/msg/JointTrajectory")) == ours
        assert len(ours) <= len(ref)
        assert deserialize_message(ours, JointTrajectory) == msg
        want = conv.floor_chunk_from_msg(msg)
        _assert_same_chunk(want, chunk)  # the reference itself is exact
        for data in (ref, ours):
            _assert_same_chunk(wire.floor_chunk_from_cdr(data), want)
            stamp_ns, got = wire.floor_message_from_cdr(data)
            assert stamp_ns == start_ns
            assert type(stamp_ns) is int
            _assert_same_chunk(got, want)
        # the chunk as the excitation node slices it (views of longer arrays)
        long = _irregular_chunk(n + 4, start_ns, seed)
        view = conv.FloorChunk(long.stamp_ns[2:n + 2], long.displacement_m[2:n + 2],
                               long.velocity_m_per_s[2:n + 2], long.accel_m_per_s2[2:n + 2])
        assert deserialize_message(wire.floor_chunk_to_cdr(view), JointTrajectory) == (
            conv.floor_chunk_to_msg(view))


def test_wire_floor_chunk_fast_path_needs_no_rclpy(monkeypatch: pytest.MonkeyPatch) -> None:
    """Chunks in the layout (rclpy's bytes and ours) are parsed without deserialize_message,
    the point of the module (a 50-point deserialisation stalled the plant's loop)."""
    from rclpy.serialization import serialize_message

    from mreseat_msgs_py import wire

    chunks = [_irregular_chunk(n, 2_000_000_007, n) for n in (1, 2, 50)]
    encoded = [(c, serialize_message(conv.floor_chunk_to_msg(c)), wire.floor_chunk_to_cdr(c))
               for c in chunks]

    def no_library(*_args: object) -> None:
        raise AssertionError("took the general path")

    monkeypatch.setattr(wire, "deserialize_message", no_library)
    for chunk, ref, ours in encoded:
        for data in (ref, ours):
            _assert_same_chunk(wire.floor_chunk_from_cdr(data), chunk)


def test_wire_floor_end_marker_gives_its_stamp() -> None:
    """The excitation node's end-of-record marker (joint 'floor', no points, default
    frame_id) parses to an empty chunk and the header stamp of the last sample."""
    from rclpy.serialization import serialize_message
    from trajectory_msgs.msg import JointTrajectory

    from mreseat_msgs_py import wire

    for last_ns in (0, 999, 12_345_678_901):
        end = JointTrajectory()
        end.header.stamp = conv.ns_to_time(last_ns)
        end.joint_names = ["floor"]
        data = serialize_message(end)
        stamp_ns, chunk = wire.floor_message_from_cdr(data)
        assert stamp_ns == last_ns
        assert len(chunk) == 0
        _assert_same_chunk(chunk, conv.floor_chunk_from_msg(end))
        assert len(wire.floor_chunk_from_cdr(data)) == 0
        end.header.frame_id = "world"  # as floor chunks are framed: still the general path
        assert wire.floor_message_from_cdr(serialize_message(end))[0] == last_ns


def test_wire_floor_other_layouts_take_the_general_path() -> None:
    """Messages outside the fast layout give floor_chunk_from_msg's chunk: more joints,
    another frame_id or joint name of the same length, extra fields, trailing bytes."""
    from rclpy.serialization import serialize_message

    from mreseat_msgs_py import wire

    chunk = _irregular_chunk(3, 4_000_000_123, 7)
    extra = np.array([11.0, 12.0, 13.0])
    for names in (["x", "floor"], ["floor", "x"]):
        msg = conv.floor_chunk_to_msg(chunk)
        msg.joint_names = names
        j = names.index("floor")
        for i, point in enumerate(msg.points):
            for field in ("positions", "velocities", "accelerations"):
                values = [extra[i]]
                values.insert(j, getattr(point, field)[0])
                setattr(point, field, values)
        data = serialize_message(msg)
        _assert_same_chunk(wire.floor_chunk_from_cdr(data), conv.floor_chunk_from_msg(msg))
        _assert_same_chunk(wire.floor_chunk_from_cdr(data), chunk)
    msg = conv.floor_chunk_to_msg(chunk)
    msg.header.frame_id = "earth"  # the same length: only the constant bytes tell
    data = serialize_message(msg)
    assert len(data) == wire._floor_layout(len(chunk)).serialized_size  # a fast length
    assert wire.floor_message_from_cdr(data)[0] == 4_000_000_123
    _assert_same_chunk(wire.floor_chunk_from_cdr(data), chunk)
    msg = conv.floor_chunk_to_msg(chunk)
    msg.points[1].effort = [0.5]
    _assert_same_chunk(wire.floor_chunk_from_cdr(serialize_message(msg)), chunk)
    # the wire form with trailing bytes of another writer (neither of the two fast lengths)
    ours = wire.floor_chunk_to_cdr(chunk)
    for data in (ours + bytes(4), ours + bytes(8)):
        _assert_same_chunk(wire.floor_chunk_from_cdr(data), _reference_chunk(data))
        _assert_same_chunk(wire.floor_chunk_from_cdr(data), chunk)


def test_wire_floor_bad_messages_raise_the_reference_error() -> None:
    """Malformed chunks raise the MessageError of floor_chunk_from_msg; bytes that are not a
    JointTrajectory raise a MessageError saying so (never another exception)."""
    from rclpy.serialization import serialize_message

    from mreseat_msgs_py import wire

    def both(msg: object, pattern: str) -> None:
        with pytest.raises(MessageError, match=pattern) as want:
            conv.floor_chunk_from_msg(msg)
        with pytest.raises(MessageError, match=pattern) as got:
            wire.floor_chunk_from_cdr(serialize_message(msg))
        assert str(got.value) == str(want.value)

    chunk = _irregular_chunk(4, 1_500_000_000, 3)
    for field in ("displacement_m", "velocity_m_per_s", "accel_m_per_s2"):
        for bad in (math.nan, math.inf, -math.inf):
            arrays = {f: getattr(chunk, f).copy() for f in
                      ("displacement_m", "velocity_m_per_s", "accel_m_per_s2")}
            arrays[field][2] = bad
            bad_chunk = conv.FloorChunk(chunk.stamp_ns, **arrays)
            pattern = r"contains a non-finite position, velocity or acceleration"
            both(conv.floor_chunk_to_msg(bad_chunk), pattern)
            with pytest.raises(MessageError, match=pattern):
                wire.floor_chunk_from_cdr(wire.floor_chunk_to_cdr(bad_chunk))
    for stamps in ([0, 5, 5, 9], [0, 5, 4, 9], [9, 5, 3, 1]):
        unordered = conv.FloorChunk(np.array(stamps, dtype=np.int64) + 1_500_000_000,
                                    chunk.displacement_m, chunk.velocity_m_per_s,
                                    chunk.accel_m_per_s2)
        pattern = r"not in strictly increasing time order"
        both(conv.floor_chunk_to_msg(unordered), pattern)
        with pytest.raises(MessageError, match=pattern):
            wire.floor_message_from_cdr(wire.floor_chunk_to_cdr(unordered))
    for names in (["flood"], ["base"], [], ["seat", "head"]):  # "flood": the same length
        msg = conv.floor_chunk_to_msg(chunk)
        msg.joint_names = names
        both(msg, rf"joint_names={names!r}; expected to contain 'floor'".replace("[", r"\["))
    msg = conv.floor_chunk_to_msg(chunk)
    msg.joint_names = ["x", "floor"]  # one value per point for two joints
    both(msg, r"points\[0\]\.positions has 1 values; expected 2")
    with pytest.raises(MessageError, match=r"floor/trajectory of 3 bytes cannot be deserial"):
        wire.floor_chunk_from_cdr(b"\x00\x01\x00")
    with pytest.raises(MessageError, match=r"floor/trajectory of 0 bytes cannot be deserial"):
        wire.floor_message_from_cdr(b"")
    ours = wire.floor_chunk_to_cdr(chunk)
    with pytest.raises(MessageError, match=r"floor/trajectory of 200 bytes cannot be"):
        wire.floor_chunk_from_cdr(ours[:200])  # truncated inside the points
    rng = np.random.default_rng(21)
    for i in range(60):
        data = rng.bytes(int(rng.integers(0, 400)))
        if i % 2:  # past the encapsulation check, into the layout code with a garbage count
            data = b"\x00\x01\x00\x00" + data
        with pytest.raises(MessageError, match=r"^floor/trajectory "):
            wire.floor_message_from_cdr(data)


def test_wire_floor_garbage_count_builds_no_layout(monkeypatch: pytest.MonkeyPatch) -> None:
    """A short message whose point count is large (garbage, another layout) must not make
    the parser build an n-point layout through rclpy (its cost grows with n: a long stall of
    the plant's loop for a large count); it takes the general path and raises."""
    from mreseat_msgs_py import wire

    asked: list[int] = []
    layout = wire._floor_layout

    def spy(n: int) -> object:
        asked.append(n)
        return layout(n)

    monkeypatch.setattr(wire, "_floor_layout", spy)
    for n in (2, 60_000, 100_000):
        data = b"\x00\x01\x00\x00" + bytes(36) + n.to_bytes(4, "little") + bytes(20)
        with pytest.raises(MessageError, match=r"^floor/trajectory "):
            wire.floor_message_from_cdr(data)
    assert asked == []  # 64 bytes hold no point of the layout


# --- wire: which path runs ------------------------------------------------------------------


def test_wire_takes_the_struct_path_with_this_rclpy() -> None:
    from mreseat_msgs_py import wire

    assert wire.WIRE_PATH == "struct"
    assert wire.WIRE_FALLBACK_REASON == ""


def test_wire_rclpy_path_serializes_and_parses_with_rclpy(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The fallback (another rosidl/rmw layout): every packer gives rclpy's bytes and every
    parser takes rclpy's deserialisation, with the same values as the struct path."""
    from rclpy.serialization import deserialize_message, serialize_message
    from std_msgs.msg import Float64

    from mreseat_msgs_py import wire

    state = conv.SuspensionState(5_000_000_007, (0.001, 0.004, 0.0025, 0.006),
                                 (0.02, -0.03, 0.01, 0.05), (1.5, -0.7, 0.2, 0.9), 1.25)
    struct_bytes = wire.state_to_cdr(state)
    chunk = _irregular_chunk(50, 2_000_000_007, 3)
    floor_bytes = wire.floor_chunk_to_cdr(chunk)
    calls: list[object] = []

    def counted(data: bytes, cls: object) -> object:
        calls.append(cls)
        return deserialize_message(data, cls)

    monkeypatch.setattr(wire, "_STRUCT", False)
    monkeypatch.setattr(wire, "deserialize_message", counted)
    assert wire.state_to_cdr(state) == bytes(serialize_message(conv.state_to_msg(state)))
    want = conv.measurement_from_state_msg(conv.state_to_msg(state), 1000.0)
    assert wire.measurement_from_state_cdr(struct_bytes, 1000.0) == want
    assert wire.current_to_cdr(0.75) == bytes(serialize_message(Float64(data=0.75)))
    assert wire.current_from_cdr(wire.current_to_cdr(0.75)) == 0.75
    _assert_same_chunk(wire.floor_chunk_from_cdr(floor_bytes), chunk)
    assert len(calls) == 3  # state, current and floor chunk each deserialised by rclpy


def test_wire_path_falls_back_when_rclpy_serializes_otherwise(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The import-time check: a state template in another layout, or a Float64 that rclpy
    serializes differently, chooses the rclpy path and says why."""
    from mreseat_msgs_py import wire

    monkeypatch.setattr(wire, "_STATE_PROBLEM", "serialized suspension/state has 260 bytes")
    assert wire._wire_path() == ("rclpy", "serialized suspension/state has 260 bytes")
    monkeypatch.setattr(wire, "_STATE_PROBLEM", "")
    monkeypatch.setattr(wire, "serialize_message", lambda msg: b"\x00\x07\x00\x00" + bytes(8))
    path, reason = wire._wire_path()
    assert path == "rclpy"
    assert "serialized std_msgs/Float64 is 0007" in reason


def test_wire_accel_equals_rclpy_serialization(monkeypatch: pytest.MonkeyPatch) -> None:
    """``accel_to_cdr`` (the plant's floor/seat/head accel) against rclpy: the same bytes
    (padding aside) for the contract's frames, the same message for any frame_id length (the padding
    before ``accel`` moves), and rclpy's bytes on the fallback path."""
    from geometry_msgs.msg import AccelStamped
    from rclpy.serialization import deserialize_message, serialize_message

    from mreseat_msgs_py import wire

    rng = np.random.default_rng(14)
    for stamp_ns in (0, 1, 999_999_999, 1_000_000_000, 2_000_000_007, 86_400_000_000_001):
        value = float(rng.normal(0.0, 3.0))
        for spec in (TOPICS["floor/accel"], TOPICS["seat/accel"], TOPICS["head/accel"]):
            reference = conv.accel_to_msg(stamp_ns, spec.frame_id, value)
            ours = wire.accel_to_cdr(stamp_ns, spec.frame_id, value)
            theirs = bytes(serialize_message(reference))
            # every byte but the padding before accel (rclpy leaves it uninitialised)
            pad = 4 + 12 + len(spec.frame_id) + 1
            assert len(ours) == len(theirs) == 76, spec.name
            assert ours[:pad] == theirs[:pad], spec.name
            assert ours[28:] == theirs[28:], spec.name
        for frame in ("", "a", "abcdefg", "abcdefgh", "rig1/seat_imu"):
            reference = conv.accel_to_msg(stamp_ns, frame, value)
            back = deserialize_message(wire.accel_to_cdr(stamp_ns, frame, value), AccelStamped)
            assert back == reference, frame
            assert conv.accel_from_msg(back) == (stamp_ns, value)
    monkeypatch.setattr(wire, "_STRUCT", False)
    assert wire.accel_to_cdr(5, "head", -2.5) == bytes(
        serialize_message(conv.accel_to_msg(5, "head", -2.5)))
