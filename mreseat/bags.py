"""Reading floor records and graph recordings from bags, without ROS.

Reads rosbag2 bag directories (MCAP or sqlite3 storage, ``metadata.yaml``) and bare ``.mcap``
files through :class:`rosbags.highlevel.AnyReader` with the ROS 2 Jazzy typestore, so bags
written by ``ros2 bag record``, by ``rosbags``, by Foxglove or by the mreseat recorder all work.

A *series* is one scalar field of one topic over time, e.g. ``linear_acceleration.z`` of a
``sensor_msgs/Imu`` topic, ``accel.linear.z`` of ``geometry_msgs/AccelStamped`` or ``data`` of
``std_msgs/Float64``. For ``trajectory_msgs/JointTrajectory`` topics (the graph's
``floor/trajectory`` and ``suspension/state``) the field is ``positions``, ``velocities``,
``accelerations`` or ``effort`` of one joint, and every point is one sample at
``header.stamp + time_from_start``.

Times are int nanoseconds at this boundary and float seconds after :func:`resample`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import BagError, ParameterError

__all__ = [
    "Recording",
    "ReplayConfig",
    "Series",
    "bag_info",
    "find_topic",
    "iter_messages",
    "load_floor",
    "load_floor_acceleration",
    "read_recording",
    "read_series",
    "resample",
]

TimeSource = Literal["auto", "header", "log"]
_TRAJECTORY_FIELDS = ("positions", "velocities", "accelerations", "effort")
_TRAJECTORY_TYPE = "trajectory_msgs/msg/JointTrajectory"


def _typestore() -> Any:
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def _open(path: str | Path) -> Any:
    """An opened-on-enter AnyReader for ``path``; foreign errors become :class:`BagError`."""
    from rosbags.highlevel import AnyReader

    bag = Path(path)
    if not bag.exists():
        msg = f"bag {str(bag)!r} does not exist; expected a rosbag2 directory or a .mcap file"
        raise BagError(msg)
    try:
        return AnyReader([bag], default_typestore=_typestore())
    except Exception as err:
        msg = f"cannot open bag {str(bag)!r}: {err}"
        raise BagError(msg) from err


def find_topic(topics: list[str], name: str) -> str:
    """Resolve ``name`` against the bag's topic list.

    An exact match wins; otherwise a relative name (``floor/accel``) matches a unique topic
    ending in ``/floor/accel`` (any namespace).
    """
    if name in topics:
        return name
    if not name.startswith("/") and f"/{name}" in topics:
        return f"/{name}"
    suffix = "/" + name.lstrip("/")
    matches = [t for t in topics if t.endswith(suffix)]
    if len(matches) == 1:
        return matches[0]
    if not matches:
        msg = f"topic {name!r} is not in the bag; it has {sorted(topics)}"
    else:
        msg = f"topic {name!r} is ambiguous in the bag; it matches {sorted(matches)}"
    raise BagError(msg)


def iter_messages(path: str | Path, topic: str) -> Iterator[tuple[int, str, Any]]:
    """Yield ``(log_time_ns, msgtype, message)`` of ``topic`` in log-time order."""
    reader = _open(path)
    try:
        with reader:
            name = find_topic([c.topic for c in reader.connections], topic)
            conns = [c for c in reader.connections if c.topic == name]
            for conn, log_ns, raw in reader.messages(connections=conns):
                try:
                    message = reader.deserialize(raw, conn.msgtype)
                except Exception as err:
                    msg = f"cannot decode a {conn.msgtype} message on {name!r}: {err}"
                    raise BagError(msg) from err
                yield int(log_ns), conn.msgtype, message
    except BagError:
        raise
    except Exception as err:
        msg = f"cannot read bag {str(path)!r}: {err}"
        raise BagError(msg) from err


def _get_field(message: Any, field: str, msgtype: str) -> float:
    value: Any = message
    for part in field.split("."):
        try:
            value = value[int(part)] if part.isdigit() else getattr(value, part)
        except (AttributeError, IndexError, TypeError):
            msg = f"field {field!r} does not exist in {msgtype} (failed at {part!r})"
            raise BagError(msg) from None
    try:
        return float(value)
    except (TypeError, ValueError):
        msg = f"field {field!r} of {msgtype} is not a number (got {type(value).__name__})"
        raise BagError(msg) from None


def _stamp_ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


@dataclass(frozen=True, slots=True)
class Series:
    """One scalar field of one topic: sample times [ns] and values."""

    stamp_ns: NDArray[np.int64]
    values: NDArray[np.float64]
    topic: str
    field: str
    msg_type: str

    @property
    def time_s(self) -> NDArray[np.float64]:
        """Sample times relative to the first sample [s]."""
        return (self.stamp_ns - self.stamp_ns[0]).astype(float) * 1e-9


def read_series(
    path: str | Path,
    topic: str,
    field: str,
    *,
    joint: str | None = None,
    time_source: TimeSource = "auto",
) -> Series:
    """Read one scalar field of one topic of a bag.

    Parameters
    ----------
    path : str or Path
        rosbag2 directory (MCAP or sqlite3) or bare ``.mcap`` file.
    topic : str
        Topic name; a relative name matches any namespace (see :func:`find_topic`).
    field : str
        Dotted field path (``linear_acceleration.z``, ``accel.linear.z``, ``data``; integer
        parts index arrays). For JointTrajectory topics: ``positions``, ``velocities``,
        ``accelerations`` or ``effort`` of ``joint``.
    joint : str, optional
        Joint of a JointTrajectory topic (default: the first joint).
    time_source : {"auto", "header", "log"}
        Sample time: ``header.stamp`` (``auto`` uses it when the message has a header), or the
        bag's log (receive) time.

    Returns
    -------
    Series
        Samples sorted by time; duplicate times keep the last sample.

    Raises
    ------
    BagError
        Missing bag, topic or field, undecodable message, or no samples.
    """
    if time_source not in ("auto", "header", "log"):
        msg = f"time_source={time_source!r} is invalid; expected 'auto', 'header' or 'log'"
        raise ParameterError(msg)
    stamps: list[int] = []
    values: list[float] = []
    msg_type = ""
    for log_ns, msgtype, message in iter_messages(path, topic):
        msg_type = msgtype
        if msgtype == _TRAJECTORY_TYPE:
            _trajectory_samples(message, field, joint, time_source, log_ns, stamps, values)
            continue
        header = getattr(message, "header", None)
        if time_source == "header" and header is None:
            msg = f"time_source='header' but {msgtype} on {topic!r} has no header"
            raise BagError(msg)
        use_header = header is not None and time_source != "log"
        stamps.append(_stamp_ns(header.stamp) if use_header else log_ns)
        values.append(_get_field(message, field, msgtype))
    if not values:
        msg = f"topic {topic!r} of bag {str(path)!r} has no messages"
        raise BagError(msg)
    stamp_arr = np.asarray(stamps, dtype=np.int64)
    value_arr = np.asarray(values, dtype=float)
    order = np.argsort(stamp_arr, kind="stable")
    stamp_arr, value_arr = stamp_arr[order], value_arr[order]
    keep = np.append(np.diff(stamp_arr) != 0, True)
    return Series(stamp_arr[keep], value_arr[keep], topic, field, msg_type)


def _trajectory_samples(
    message: Any,
    field: str,
    joint: str | None,
    time_source: TimeSource,
    log_ns: int,
    stamps: list[int],
    values: list[float],
) -> None:
    if field not in _TRAJECTORY_FIELDS:
        msg = f"field {field!r} is invalid for {_TRAJECTORY_TYPE}; expected {_TRAJECTORY_FIELDS}"
        raise BagError(msg)
    names = list(message.joint_names)
    if not names:
        return
    index = 0
    if joint is not None:
        if joint not in names:
            msg = f"joint {joint!r} is not in the trajectory; it has {names}"
            raise BagError(msg)
        index = names.index(joint)
    base_ns = log_ns if time_source == "log" else _stamp_ns(message.header.stamp)
    for point in message.points:
        array = getattr(point, field)
        if len(array) <= index:
            msg = f"trajectory point has {len(array)} {field}; expected > {index}"
            raise BagError(msg)
        stamps.append(base_ns + _stamp_ns(point.time_from_start))
        values.append(float(array[index]))


def resample(
    series: Series,
    fs_hz: float,
    *,
    duration_s: float | None = None,
    start_offset_s: float = 0.0,
    playback_rate: float = 1.0,
    loop: bool = False,
) -> NDArray[np.float64]:
    """Resample a series onto the uniform plant grid ``t_k = k / fs_hz``.

    Sample ``k`` is the series at source time ``start_offset_s + playback_rate * t_k``
    (relative to its first sample), by linear interpolation; a source sample exactly on that
    time is returned exactly (the arithmetic is done in integer nanoseconds), so a bag recorded
    at the plant rate replays bit for bit.

    Parameters
    ----------
    series : Series
        The samples (at least two, strictly increasing times).
    fs_hz : float
        Plant rate [Hz].
    duration_s : float, optional
        Output length [s] (``round(duration_s * fs_hz)`` samples); default: as much of the
        record as fits after the offset.
    start_offset_s : float
        Where in the record to start [s], >= 0.
    playback_rate : float
        Record seconds per output second (> 0): 2.0 plays twice as fast.
    loop : bool
        Wrap around at the end of the record (period = record span + one sample interval).

    Raises
    ------
    ParameterError
        Bad rate, offset or duration, or a duration longer than the record without ``loop``.
    """
    fs_hz = float(fs_hz)
    if not math.isfinite(fs_hz) or fs_hz <= 0.0:
        msg = f"fs_hz={fs_hz!r} is out of range; expected a finite value > 0 Hz"
        raise ParameterError(msg)
    if not math.isfinite(playback_rate) or playback_rate <= 0.0:
        msg = f"playback_rate={playback_rate!r} is out of range; expected a finite value > 0"
        raise ParameterError(msg)
    if not math.isfinite(start_offset_s) or start_offset_s < 0.0:
        msg = f"start_offset_s={start_offset_s!r} is out of range; expected a value >= 0 s"
        raise ParameterError(msg)
    rel_ns = series.stamp_ns - series.stamp_ns[0]
    if rel_ns.size < 2:
        msg = f"topic {series.topic!r} has {rel_ns.size} sample(s); expected at least 2"
        raise ParameterError(msg)
    span_ns = int(rel_ns[-1])
    offset_ns = round(start_offset_s * 1e9)
    values = series.values
    if loop:
        step_ns = int(np.median(np.diff(rel_ns)))
        period_ns = span_ns + step_ns
        rel_ns = np.append(rel_ns, period_ns)
        values = np.append(values, values[0])
    if duration_s is None:
        if loop:
            msg = "duration_s is required with loop=True (a looped record has no end)"
            raise ParameterError(msg)
        n = math.floor((span_ns - offset_ns) / playback_rate * fs_hz * 1e-9 + 1e-9) + 1
    else:
        if not math.isfinite(duration_s) or duration_s <= 0.0:
            msg = f"duration_s={duration_s!r} is out of range; expected a finite value > 0 s"
            raise ParameterError(msg)
        n = round(duration_s * fs_hz)
    if n < 1 or offset_ns > span_ns:
        msg = (
            f"start_offset_s={start_offset_s!r} is beyond the record of topic "
            f"{series.topic!r} ({span_ns * 1e-9:.6g} s long)"
        )
        raise ParameterError(msg)
    k = np.arange(n, dtype=np.int64)
    if playback_rate == 1.0 and (1e9 / fs_hz).is_integer():
        src_ns = offset_ns + k * int(1e9 / fs_hz)
    else:
        src_ns = offset_ns + np.round(k * (playback_rate * 1e9 / fs_hz)).astype(np.int64)
    if loop:
        src_ns = src_ns % period_ns
    elif src_ns[-1] > span_ns:
        msg = (
            f"duration_s={duration_s!r} needs {(src_ns[-1] - offset_ns) * 1e-9:.6g} s of record "
            f"from start_offset_s={start_offset_s!r}, but topic {series.topic!r} is "
            f"{span_ns * 1e-9:.6g} s long; shorten it or set loop"
        )
        raise ParameterError(msg)
    right = np.clip(np.searchsorted(rel_ns, src_ns, side="left"), 1, rel_ns.size - 1)
    left = right - 1
    exact = rel_ns[right] == src_ns
    frac = (src_ns - rel_ns[left]).astype(float) / (rel_ns[right] - rel_ns[left]).astype(float)
    out = values[left] + frac * (values[right] - values[left])
    out[exact] = values[right][exact]
    out[src_ns == rel_ns[left]] = values[left][src_ns == rel_ns[left]]
    return out


@dataclass(frozen=True, slots=True)
class ReplayConfig:
    """Where a floor record comes from and how it is played (excitation node ``source=bag``).

    Attributes
    ----------
    path : str
        rosbag2 directory or ``.mcap`` file.
    topic : str
        Topic of the floor signal (default ``floor/accel``, any namespace).
    field : str
        Scalar field (``accel.linear.z`` default; ``linear_acceleration.z`` for Imu, ``data``
        for Float64; ``accelerations`` for JointTrajectory).
    time_source : {"auto", "header", "log"}
        Sample times from the header stamp or the bag log time.
    start_offset_s : float
        Seconds of record to skip [s].
    playback_rate : float
        Record seconds per simulated second.
    loop : bool
        Repeat the record to fill ``duration_s``.
    scale : float
        Factor applied to the values (e.g. 9.80665 for a record in g).
    """

    path: str
    topic: str = "floor/accel"
    field: str = "accel.linear.z"
    time_source: TimeSource = "auto"
    start_offset_s: float = 0.0
    playback_rate: float = 1.0
    loop: bool = False
    scale: float = 1.0

    def __post_init__(self) -> None:
        if not self.path:
            msg = "path='' is invalid; expected a rosbag2 directory or a .mcap file"
            raise ParameterError(msg)
        if not math.isfinite(self.scale) or self.scale == 0.0:
            msg = f"scale={self.scale!r} is out of range; expected a finite non-zero factor"
            raise ParameterError(msg)


def load_floor_acceleration(
    config: ReplayConfig, fs_hz: float, duration_s: float | None = None
) -> NDArray[np.float64]:
    """Floor acceleration [m/s^2] from a bag, resampled to ``fs_hz`` (see :func:`resample`)."""
    series = read_series(config.path, config.topic, config.field, time_source=config.time_source)
    accel = resample(
        series,
        fs_hz,
        duration_s=duration_s,
        start_offset_s=config.start_offset_s,
        playback_rate=config.playback_rate,
        loop=config.loop,
    )
    return accel * config.scale if config.scale != 1.0 else accel


def bag_info(path: str | Path) -> dict[str, Any]:
    """Topics, types, message counts and duration of a bag (for ``mreseat bag info``)."""
    reader = _open(path)
    try:
        with reader:
            topics = {
                c.topic: {"type": c.msgtype, "count": int(c.msgcount)} for c in reader.connections
            }
            duration_ns = int(reader.duration) if reader.message_count else 0
            return {
                "path": str(path),
                "message_count": int(reader.message_count),
                "duration_s": duration_ns * 1e-9,
                "start_time_ns": int(reader.start_time) if reader.message_count else 0,
                "topics": topics,
            }
    except Exception as err:
        msg = f"cannot read bag {str(path)!r}: {err}"
        raise BagError(msg) from err


@dataclass(frozen=True, slots=True)
class Recording:
    """A recorded graph run as arrays (from ``suspension/state`` and the coil topics).

    All arrays are per plant step; ``command_current_a`` and ``measured_current_a`` are in
    publication order (one per step in lock-step mode).
    """

    time_s: NDArray[np.float64]
    floor_accel_m_per_s2: NDArray[np.float64]
    seat_accel_m_per_s2: NDArray[np.float64]
    head_accel_m_per_s2: NDArray[np.float64]
    floor_velocity_m_per_s: NDArray[np.float64]
    seat_velocity_m_per_s: NDArray[np.float64]
    relative_velocity_m_per_s: NDArray[np.float64]
    mre_deflection_m: NDArray[np.float64]
    coil_current_a: NDArray[np.float64]
    """Measured coil current that acted during each step (``suspension/state`` effort)."""
    command_current_a: NDArray[np.float64]
    measured_current_a: NDArray[np.float64]
    stamp_ns: NDArray[np.int64]
    """Step stamps [ns] (``time_s`` is ``stamp_ns * 1e-9``)."""

    @property
    def fs_hz(self) -> float:
        """Plant rate [Hz] from the median step."""
        return float(1e9 / np.median(np.diff(self.stamp_ns)))


def read_recording(
    path: str | Path,
    *,
    command_topic: str = "coil/current_cmd",
    current_topic: str = "coil/current",
) -> Recording:
    """Read a bag recorded from the graph back into arrays (for the ISO 2631 summary).

    ``command_topic``/``current_topic`` name the coil topics when they were remapped (a real
    driver's topics); missing coil topics give empty arrays.

    Raises
    ------
    BagError
        If the bag lacks ``suspension/state``.
    """
    stamps: list[int] = []
    rows: list[tuple[float, ...]] = []
    for _, _, message in iter_messages(path, "suspension/state"):
        names = list(message.joint_names)
        point = message.points[0]
        f, s, c, h = (names.index(j) for j in ("floor", "seat", "connector", "head"))
        pos, vel, acc = point.positions, point.velocities, point.accelerations
        effort = point.effort
        stamps.append(_stamp_ns(message.header.stamp))
        rows.append(
            (
                float(acc[f]),
                float(acc[s]),
                float(acc[h]),
                float(vel[f]),
                float(vel[s]),
                float(vel[s]) - float(vel[f]),
                float(pos[c]) - float(pos[f]),
                float(effort[c]) if len(effort) > c else math.nan,
            )
        )
    if not rows:
        msg = f"bag {str(path)!r} has no suspension/state messages"
        raise BagError(msg)
    order = np.argsort(np.asarray(stamps), kind="stable")
    table = np.asarray(rows, dtype=float)[order]
    stamp_arr = np.asarray(stamps, dtype=np.int64)[order]

    def scalar(topic: str) -> NDArray[np.float64]:
        try:
            return np.asarray([float(m.data) for _, _, m in iter_messages(path, topic)])
        except BagError:
            return np.zeros(0)

    return Recording(
        time_s=stamp_arr.astype(float) * 1e-9,
        floor_accel_m_per_s2=table[:, 0],
        seat_accel_m_per_s2=table[:, 1],
        head_accel_m_per_s2=table[:, 2],
        floor_velocity_m_per_s=table[:, 3],
        seat_velocity_m_per_s=table[:, 4],
        relative_velocity_m_per_s=table[:, 5],
        mre_deflection_m=table[:, 6],
        coil_current_a=table[:, 7],
        command_current_a=scalar(command_topic),
        measured_current_a=scalar(current_topic),
        stamp_ns=stamp_arr,
    )


def load_floor(config: ReplayConfig, fs_hz: float, duration_s: float | None = None) -> Any:
    """A floor excitation (:class:`~mreseat_plant.excitation.profiles.FloorExcitation`) from a bag.

    A ``trajectory_msgs/JointTrajectory`` topic (the graph's ``floor/trajectory``) carries
    displacement, velocity and acceleration: the three are resampled as they are, so a bag
    recorded from the graph replays the floor input exactly. Any other topic carries the
    acceleration only (``config.field``), which is integrated without drift by
    :func:`~mreseat_plant.excitation.profiles.from_acceleration` (a 0.5 Hz high-pass).
    """
    from mreseat_plant.excitation.profiles import FloorExcitation, from_acceleration

    first = next(iter_messages(config.path, config.topic), None)
    if first is None:
        msg = f"topic {config.topic!r} of bag {config.path!r} has no messages"
        raise BagError(msg)
    kwargs: dict[str, Any] = {
        "duration_s": duration_s,
        "start_offset_s": config.start_offset_s,
        "playback_rate": config.playback_rate,
        "loop": config.loop,
    }
    if first[1] == _TRAJECTORY_TYPE:
        columns = [
            resample(
                read_series(config.path, config.topic, name, joint="floor",
                            time_source=config.time_source),
                fs_hz,
                **kwargs,
            ) * config.scale
            for name in ("accelerations", "velocities", "positions")
        ]
        return FloorExcitation("bag", float(fs_hz), *columns)
    accel = load_floor_acceleration(config, fs_hz, duration_s)
    return from_acceleration(accel, fs_hz, name="bag")
