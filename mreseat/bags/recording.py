"""A bag recorded from the node graph, decoded into arrays (:class:`Recording`).

The decoder follows the topic contract of :mod:`mreseat_msgs_py.topics`: one
``suspension/state`` JointTrajectory per plant step (joints ``STATE_JOINTS``: floor, seat,
connector, head; one point with absolute positions, velocities, accelerations and the
measured coil current as the connector's effort), and the coil topics ``coil/current_cmd``
and ``coil/current`` (``std_msgs/Float64``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mreseat.bags.reader import iter_topics, stamp_ns
from mreseat_core.errors import BagError
from mreseat_msgs_py.topics import (
    COIL_CURRENT,
    COIL_CURRENT_CMD,
    END_OF_RUN_FRAME,
    STATE_JOINTS,
    SUSPENSION_STATE,
)

__all__ = ["Recording", "read_recording"]

_FLOOR, _SEAT, _CONNECTOR, _HEAD = STATE_JOINTS
"""The contract's joint names of ``suspension/state``, in its documented order."""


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


class _StateDecoder:
    """``suspension/state`` messages to table rows, checked against the topic contract.

    A row is floor/seat/head acceleration, floor/seat/relative velocity, MRE deflection and
    the measured coil current. The joint indices are looked up once per distinct
    ``joint_names`` list (every message of a recording has the same one).
    """

    def __init__(self, topic: str) -> None:
        self.topic = topic
        self._names: list[str] | None = None
        self._index = (0, 0, 0, 0)

    def _indices(self, names: list[str]) -> tuple[int, int, int, int]:
        if names != self._names:
            if any(j not in names for j in STATE_JOINTS):
                msg = (f"{self.topic!r} message has joints {names}; expected "
                       f"{list(STATE_JOINTS)}")
                raise BagError(msg)
            self._names = names
            self._index = (names.index(_FLOOR), names.index(_SEAT), names.index(_CONNECTOR),
                           names.index(_HEAD))
        return self._index

    def row(self, message: Any, msgtype: str) -> tuple[float, ...]:
        """One step of ``message`` (raises :class:`BagError` if it breaks the contract)."""
        if msgtype != SUSPENSION_STATE.msg_type:
            msg = f"{self.topic!r} carries {msgtype}; expected {SUSPENSION_STATE.msg_type}"
            raise BagError(msg)
        f, s, c, h = self._indices(list(message.joint_names))
        if not message.points:
            msg = f"{self.topic!r} message has no points; expected one"
            raise BagError(msg)
        point = message.points[0]
        pos, vel, acc = point.positions, point.velocities, point.accelerations
        effort = point.effort
        return (
            float(acc[f]),
            float(acc[s]),
            float(acc[h]),
            float(vel[f]),
            float(vel[s]),
            float(vel[s]) - float(vel[f]),
            float(pos[c]) - float(pos[f]),
            float(effort[c]) if len(effort) > c else math.nan,
        )


def read_recording(
    path: str | Path,
    *,
    command_topic: str = COIL_CURRENT_CMD.name,
    current_topic: str = COIL_CURRENT.name,
) -> Recording:
    """Read a bag recorded from the graph back into arrays (for the ISO 2631 summary).

    ``command_topic``/``current_topic`` name the coil topics when they were remapped (a real
    driver's topics); missing coil topics give empty arrays. The bag is read in one pass.

    Raises
    ------
    BagError
        If the bag lacks ``suspension/state`` or a message of it breaks the contract.
    """
    topic = SUSPENSION_STATE.name
    decoder = _StateDecoder(topic)
    stamps: list[int] = []
    rows: list[tuple[float, ...]] = []
    currents: dict[str, list[float]] = {command_topic: [], current_topic: []}
    coil_topics = tuple(currents)
    for name, _, msgtype, message in iter_topics(path, (topic, *coil_topics),
                                                  optional=coil_topics):
        if name == topic:
            if (msgtype == SUSPENSION_STATE.msg_type and not message.points
                    and message.header.frame_id == END_OF_RUN_FRAME):
                continue  # the plant's end-of-run marker (no point): not a step
            rows.append(decoder.row(message, msgtype))
            stamps.append(stamp_ns(message.header.stamp))
        else:
            currents[name].append(float(message.data))
    if not rows:
        msg = f"bag {str(path)!r} has no {topic} messages"
        raise BagError(msg)
    order = np.argsort(np.asarray(stamps), kind="stable")
    table = np.asarray(rows, dtype=float)[order]
    stamp_arr = np.asarray(stamps, dtype=np.int64)[order]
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
        command_current_a=np.asarray(currents[command_topic], dtype=float),
        measured_current_a=np.asarray(currents[current_topic], dtype=float),
        stamp_ns=stamp_arr,
    )
