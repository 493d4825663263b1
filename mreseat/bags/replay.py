"""Replaying a recorded floor input: where it comes from (:class:`ReplayConfig`) and loading it.

The excitation node's ``source=bag`` mode builds a :class:`ReplayConfig` from its parameters
and calls :func:`load_floor`. A bag recorded from the graph carries the floor motion on
``floor/trajectory`` (:data:`mreseat_msgs_py.topics.FLOOR_TRAJECTORY`) and replays exactly;
any other bag gives an acceleration topic that is integrated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from mreseat.bags.reader import DEFAULT_ACCEL_FIELDS, iter_messages
from mreseat.bags.resampling import resample
from mreseat.bags.series import TimeSource, read_series
from mreseat_core.errors import BagError, ParameterError
from mreseat_msgs_py.topics import FLOOR_ACCEL, FLOOR_JOINT, FLOOR_TRAJECTORY

if TYPE_CHECKING:
    from mreseat_plant.excitation.profiles import FloorExcitation

__all__ = ["ReplayConfig", "load_floor", "load_floor_acceleration"]


@dataclass(frozen=True, slots=True)
class ReplayConfig:
    """Where a floor record comes from and how it is played (excitation node ``source=bag``).

    Attributes
    ----------
    path : str
        rosbag2 directory or ``.mcap`` file.
    topic : str
        Topic of the floor signal (default the graph's ``floor/accel``, any namespace).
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
    topic: str = FLOOR_ACCEL.name
    field: str = DEFAULT_ACCEL_FIELDS[FLOOR_ACCEL.msg_type]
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


def load_floor(config: ReplayConfig, fs_hz: float,
               duration_s: float | None = None) -> FloorExcitation:
    """A floor excitation (:class:`~mreseat_plant.excitation.profiles.FloorExcitation`) from a bag.

    A ``floor/trajectory`` topic (``trajectory_msgs/JointTrajectory``, joint ``floor``)
    carries displacement, velocity and acceleration: the three are resampled as they are, so
    a bag recorded from the graph replays the floor input exactly. Any other topic carries
    the acceleration only (``config.field``), which is integrated without drift by
    :func:`~mreseat_plant.excitation.profiles.from_acceleration` (a 0.5 Hz high-pass).

    Raises
    ------
    BagError
        The topic has no messages (or the bag, topic or field is missing).
    """
    from mreseat_plant.excitation.profiles import FloorExcitation, from_acceleration

    first = next(iter_messages(config.path, config.topic), None)
    if first is None:
        msg = f"topic {config.topic!r} of bag {config.path!r} has no messages"
        raise BagError(msg)
    if first[1] == FLOOR_TRAJECTORY.msg_type:
        accel, velocity, displacement = (
            resample(
                read_series(config.path, config.topic, name, joint=FLOOR_JOINT,
                            time_source=config.time_source),
                fs_hz,
                duration_s=duration_s,
                start_offset_s=config.start_offset_s,
                playback_rate=config.playback_rate,
                loop=config.loop,
            ) * config.scale
            for name in ("accelerations", "velocities", "positions")
        )
        return FloorExcitation("bag", float(fs_hz), accel, velocity, displacement)
    accel = load_floor_acceleration(config, fs_hz, duration_s)
    return from_acceleration(accel, fs_hz, name="bag")
