"""Paired ``*_to_msg`` / ``*_from_msg`` conversions between messages and library types.

This is the only place that knows message layouts (see :mod:`mreseat_msgs_py.topics` for the
contract). Every ``*_from_msg`` validates what it reads and raises
:class:`~mreseat_core.errors.MessageError` naming the bad field, so a node can count and
log a malformed message instead of crashing. Times are int nanoseconds here (the ROS boundary)
and float seconds in the libraries.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped
from numpy.typing import NDArray
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from mreseat_core.errors import MessageError, ParameterError
from mreseat_core.interfaces import Measurement, measurement_factory
from mreseat_msgs_py.topics import END_OF_RUN_FRAME, FLOOR_JOINT, STATE_JOINTS

__all__ = [
    "END_OF_RUN_FRAME",
    "FloorChunk",
    "SuspensionState",
    "accel_from_msg",
    "accel_to_msg",
    "clock_from_msg",
    "clock_to_msg",
    "current_from_msg",
    "current_limit_from_msg",
    "current_to_msg",
    "diagnostics_from_msg",
    "diagnostics_to_msg",
    "duration_to_ns",
    "end_of_run_to_msg",
    "fill_accel_msg",
    "fill_clock_msg",
    "floor_chunk_from_msg",
    "floor_chunk_to_msg",
    "is_end_of_run_msg",
    "measurement_from_state_msg",
    "measurement_from_values",
    "message_class",
    "ns_to_duration",
    "ns_to_time",
    "state_from_msg",
    "state_to_msg",
    "time_to_ns",
]

_NS = 1_000_000_000


def ns_to_time(stamp_ns: int) -> Time:
    """``builtin_interfaces/Time`` from int nanoseconds (>= 0)."""
    sec, nanosec = divmod(int(stamp_ns), _NS)
    return Time(sec=sec, nanosec=nanosec)


def time_to_ns(stamp: Time) -> int:
    """Int nanoseconds from a ``builtin_interfaces/Time``."""
    return int(stamp.sec) * _NS + int(stamp.nanosec)


def ns_to_duration(duration_ns: int) -> Duration:
    """``builtin_interfaces/Duration`` from int nanoseconds (>= 0)."""
    sec, nanosec = divmod(int(duration_ns), _NS)
    return Duration(sec=sec, nanosec=nanosec)


def duration_to_ns(duration: Duration) -> int:
    """Int nanoseconds from a ``builtin_interfaces/Duration``."""
    return int(duration.sec) * _NS + int(duration.nanosec)


def _finite(name: str, value: float, unit: str) -> float:
    value_f = float(value)
    if not math.isfinite(value_f):
        msg = f"{name}={value!r} is not finite; expected a finite value in {unit}"
        raise MessageError(msg)
    return value_f


# --- scalars -------------------------------------------------------------------------------


def current_to_msg(current_a: float, msg: Float64 | None = None) -> Float64:
    """``coil/current_cmd`` or ``coil/current`` message from a current [A] (fills ``msg``)."""
    if msg is None:
        return Float64(data=float(current_a))
    msg.data = float(current_a)
    return msg


def current_from_msg(msg: Float64) -> float:
    """Current [A] from a ``std_msgs/Float64``; raises MessageError if not finite.

    Range limiting (0..2 A) is the coil model's job, so an out-of-range value is returned as
    is and the receiver clamps and counts it.
    """
    return _finite("coil current data", msg.data, "A")


def current_limit_from_msg(msg: Float64) -> float:
    """A coil driver's declared current limit [A] (``coil/current_limit``) from a
    ``std_msgs/Float64``; raises MessageError unless finite and > 0 (a driver that accepts no
    current has nothing to declare; the message is built with :func:`current_to_msg`)."""
    limit_a = _finite("coil current limit data", msg.data, "A")
    if limit_a <= 0.0:
        msg_text = f"coil current limit data={limit_a!r} is invalid; expected a limit > 0 A"
        raise MessageError(msg_text)
    return limit_a


def clock_to_msg(stamp_ns: int) -> Clock:
    """``/clock`` message for simulated time ``stamp_ns`` [ns]."""
    return fill_clock_msg(Clock(), stamp_ns)


def fill_clock_msg(msg: Clock, stamp_ns: int) -> Clock:
    """Overwrite the time of a reused ``/clock`` message."""
    msg.clock.sec, msg.clock.nanosec = divmod(int(stamp_ns), _NS)
    return msg


def clock_from_msg(msg: Clock) -> int:
    """Simulated time [ns] from a ``/clock`` message."""
    return time_to_ns(msg.clock)


def accel_to_msg(stamp_ns: int, frame_id: str, accel_m_per_s2: float) -> AccelStamped:
    """``geometry_msgs/AccelStamped`` with the vertical acceleration in ``accel.linear.z``."""
    msg = AccelStamped()
    msg.header.frame_id = frame_id
    return fill_accel_msg(msg, stamp_ns, accel_m_per_s2)


def fill_accel_msg(msg: AccelStamped, stamp_ns: int, accel_m_per_s2: float) -> AccelStamped:
    """Overwrite stamp and ``accel.linear.z`` of a reused message (publishers reuse one)."""
    stamp = msg.header.stamp
    stamp.sec, stamp.nanosec = divmod(int(stamp_ns), _NS)
    msg.accel.linear.z = float(accel_m_per_s2)
    return msg


def accel_from_msg(msg: AccelStamped) -> tuple[int, float]:
    """``(stamp_ns, accel_m_per_s2)`` from an AccelStamped (vertical component)."""
    return time_to_ns(msg.header.stamp), _finite("accel.linear.z", msg.accel.linear.z, "m/s^2")


# --- floor trajectory ----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class FloorChunk:
    """Consecutive floor samples: times [ns] and base displacement/velocity/acceleration."""

    stamp_ns: NDArray[np.int64]
    displacement_m: NDArray[np.float64]
    velocity_m_per_s: NDArray[np.float64]
    accel_m_per_s2: NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.stamp_ns.size)


def floor_chunk_to_msg(chunk: FloorChunk) -> JointTrajectory:
    """``floor/trajectory`` message: one joint ``floor``, one point per sample."""
    msg = JointTrajectory()
    start_ns = int(chunk.stamp_ns[0])
    msg.header.stamp = ns_to_time(start_ns)
    msg.header.frame_id = "world"
    msg.joint_names = [FLOOR_JOINT]
    points = []
    for i in range(len(chunk)):
        point = JointTrajectoryPoint()
        point.positions = [float(chunk.displacement_m[i])]
        point.velocities = [float(chunk.velocity_m_per_s[i])]
        point.accelerations = [float(chunk.accel_m_per_s2[i])]
        point.time_from_start = ns_to_duration(int(chunk.stamp_ns[i]) - start_ns)
        points.append(point)
    msg.points = points
    return msg


def floor_chunk_from_msg(msg: JointTrajectory) -> FloorChunk:
    """FloorChunk from a ``floor/trajectory`` message; raises MessageError if malformed."""
    names = list(msg.joint_names)
    if FLOOR_JOINT not in names:
        err = f"floor/trajectory joint_names={names!r}; expected to contain {FLOOR_JOINT!r}"
        raise MessageError(err)
    j = names.index(FLOOR_JOINT)
    start_ns = time_to_ns(msg.header.stamp)
    n = len(msg.points)
    stamps = np.empty(n, dtype=np.int64)
    data = np.empty((3, n))
    for i, point in enumerate(msg.points):
        for row, (field, values) in enumerate(
            (
                ("positions", point.positions),
                ("velocities", point.velocities),
                ("accelerations", point.accelerations),
            )
        ):
            if len(values) <= j:
                err = (
                    f"floor/trajectory points[{i}].{field} has {len(values)} values; "
                    f"expected {len(names)}"
                )
                raise MessageError(err)
            data[row, i] = values[j]
        stamps[i] = start_ns + duration_to_ns(point.time_from_start)
    if not np.isfinite(data).all():
        err = "floor/trajectory contains a non-finite position, velocity or acceleration"
        raise MessageError(err)
    if n > 1 and not (np.diff(stamps) > 0).all():
        err = "floor/trajectory points are not in strictly increasing time order"
        raise MessageError(err)
    return FloorChunk(stamps, data[0], data[1], data[2])


# --- suspension state ----------------------------------------------------------------------


def measurement_from_values(
    stamp_ns: int,
    positions_m: tuple[float, float, float, float] | list[float],
    velocities_m_per_s: tuple[float, float, float, float] | list[float],
    accels_m_per_s2: tuple[float, float, float, float] | list[float],
    coil_current_a: float,
    rate_hz: float | None = None,
) -> Measurement:
    """The controller's view of one plant state (joints ``floor, seat, connector, head``).

    With the plant rate ``rate_hz`` [Hz] the time is ``k / rate_hz`` for the sample index
    ``k`` of the stamp, the value the offline simulation uses (``stamp_ns * 1e-9`` can
    differ from it in the last bit). The one place a :class:`Measurement` is built from a
    ``suspension/state`` message, whatever path parsed it.
    """
    x0, _xs, xc, _xh = positions_m
    v0, vs, _vc, _vh = velocities_m_per_s
    a0, as_, _ac, ah = accels_m_per_s2
    time_s = stamp_ns * 1e-9 if rate_hz is None else round(stamp_ns * rate_hz * 1e-9) / rate_hz
    # Measurement field order: time, head/seat/floor accel, seat/floor/relative velocity,
    # MRE deflection, coil current
    return _make_measurement(time_s, ah, as_, a0, vs, v0, vs - v0, xc - x0, coil_current_a)


_make_measurement = measurement_factory()


@dataclass(frozen=True, slots=True)
class SuspensionState:
    """Absolute vertical kinematics of the floor, seat, connector and head at one step.

    Arrays are ordered as :data:`mreseat_msgs_py.topics.STATE_JOINTS`.
    """

    stamp_ns: int
    positions_m: tuple[float, float, float, float]
    velocities_m_per_s: tuple[float, float, float, float]
    accels_m_per_s2: tuple[float, float, float, float]
    coil_current_a: float

    def measurement(self, rate_hz: float | None = None) -> Measurement:
        """The controller's view (:class:`mreseat_core.interfaces.Measurement`).

        With the plant rate ``rate_hz`` [Hz] the time is ``k / rate_hz`` for the sample index
        ``k`` of the stamp, the value the offline simulation uses (``stamp_ns * 1e-9`` can
        differ from it in the last bit).
        """
        return measurement_from_values(self.stamp_ns, self.positions_m, self.velocities_m_per_s,
                                       self.accels_m_per_s2, self.coil_current_a, rate_hz)


def state_to_msg(state: SuspensionState, msg: JointTrajectory | None = None) -> JointTrajectory:
    """``suspension/state`` message: one point; effort carries the coil current on connector.

    With ``msg`` (a message made by an earlier call) only the data fields are overwritten
    (a publisher reuses one message instead of building one per step).
    """
    if msg is None:
        msg = JointTrajectory()
        msg.header.frame_id = "world"
        msg.joint_names = list(STATE_JOINTS)
        msg.points = [JointTrajectoryPoint()]
    stamp = msg.header.stamp
    stamp.sec, stamp.nanosec = divmod(int(state.stamp_ns), _NS)
    point = msg.points[0]
    point.positions = state.positions_m
    point.velocities = state.velocities_m_per_s
    point.accelerations = state.accels_m_per_s2
    point.effort = (0.0, 0.0, state.coil_current_a, 0.0)
    return msg


def end_of_run_to_msg(stamp_ns: int) -> JointTrajectory:
    """The ``suspension/state`` end-of-run marker: ``frame_id`` :data:`END_OF_RUN_FRAME`, the
    state joints and **no point**, stamped with the time of the step that was not taken [ns].

    The plant publishes it once when its run ends, however it ends (``duration_s`` reached,
    a fault, a stop), so a controller can tell the end of a run from a silent plant (the
    ``floor/trajectory`` stream ends the same way: a message with no points).
    """
    msg = JointTrajectory()
    msg.header.frame_id = END_OF_RUN_FRAME
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(stamp_ns), _NS)
    msg.joint_names = list(STATE_JOINTS)
    return msg


def is_end_of_run_msg(msg: JointTrajectory) -> bool:
    """True for the end-of-run marker of :func:`end_of_run_to_msg` (its ``frame_id``, the
    state joints, no point): an explicit signal, so an empty or truncated state is a bad
    message, never an end (a forged marker can only command the fail-safe 0 A)."""
    return (msg.header.frame_id == END_OF_RUN_FRAME and len(msg.points) == 0
            and list(msg.joint_names) == list(STATE_JOINTS))


def state_from_msg(msg: JointTrajectory) -> SuspensionState:
    """SuspensionState from a ``suspension/state`` message; raises MessageError if malformed."""
    names = list(msg.joint_names)
    if names != list(STATE_JOINTS):
        err = f"suspension/state joint_names={names!r}; expected {list(STATE_JOINTS)!r}"
        raise MessageError(err)
    if len(msg.points) != 1:
        err = f"suspension/state has {len(msg.points)} points; expected exactly 1"
        raise MessageError(err)
    point = msg.points[0]
    arrays: list[tuple[float, float, float, float]] = []
    isfinite = math.isfinite
    for field in ("positions", "velocities", "accelerations", "effort"):
        vals = tuple(getattr(point, field).tolist())
        if len(vals) != len(STATE_JOINTS):
            err = (
                f"suspension/state {field} has {len(vals)} values; "
                f"expected {len(STATE_JOINTS)}"
            )
            raise MessageError(err)
        if not all(map(isfinite, vals)):
            err = f"suspension/state {field}={list(vals)!r} contains a non-finite value"
            raise MessageError(err)
        arrays.append(vals)
    return SuspensionState(
        stamp_ns=time_to_ns(msg.header.stamp),
        positions_m=arrays[0],
        velocities_m_per_s=arrays[1],
        accels_m_per_s2=arrays[2],
        coil_current_a=arrays[3][STATE_JOINTS.index("connector")],
    )


_STATE_JOINT_LIST = list(STATE_JOINTS)
_CONNECTOR = STATE_JOINTS.index("connector")


def measurement_from_state_msg(msg: JointTrajectory, rate_hz: float | None = None
                               ) -> Measurement:
    """``state_from_msg(msg).measurement(rate_hz)`` in one pass (the controller node's path).

    The same checks and the same values to the last bit (``tests/test_msgs_contract.py``),
    without the intermediate :class:`SuspensionState`. A malformed message raises the
    :class:`~mreseat_core.errors.MessageError` of :func:`state_from_msg`.
    """
    points = msg.points
    if len(points) == 1 and msg.joint_names == _STATE_JOINT_LIST:
        point = points[0]
        pos = point.positions.tolist()
        vel = point.velocities.tolist()
        acc = point.accelerations.tolist()
        eff = point.effort.tolist()
        if (len(pos) == 4 and len(vel) == 4 and len(acc) == 4 and len(eff) == 4
                and all(map(math.isfinite, pos + vel + acc + eff))):
            stamp = msg.header.stamp
            stamp_ns = int(stamp.sec) * _NS + int(stamp.nanosec)
            return measurement_from_values(stamp_ns, pos, vel, acc, eff[_CONNECTOR], rate_hz)
    # Malformed (or an unusual but valid container type): the reference path, which
    # raises the detailed error or converts the message.
    return state_from_msg(msg).measurement(rate_hz)


# --- diagnostics ---------------------------------------------------------------------------

_LEVELS = {
    "ok": DiagnosticStatus.OK,
    "warn": DiagnosticStatus.WARN,
    "error": DiagnosticStatus.ERROR,
}


def diagnostics_to_msg(
    stamp_ns: int,
    name: str,
    values: Mapping[str, float | int | str],
    *,
    level: str = "ok",
    message: str = "",
    hardware_id: str = "mreseat",
) -> DiagnosticArray:
    """``/diagnostics`` message with one status: ``values`` as key/value strings."""
    status = DiagnosticStatus()
    status.level = _LEVELS[level]
    status.name = name
    status.message = message
    status.hardware_id = hardware_id
    status.values = [KeyValue(key=str(k), value=str(v)) for k, v in values.items()]
    array = DiagnosticArray()
    array.header.stamp = ns_to_time(stamp_ns)
    array.status = [status]
    return array


def diagnostics_from_msg(msg: DiagnosticArray) -> dict[str, dict[str, str]]:
    """``{status name: {key: value}}`` from a ``/diagnostics`` message."""
    return {s.name: {kv.key: kv.value for kv in s.values} for s in msg.status}


def message_class(msg_type: str) -> type[Any]:
    """The Python message class of ``pkg/msg/Type`` (raises ParameterError if unknown)."""
    parts = msg_type.split("/")
    if len(parts) != 3 or parts[1] != "msg":
        msg = f"msg_type={msg_type!r} is invalid; expected 'pkg/msg/Type'"
        raise ParameterError(msg)
    try:
        cls = getattr(importlib.import_module(f"{parts[0]}.msg"), parts[2])
    except (ImportError, AttributeError) as err:
        msg = f"message type {msg_type!r} is not installed: {err}"
        raise ParameterError(msg) from err
    if not isinstance(cls, type):
        msg = f"msg_type={msg_type!r} names a {type(cls).__name__}, not a message class"
        raise ParameterError(msg)
    return cls
