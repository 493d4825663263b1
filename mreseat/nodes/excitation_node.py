"""Excitation node: streams the floor motion to the plant on ``floor/trajectory``.

Sources (``source``):

``synthetic``
    :func:`mreseat_plant.excitation.profiles.make_excitation` (``profile``: bell412,
    noise, bell412-noise, bump, sweep; ``duration_s``, ``seed``) at the plant rate.
``bag``
    :func:`mreseat.bags.load_floor` from a rosbag2 directory (MCAP or sqlite3) or a
    bare ``.mcap`` file: ``bag_topic``/``bag_field`` (e.g. ``sensor_msgs/Imu``
    ``linear_acceleration.z``, ``geometry_msgs/AccelStamped`` ``accel.linear.z``,
    ``std_msgs/Float64`` ``data``; a ``floor/trajectory`` topic replays exactly), resampled to
    ``rate_hz`` with ``playback_rate``, ``loop``, ``start_offset_s`` and ``scale``.

The samples go out in chunks of ``chunk_size`` points, at most ``lookahead_s`` ahead of the
plant: of ``/clock`` in lock-step mode, of the wall clock in real-time mode, which starts when
the node ``start_on_subscriber`` (default ``plant``) subscribes: not the first subscriber,
which may be a recorder long before a plant that pre-warms for seconds, by when the chunks
the plant needs would have left the transient-local history. They are therefore never
lock-stepped (no hop per simulated step); the plant buffers
them by time. After the last chunk an empty trajectory (no points) marks the end of the
record. The whole excitation is computed once at start-up by the library.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import JointTrajectory

from mreseat.runtime.graph_node import GraphNode
from mreseat.runtime.parameters import declare_parameters, param
from mreseat.runtime.spin import run_node
from mreseat_core.errors import ParameterError
from mreseat_core.modes import TimeMode, require_time_mode
from mreseat_msgs_py.conversions import FloorChunk, clock_from_msg, floor_chunk_to_msg, ns_to_time
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import CLOCK, FLOOR_JOINT, FLOOR_TRAJECTORY
from mreseat_msgs_py.wire import WIRE_FALLBACK_REASON, WIRE_PATH, floor_chunk_to_cdr

__all__ = ["ExcitationNode", "ExcitationParameters", "build_excitation", "create_node", "main"]

SOURCES = ("synthetic", "bag")


@dataclass(frozen=True, slots=True)
class ExcitationParameters:
    """Parameters of the excitation node."""

    source: str = param("synthetic", "synthetic (a named profile) or bag (replay a record)")
    profile: str = param(
        "bell412-noise", "Synthetic profile: bell412, noise, bell412-noise, bump, sweep"
    )
    duration_s: float = param(
        10.0, "Length of the excitation [s]; 0 with source=bag = the whole record",
        low=0.0, high=86400.0,
    )
    rate_hz: float = param(1000.0, "Sample rate = plant rate [Hz]", low=1.0, high=100000.0)
    seed: int = param(0, "Seed of the noise profiles", low=0, high=2**31 - 1)
    bag_path: str = param("", "Bag directory or .mcap file (source=bag)")
    bag_topic: str = param("floor/accel", "Topic of the floor signal in the bag")
    bag_field: str = param("accel.linear.z", "Field of the floor acceleration in the bag")
    time_source: str = param("auto", "Sample times: auto, header (stamp) or log (bag time)")
    start_offset_s: float = param(0.0, "Seconds of record to skip [s]", low=0.0, high=86400.0)
    playback_rate: float = param(1.0, "Record seconds per simulated second", low=1e-3, high=1e3)
    loop: bool = param(False, "Repeat the record to fill duration_s")
    scale: float = param(1.0, "Factor on the record (9.80665 for a record in g)")
    chunk_size: int = param(50, "Samples per floor/trajectory message", low=1, high=10000)
    lookahead_s: float = param(
        0.2, "How far ahead of the plant the floor is streamed [s]", low=0.001, high=3600.0
    )
    time_mode: TimeMode = param("lockstep", "lockstep (paced by /clock) or realtime (wall clock)")
    start_on_subscriber: str = param(
        "plant",
        "Real time: start the wall clock when the node of this name subscribes to "
        "floor/trajectory ('' = the first subscriber of any name)",
    )
    diagnostics_period_s: float = param(
        1.0, "Wall-clock period of /diagnostics [s] (0 = off)", low=0.0, high=60.0
    )

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            msg = f"source={self.source!r} is invalid; expected one of {SOURCES}"
            raise ParameterError(msg)
        require_time_mode(self.time_mode)
        if self.source == "synthetic" and self.duration_s <= 0.0:
            msg = f"duration_s={self.duration_s!r} is out of range; expected > 0 s"
            raise ParameterError(msg)
        if self.source == "bag" and not self.bag_path:
            msg = "bag_path='' is invalid with source=bag; expected a bag directory or .mcap"
            raise ParameterError(msg)


def build_excitation(params: ExcitationParameters) -> Any:
    """The :class:`~mreseat_plant.excitation.profiles.FloorExcitation` the parameters name."""
    if params.source == "synthetic":
        from mreseat_plant.excitation.profiles import make_excitation

        return make_excitation(params.profile, params.duration_s, params.rate_hz, params.seed)
    from mreseat.bags import ReplayConfig, load_floor

    config = ReplayConfig(
        path=params.bag_path,
        topic=params.bag_topic,
        field=params.bag_field,
        time_source=params.time_source,  # type: ignore[arg-type]
        start_offset_s=params.start_offset_s,
        playback_rate=params.playback_rate,
        loop=params.loop,
        scale=params.scale,
    )
    return load_floor(config, params.rate_hz, params.duration_s or None)


def sample_stamps_ns(n: int, rate_hz: float) -> np.ndarray:
    """Stamp [ns] of sample ``k``: ``round(k * 1e9 / rate_hz)`` (exact at 1 kHz)."""
    return np.round(np.arange(n, dtype=np.int64) * (1e9 / rate_hz)).astype(np.int64)


class ExcitationNode(GraphNode):
    """Streams :func:`build_excitation`'s samples ahead of the plant (see module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("excitation", **kwargs)
        self.params = declare_parameters(self, ExcitationParameters)
        self.excitation = build_excitation(self.params)
        self.n = int(self.excitation.n_samples)
        self.stamps_ns = sample_stamps_ns(self.n, self.params.rate_hz)
        self.next_index = 0
        self.chunks = 0
        self.sim_time_ns = -1
        self._wall_start: float | None = None
        self._end_sent = False
        self._pub = self.create_publisher(
            JointTrajectory, FLOOR_TRAJECTORY.name, qos_profile(FLOOR_TRAJECTORY)
        )
        # packed with numpy (mreseat_msgs_py.wire); on wire's rclpy path the message itself
        # goes out (rclpy's serialized chunk carries padding that rosbags rejects)
        self._floor_message = (floor_chunk_to_cdr if WIRE_PATH == "struct"
                               else floor_chunk_to_msg)
        self.record_path("wire", WIRE_PATH, WIRE_FALLBACK_REASON)
        if self.params.time_mode == "lockstep":
            self.create_subscription(Clock, CLOCK.name, self._on_clock, qos_profile(CLOCK))
        wall = RosClock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.01, self._on_timer, clock=wall)
        self.start_diagnostics(self.params.diagnostics_period_s)
        self.get_logger().info(
            f"{self.params.source} excitation: {self.n} samples at {self.params.rate_hz} Hz"
        )

    def _horizon_ns(self) -> int:
        lookahead_ns = round(self.params.lookahead_s * 1e9)
        if self.params.time_mode == "lockstep":
            return max(self.sim_time_ns, 0) + lookahead_ns
        if self._wall_start is None:
            return lookahead_ns
        return round((time.monotonic() - self._wall_start) * 1e9) + lookahead_ns

    def _publish_until(self, horizon_ns: int) -> None:
        size = self.params.chunk_size
        ex = self.excitation
        while self.next_index < self.n and self.stamps_ns[self.next_index] <= horizon_ns:
            i, j = self.next_index, min(self.next_index + size, self.n)
            chunk = FloorChunk(
                self.stamps_ns[i:j],
                ex.displacement_m[i:j],
                ex.velocity_m_per_s[i:j],
                ex.accel_m_per_s2[i:j],
            )
            self._pub.publish(self._floor_message(chunk))
            self.next_index = j
            self.chunks += 1
        if self.next_index >= self.n and not self._end_sent:
            end = JointTrajectory()
            end.header.stamp = ns_to_time(int(self.stamps_ns[-1]))
            end.joint_names = [FLOOR_JOINT]
            self._pub.publish(end)
            self._end_sent = True
            self.get_logger().info(f"published all {self.n} samples in {self.chunks} chunks")

    def _on_clock(self, msg: Clock) -> None:
        self.sim_time_ns = clock_from_msg(msg)
        self._publish_until(self._horizon_ns())

    def _on_timer(self) -> None:
        # Start streaming once a subscriber listens, in real time the plant itself (see
        # start_on_subscriber); the topic is transient-local, so a later reader still
        # receives the chunks already sent.
        if self._wall_start is None:
            if not self._awaited_subscriber_present():
                return
            self._wall_start = time.monotonic()
        horizon_ns = self._horizon_ns()
        due = self.next_index < self.n and self.stamps_ns[self.next_index] <= horizon_ns
        if due or (self.next_index >= self.n and not self._end_sent):
            # streamed ahead: in a busy-loop process published in the loop's idle window
            self.defer(lambda: self._publish_until(horizon_ns))

    def _awaited_subscriber_present(self) -> bool:
        if self._pub.get_subscription_count() == 0:
            return False
        name = self.params.start_on_subscriber
        if not name or self.params.time_mode == "lockstep":
            return True
        infos = self.get_subscriptions_info_by_topic(self._pub.topic_name)
        return any(info.node_name == name for info in infos)

    def diagnostic_values(self) -> dict[str, float | int | str]:
        values = super().diagnostic_values()
        values.update(samples=self.n, published_samples=self.next_index, chunks=self.chunks)
        return values


def create_node(**kwargs: Any) -> ExcitationNode:
    """Build the node (used by the in-process launcher)."""
    return ExcitationNode(**kwargs)


def main(args: Sequence[str] | None = None) -> int:
    """Run the excitation alone (``ros2 run mreseat excitation``)."""
    return run_node(ExcitationNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
