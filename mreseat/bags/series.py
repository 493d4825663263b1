"""One scalar field of one bag topic over time (:class:`Series`).

A *series* is e.g. ``linear_acceleration.z`` of a ``sensor_msgs/Imu`` topic,
``accel.linear.z`` of ``geometry_msgs/AccelStamped`` or ``data`` of ``std_msgs/Float64``. For
``trajectory_msgs/JointTrajectory`` topics (the graph's ``floor/trajectory`` and
``suspension/state``, :mod:`mreseat_msgs_py.topics`) the field is ``positions``,
``velocities``, ``accelerations`` or ``effort`` of one joint, and every point is one sample at
``header.stamp + time_from_start``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from mreseat.bags.reader import get_field, iter_messages, stamp_ns
from mreseat_core.errors import BagError, ParameterError
from mreseat_msgs_py.topics import FLOOR_TRAJECTORY, SUSPENSION_STATE

__all__ = ["TIME_SOURCES", "Series", "TimeSource", "read_series"]

TimeSource = Literal["auto", "header", "log"]
"""Sample time: ``header.stamp`` (``auto`` when the message has a header) or the log time."""
TIME_SOURCES: tuple[TimeSource, ...] = get_args(TimeSource)

_TRAJECTORY_TYPES = frozenset({FLOOR_TRAJECTORY.msg_type, SUSPENSION_STATE.msg_type})
"""Message types read point by point (the graph's JointTrajectory topics)."""
_TRAJECTORY_FIELDS = ("positions", "velocities", "accelerations", "effort")
"""The per-joint arrays of a ``trajectory_msgs/JointTrajectoryPoint``."""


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
        time_s: NDArray[np.float64] = (self.stamp_ns - self.stamp_ns[0]).astype(float) * 1e-9
        return time_s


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
        Topic name; a relative name matches any namespace (see
        :func:`~mreseat.bags.reader.find_topic`).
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
    ParameterError
        An unknown ``time_source``.
    """
    if time_source not in TIME_SOURCES:
        msg = f"time_source={time_source!r} is invalid; expected 'auto', 'header' or 'log'"
        raise ParameterError(msg)
    stamps: list[int] = []
    values: list[float] = []
    msg_type = ""
    for log_ns, msgtype, message in iter_messages(path, topic):
        msg_type = msgtype
        if msgtype in _TRAJECTORY_TYPES:
            _trajectory_samples(message, msgtype, field, joint, time_source, log_ns, stamps,
                                values)
            continue
        header = getattr(message, "header", None)
        if header is None:
            if time_source == "header":
                msg = f"time_source='header' but {msgtype} on {topic!r} has no header"
                raise BagError(msg)
            stamps.append(log_ns)
        else:
            stamps.append(log_ns if time_source == "log" else stamp_ns(header.stamp))
        values.append(get_field(message, field, msgtype))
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
    msgtype: str,
    field: str,
    joint: str | None,
    time_source: TimeSource,
    log_ns: int,
    stamps: list[int],
    values: list[float],
) -> None:
    """Append one sample per trajectory point of ``joint``'s ``field`` to stamps/values."""
    if field not in _TRAJECTORY_FIELDS:
        msg = f"field {field!r} is invalid for {msgtype}; expected {_TRAJECTORY_FIELDS}"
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
    base_ns = log_ns if time_source == "log" else stamp_ns(message.header.stamp)
    for point in message.points:
        array = getattr(point, field)
        if len(array) <= index:
            msg = f"trajectory point has {len(array)} {field}; expected > {index}"
            raise BagError(msg)
        stamps.append(base_ns + stamp_ns(point.time_from_start))
        values.append(float(array[index]))
