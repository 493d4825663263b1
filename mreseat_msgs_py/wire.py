"""Serialized (CDR) form of the per-step messages, packed and parsed with ``struct``.

rclpy deserialises a ``suspension/state`` ``JointTrajectory`` into eleven Python objects
and serialises one field by field; the per-step hops of the lock-step loop need only
seventeen numbers. Publishers accept serialized ``bytes`` and subscriptions can take them
(``raw=True``), so the plant publishes :func:`state_to_cdr` and the controller reads
:func:`measurement_from_state_cdr`; :func:`current_to_cdr` / :func:`current_from_cdr` do the
same for the ``std_msgs/Float64`` currents. Every other reader still gets an ordinary
message: the bytes are the standard serialization.

Layout (XCDR1 little endian, offsets after the 4-byte encapsulation header, alignment
relative to it): ``header.stamp`` sec/nanosec at 0/4, ``frame_id`` "world" at 8, four joint
names from 20, one point at 76, then each of positions, velocities, accelerations, effort
as a 4-byte count followed (8-aligned) by four doubles at 88, 128, 168, 208, and
``time_from_start`` at 240: 252 bytes in all. Padding bytes carry no meaning (rclpy leaves
them uninitialised) and are not compared. A message in any other layout (another
``frame_id``, a big-endian writer, a malformed message) takes the general path,
``deserialize_message`` + :func:`mreseat_msgs_py.conversions.measurement_from_state_msg`,
with its checks and errors. Equality with ``serialize_message`` / ``deserialize_message``
is tested in ``tests/test_msgs_contract.py``.

The accelerometer topics (``floor/accel``, ``seat/accel``, ``head/accel``, one
``geometry_msgs/AccelStamped`` each per step) are packed by :func:`accel_to_cdr`: stamp at
0/4, ``frame_id`` at 8 (count, characters, NUL), then the six doubles of ``accel`` (linear
x, y, z, angular x, y, z) 8-aligned: 24 bytes after the encapsulation header for the
graph's four- and five-letter frames, 76 bytes in all. rclpy's serialization of a reused
message object took most of the plant's publishing time for these three topics.

The ``floor/trajectory`` chunks (:func:`floor_chunk_to_cdr`, :func:`floor_chunk_from_cdr`)
are packed and parsed with numpy over the same kind of layout table, computed once per
chunk length: rclpy's (de)serialisation of a 50-point chunk would stall the plant's loop
every 50 steps.

Which path runs (:data:`WIRE_PATH`) is decided once, at import: ``"struct"`` when rclpy
serializes a reference state, current and floor chunk in exactly this module's layouts;
otherwise (another rosidl or rmw whose CDR differs) ``"rclpy"``, with the reason in
:data:`WIRE_FALLBACK_REASON`: every function here then serializes and parses with rclpy
(``floor_chunk_to_cdr`` excepted: rclpy's serialized chunk carries padding that strict
readers reject, so a publisher sends ``floor_chunk_to_msg(chunk)`` instead, as the
excitation node does). The nodes record the path in their diagnostics and the launcher's
run summary (:meth:`mreseat.runtime.graph_node.GraphNode.record_path`).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import Final, Literal, TypeAlias

import numpy as np
from geometry_msgs.msg import AccelStamped
from numpy.typing import NDArray
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from mreseat_core.errors import MessageError, ParameterError
from mreseat_core.interfaces import Measurement
from mreseat_msgs_py.conversions import (
    FloorChunk,
    SuspensionState,
    accel_to_msg,
    current_from_msg,
    end_of_run_to_msg,
    floor_chunk_from_msg,
    is_end_of_run_msg,
    measurement_from_state_msg,
    measurement_from_values,
    state_to_msg,
)

WirePath: TypeAlias = Literal["struct", "rclpy"]

__all__ = [
    "WIRE_FALLBACK_REASON",
    "WIRE_PATH",
    "WirePath",
    "accel_to_cdr",
    "current_from_cdr",
    "current_to_cdr",
    "end_of_run_to_cdr",
    "floor_chunk_from_cdr",
    "floor_chunk_to_cdr",
    "floor_message_from_cdr",
    "is_end_of_run_cdr",
    "measurement_from_state_cdr",
    "state_to_cdr",
    "state_values_to_cdr",
]

_NS = 1_000_000_000
_HEADER = 4  # encapsulation header: 0x00 0x01 = CDR little endian, 2 option bytes
_CDR_LE = b"\x00\x01"
_STAMP = _HEADER + 0
_GROUPS = tuple(_HEADER + off for off in (88, 128, 168, 208))
# Payload ranges with meaning that are not data: frame_id, names, the counts.
_CONSTANT = tuple((_HEADER + a, _HEADER + b) for a, b in (
    (8, 18), (20, 34), (36, 45), (48, 62), (64, 73), (76, 84), (120, 124), (160, 164),
    (200, 204)))
_STATE_SIZE = _HEADER + 248
# stamp, then the four groups of four doubles (the counts and padding between skipped)
_STATE_FMT = struct.Struct("<iI80x4d8x4d8x4d8x4d")
_FLOAT64 = struct.Struct("<d")


def _state_template() -> bytes:
    """The zero-padded serialized state with zero data (its constant bytes kept)."""
    data = bytearray(serialize_message(state_to_msg(
        SuspensionState(0, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, 0.0))))
    if len(data) != _STATE_SIZE or bytes(data[:2]) != _CDR_LE:
        msg = (f"serialized suspension/state has {len(data)} bytes; expected {_STATE_SIZE} "
               "(the CDR layout of this module)")
        raise ParameterError(msg)
    keep = bytearray(len(data))
    keep[0:2] = data[0:2]
    for a, b in _CONSTANT:
        keep[a:b] = data[a:b]
    return bytes(keep)


try:
    _TEMPLATE = _state_template()
    _STATE_PROBLEM = ""
except ParameterError as _err:  # not this module's layout: the rclpy path (WIRE_PATH)
    _TEMPLATE = bytes(_STATE_SIZE)
    _STATE_PROBLEM = str(_err)


def _constant_struct() -> struct.Struct:
    """The constant ranges of :data:`_CONSTANT` as one ``Ns`` field each (from offset 0)."""
    fmt, at = "<", 0
    for a, b in _CONSTANT:
        fmt += f"{a - at}x{b - a}s"
        at = b
    return struct.Struct(fmt)


_CONSTANT_FMT = _constant_struct()
_TEMPLATE_FIELDS = _CONSTANT_FMT.unpack_from(_TEMPLATE)


def _state_pack() -> Callable[..., bytes]:
    """``pack`` of the whole payload: the stamp, the constants and the four data groups in
    offset order, zeros between (the template's padding)."""
    pieces = [(_STAMP, _STAMP + 8, "iI")]
    pieces += [(a, b, f"{b - a}s") for a, b in _CONSTANT]
    pieces += [(g, g + 32, "4d") for g in _GROUPS]
    fmt, at = "<", _HEADER
    for a, b, code in sorted(pieces):
        fmt += (f"{a - at}x" if a > at else "") + code
        at = b
    fmt += f"{_STATE_SIZE - at}x"
    return struct.Struct(fmt).pack


_STATE_PACK = _state_pack()
_CDR_PREFIX = _TEMPLATE[:_HEADER]


def state_to_cdr(state: SuspensionState) -> bytes:
    """Serialized ``suspension/state`` (:func:`~mreseat_msgs_py.conversions.state_to_msg`).

    ``deserialize_message`` of the result equals ``state_to_msg(state)``; the bytes equal
    ``serialize_message(state_to_msg(state))`` except in the padding (zero here).
    """
    x, v, a = state.positions_m, state.velocities_m_per_s, state.accels_m_per_s2
    return state_values_to_cdr(state.stamp_ns, x[0], x[1], x[2], x[3], v[0], v[1], v[2], v[3],
                               a[0], a[1], a[2], a[3], state.coil_current_a)


def state_values_to_cdr(stamp_ns: int, x0: float, xs: float, xc: float, xh: float,
                        v0: float, vs: float, vc: float, vh: float, a0: float, as_: float,
                        ac: float, ah: float, coil_current_a: float) -> bytes:
    """:func:`state_to_cdr` of the values themselves, in one ``struct`` pack.

    Positions [m], velocities [m/s] and accelerations [m/s^2] of the joints ``floor, seat,
    connector, head`` (:data:`~mreseat_msgs_py.topics.STATE_JOINTS`) and the measured coil
    current [A]; the plant node's per-step path, without a :class:`SuspensionState`.
    """
    if not _STRUCT:
        return bytes(serialize_message(state_to_msg(SuspensionState(
            int(stamp_ns), (x0, xs, xc, xh), (v0, vs, vc, vh), (a0, as_, ac, ah),
            coil_current_a))))
    sec, nanosec = divmod(int(stamp_ns), _NS)
    c = _TEMPLATE_FIELDS
    return _CDR_PREFIX + _STATE_PACK(sec, nanosec, c[0], c[1], c[2], c[3], c[4], c[5],
                                     x0, xs, xc, xh, c[6], v0, vs, vc, vh, c[7],
                                     a0, as_, ac, ah, c[8], 0.0, 0.0, coil_current_a, 0.0)


def _general_state(data: bytes) -> JointTrajectory:
    try:
        return deserialize_message(data, JointTrajectory)
    except Exception as err:  # not a JointTrajectory at all
        msg = f"suspension/state of {len(data)} bytes cannot be deserialised: {err}"
        raise MessageError(msg) from err


def measurement_from_state_cdr(data: bytes, rate_hz: float | None = None) -> Measurement:
    """``measurement_from_state_msg(deserialize_message(data, JointTrajectory), rate_hz)``.

    The same Measurement to the last bit and the same MessageError for a malformed
    message (those take that general path).
    """
    if (_STRUCT and len(data) == _STATE_SIZE and data[0:2] == _CDR_LE
            and _CONSTANT_FMT.unpack_from(data) == _TEMPLATE_FIELDS):
        (sec, nanosec, x0, _xs, xc, _xh, v0, vs, _vc, _vh, a0, as_, _ac, ah,
         _e0, _e1, current, _e3) = values = _STATE_FMT.unpack_from(data, _STAMP)
        # a non-finite value makes the sum non-finite; so can an overflow of huge finite
        # values, which then takes the general path (the same result, just slower)
        if math.isfinite(sum(values)):
            return measurement_from_values(sec * _NS + nanosec, (x0, _xs, xc, _xh),
                                           (v0, vs, _vc, _vh), (a0, as_, _ac, ah), current,
                                           rate_hz)
    return measurement_from_state_msg(_general_state(data), rate_hz)


def end_of_run_to_cdr(stamp_ns: int) -> bytes:
    """Serialized end-of-run marker (:func:`~mreseat_msgs_py.conversions.end_of_run_to_msg`;
    once per run, so rclpy's serialization)."""
    return bytes(serialize_message(end_of_run_to_msg(stamp_ns)))


def is_end_of_run_cdr(data: bytes) -> bool:
    """True if ``data`` is the serialized end-of-run marker (never for a state of the fast
    layout, checked by its size first; undecodable bytes are not a marker)."""
    if len(data) == _STATE_SIZE:
        return False
    try:
        msg = deserialize_message(data, JointTrajectory)
    except Exception:  # not a JointTrajectory: the caller counts it as a bad message
        return False
    return is_end_of_run_msg(msg)


def current_to_cdr(current_a: float) -> bytes:
    """Serialized ``std_msgs/Float64`` carrying ``current_a`` [A] (12 bytes)."""
    if not _STRUCT:
        return bytes(serialize_message(Float64(data=float(current_a))))
    return b"\x00\x01\x00\x00" + _FLOAT64.pack(float(current_a))


def current_from_cdr(data: bytes) -> float:
    """:func:`~mreseat_msgs_py.conversions.current_from_msg` of serialized ``Float64``."""
    if _STRUCT and len(data) == 12 and data[0:2] == _CDR_LE:
        (value,) = _FLOAT64.unpack_from(data, _HEADER)
    else:
        try:
            value = deserialize_message(data, Float64).data
        except Exception as err:
            msg = f"coil current message of {len(data)} bytes cannot be deserialised: {err}"
            raise MessageError(msg) from err
    return current_from_msg(Float64(data=value)) if not math.isfinite(value) else value


_ACCEL_STAMP = struct.Struct("<iI")
_ACCEL_VALUES = struct.Struct("<6d")


@lru_cache(maxsize=16)
def _accel_frame(frame_id: str) -> bytes:
    """The bytes of ``header.frame_id`` and the padding before ``accel`` (constant per
    frame)."""
    text = frame_id.encode() + b"\x00"
    end = 8 + 4 + len(text)
    return struct.pack("<I", len(text)) + text + bytes(-end % 8)


def accel_to_cdr(stamp_ns: int, frame_id: str, accel_m_per_s2: float) -> bytes:
    """Serialized :func:`~mreseat_msgs_py.conversions.accel_to_msg`: the vertical
    acceleration [m/s^2] in ``accel.linear.z``, stamped ``stamp_ns`` [ns]."""
    if not _STRUCT:
        return bytes(serialize_message(accel_to_msg(stamp_ns, frame_id, accel_m_per_s2)))
    sec, nanosec = divmod(int(stamp_ns), _NS)
    return b"".join((b"\x00\x01\x00\x00", _ACCEL_STAMP.pack(sec, nanosec),
                     _accel_frame(frame_id),
                     _ACCEL_VALUES.pack(0.0, 0.0, float(accel_m_per_s2), 0.0, 0.0, 0.0)))


def _accel_problem() -> str:
    """Why :func:`accel_to_cdr`'s layout is not rclpy's ('' if it is)."""
    reference = accel_to_msg(1_500_000_007, "seat", -1.25)
    ours = b"".join((b"\x00\x01\x00\x00", _ACCEL_STAMP.pack(1, 500_000_007),
                     _accel_frame("seat"), _ACCEL_VALUES.pack(0.0, 0.0, -1.25, 0.0, 0.0, 0.0)))
    theirs = bytes(serialize_message(reference))
    try:
        back = deserialize_message(ours, AccelStamped)
    except Exception as err:
        return f"the packed AccelStamped does not deserialize: {err}"
    if len(theirs) != len(ours) or back != reference:
        return (f"serialized geometry_msgs/AccelStamped is {theirs.hex()}; expected the "
                f"{len(ours)}-byte little-endian CDR of this module")
    return ""


# --- floor/trajectory chunks ----------------------------------------------------------------

_FLOOR_PREFIX_END = 40  # payload: stamp 0-8, frame_id "world" 8-18, names 20-34, count 36


def _align(offset: int, n: int) -> int:
    return offset + (-offset) % n


@dataclass(frozen=True, slots=True)
class _FloorLayout:
    """Byte layout of a serialized ``n``-point floor chunk (buffer offsets, header included).

    ``constant_index``/``constant_value`` are the bytes with meaning that are not data
    (encapsulation, frame_id, joint name, counts); padding is left out (rclpy does not
    initialise it). Doubles are 8-aligned relative to the payload, so they sit at buffer
    offsets 4 (mod 8): ``positions``, ``velocities`` and ``accelerations`` index a float64
    view that starts at byte 4.
    """

    size: int  # bytes on the wire: header + content (what a publish of the message sends)
    serialized_size: int  # rclpy's serialize_message buffer: the content, then padding
    constant_index: NDArray[np.intp]
    constant_value: NDArray[np.uint8]
    positions: NDArray[np.intp]  # float64 view indices
    velocities: NDArray[np.intp]
    accelerations: NDArray[np.intp]
    sec: NDArray[np.intp]  # int32 view indices of time_from_start.sec
    nanosec: NDArray[np.intp]


@lru_cache(maxsize=16)
def _floor_layout(n: int) -> _FloorLayout:
    """Walk the XCDR1 rules for an ``n``-point chunk; check it against rclpy's bytes."""
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    from mreseat_msgs_py.topics import FLOOR_JOINT

    pos: list[int] = []
    vel: list[int] = []
    acc: list[int] = []
    sec: list[int] = []
    nsec: list[int] = []
    counts: list[int] = [36]  # payload offsets of the 4-byte counts that are not data
    off = _FLOOR_PREFIX_END
    for _ in range(n):
        for out in (pos, vel, acc):
            off = _align(off, 4)
            counts.append(off)
            off = _align(off + 4, 8)
            out.append(off)
            off += 8
        off = _align(off, 4)
        counts.append(off)  # effort: empty
        off += 4
        sec.append(off)
        nsec.append(off + 4)
        off += 8
    content_end = _HEADER + off
    # rclpy's serialization of a chunk with distinct values locates every field for sure
    msg = JointTrajectory()
    msg.header.frame_id = "world"
    msg.joint_names = [FLOOR_JOINT]
    for i in range(n):
        point = JointTrajectoryPoint()
        point.positions = [float(3 * i + 1)]
        point.velocities = [float(3 * i + 2)]
        point.accelerations = [float(3 * i + 3)]
        point.time_from_start.sec = i + 7
        point.time_from_start.nanosec = i + 11
        msg.points.append(point)
    ref = serialize_message(msg)
    as_f64 = np.frombuffer(ref, dtype="<f8", count=(len(ref) - _HEADER) // 8, offset=_HEADER)
    as_i32 = np.frombuffer(ref, dtype="<i4", count=len(ref) // 4)
    # payload offsets / 8 = indices of a float64 view that starts after the header
    pos_i, vel_i, acc_i = (np.asarray(v, dtype=np.intp) // 8 for v in (pos, vel, acc))
    sec_i = (np.asarray(sec, dtype=np.intp) + _HEADER) // 4
    nsec_i = (np.asarray(nsec, dtype=np.intp) + _HEADER) // 4
    k = np.arange(n)
    # rclpy's serialize_message buffer is its computed maximum (44 + 64 n bytes here): the
    # content, then padding. A published message goes on the wire with the content only
    # (48 + 56 n bytes), and strict readers (rosbags) reject the padded form, so that is what
    # floor_chunk_to_cdr returns; both lengths take the fast path.
    if (len(ref) < content_end or ref[0:2] != _CDR_LE
            or not np.array_equal(as_f64[pos_i], 3 * k + 1.0)
            or not np.array_equal(as_f64[vel_i], 3 * k + 2.0)
            or not np.array_equal(as_f64[acc_i], 3 * k + 3.0)
            or not np.array_equal(as_i32[sec_i], k + 7)
            or not np.array_equal(as_i32[nsec_i], k + 11)):
        msg_ = (f"serialized {n}-point floor/trajectory does not have the layout of this "
                f"module ({len(ref)} bytes, content expected to end at {content_end})")
        raise ParameterError(msg_)
    constant = [0, 1, *range(_HEADER + 8, _HEADER + 18), *range(_HEADER + 20, _HEADER + 34)]
    for c in counts:
        constant.extend(range(_HEADER + c, _HEADER + c + 4))
    constant_index = np.asarray(constant, dtype=np.intp)
    ref_u8 = np.frombuffer(ref, dtype=np.uint8)
    return _FloorLayout(content_end, len(ref), constant_index, ref_u8[constant_index].copy(),
                        pos_i, vel_i, acc_i, sec_i, nsec_i)


def floor_chunk_to_cdr(chunk: FloorChunk) -> bytes:
    """Serialized :func:`~mreseat_msgs_py.conversions.floor_chunk_to_msg` (padding zero).

    ``deserialize_message`` of the result equals ``floor_chunk_to_msg(chunk)``. On the
    ``"rclpy"`` :data:`WIRE_PATH` publish ``floor_chunk_to_msg(chunk)`` instead (this still
    raises ParameterError when the chunk's layout is not this module's).
    """
    n = len(chunk)
    if n == 0:
        msg = ("floor_chunk_to_cdr got a chunk of 0 samples; expected at least 1 (the "
               "end-of-record marker is a message with no points, stamped with the last sample)")
        raise ParameterError(msg)
    lay = _floor_layout(n)
    buf = np.zeros(_align(lay.size, 8) + 8, dtype=np.uint8)
    buf[lay.constant_index] = lay.constant_value
    f64 = buf[_HEADER:_HEADER + 8 * ((buf.size - _HEADER) // 8)].view("<f8")
    i32 = buf[: 4 * (buf.size // 4)].view("<i4")
    u32 = i32.view("<u4")
    start_ns = int(chunk.stamp_ns[0])
    sec, nanosec = divmod(start_ns, _NS)
    i32[1] = sec
    u32[2] = nanosec
    f64[lay.positions] = chunk.displacement_m
    f64[lay.velocities] = chunk.velocity_m_per_s
    f64[lay.accelerations] = chunk.accel_m_per_s2
    rel = np.asarray(chunk.stamp_ns, dtype=np.int64) - start_ns
    i32[lay.sec] = rel // _NS
    u32[lay.nanosec] = rel % _NS
    return buf[: lay.size].tobytes()


def floor_chunk_from_cdr(data: bytes) -> FloorChunk:
    """``floor_chunk_from_msg(deserialize_message(data, JointTrajectory))``.

    The same chunk to the last bit and the same MessageError for a malformed message
    (anything not in the layout above takes that general path).
    """
    return floor_message_from_cdr(data)[1]


def floor_message_from_cdr(data: bytes) -> tuple[int, FloorChunk]:
    """``(header.stamp [ns], chunk)`` of a serialized ``floor/trajectory`` message.

    The stamp matters for the end-of-record marker (no points), whose stamp is the last
    sample's. Errors as :func:`floor_chunk_from_cdr`.
    """
    if _STRUCT and len(data) >= _HEADER + _FLOOR_PREFIX_END and data[0:2] == _CDR_LE:
        (n,) = struct.unpack_from("<I", data, _HEADER + 36)
        # every point takes at least 56 bytes (the layout walk), so a count the data cannot
        # hold (garbage, another layout) never builds a layout (costly for a large count)
        most = (len(data) - _HEADER - _FLOOR_PREFIX_END) // 56
        try:
            lay = _floor_layout(n) if 0 <= n <= min(most, 100_000) else None
        except ParameterError:
            lay = None
        if lay is not None and len(data) in (lay.size, lay.serialized_size):
            u8 = np.frombuffer(data, dtype=np.uint8)
            if np.array_equal(u8[lay.constant_index], lay.constant_value):
                f64 = np.frombuffer(data, dtype="<f8", count=(len(data) - _HEADER) // 8,
                                    offset=_HEADER)
                i32 = np.frombuffer(data, dtype="<i4", count=len(data) // 4)
                sec0, nsec0 = struct.unpack_from("<iI", data, _HEADER)
                stamps = (sec0 * _NS + nsec0
                          + i32[lay.sec].astype(np.int64) * _NS
                          + i32[lay.nanosec].view("<u4").astype(np.int64))
                disp, velo, accel = (f64[lay.positions], f64[lay.velocities],
                                     f64[lay.accelerations])
                ordered = bool((np.diff(stamps) > 0).all())
                finite = bool(np.isfinite(disp).all() and np.isfinite(velo).all()
                              and np.isfinite(accel).all())
                if ordered and finite:
                    return sec0 * _NS + nsec0, FloorChunk(stamps, disp.copy(), velo.copy(),
                                                          accel.copy())
    try:
        msg = deserialize_message(data, JointTrajectory)
    except Exception as err:
        msg_ = f"floor/trajectory of {len(data)} bytes cannot be deserialised: {err}"
        raise MessageError(msg_) from err
    stamp = msg.header.stamp
    return int(stamp.sec) * _NS + int(stamp.nanosec), floor_chunk_from_msg(msg)


def _wire_path() -> tuple[WirePath, str]:
    """``("struct", "")`` when rclpy serializes in this module's layouts, else
    ``("rclpy", why not)``."""
    if _STATE_PROBLEM:
        return "rclpy", _STATE_PROBLEM
    reference = bytes(serialize_message(Float64(data=-1.5)))
    if reference != b"\x00\x01\x00\x00" + _FLOAT64.pack(-1.5):
        return "rclpy", (f"serialized std_msgs/Float64 is {reference.hex()}; expected the "
                         "12-byte little-endian CDR of this module")
    try:
        _floor_layout(1)
    except ParameterError as err:
        return "rclpy", str(err)
    if problem := _accel_problem():
        return "rclpy", problem
    return "struct", ""


_CHOICE = _wire_path()
WIRE_PATH: Final[WirePath] = _CHOICE[0]
"""The serialization in use, decided at import (see the module docstring)."""
WIRE_FALLBACK_REASON: Final[str] = _CHOICE[1]
"""Why :data:`WIRE_PATH` is ``"rclpy"`` ('' on ``"struct"``)."""
_STRUCT = WIRE_PATH == "struct"
