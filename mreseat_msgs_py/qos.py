"""rclpy QoS profiles for the topics of :mod:`mreseat_msgs_py.topics` (imports rclpy)."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from mreseat_msgs_py.topics import QosSpec, TopicSpec

__all__ = ["qos_profile"]


def qos_profile(spec: TopicSpec | QosSpec, *, keep_all: bool = False) -> QoSProfile:
    """The ``rclpy`` profile of a topic (or of a bare :class:`QosSpec`).

    ``keep_all=True`` gives a KEEP_ALL history (the recorder's subscriptions: a reader that
    lags behind queues every sample instead of dropping the oldest; publishers keep the
    contract's KEEP_LAST depth, which only bounds their retransmission history).
    """
    qos = spec.qos if isinstance(spec, TopicSpec) else spec
    # rclpy 7.1 leaves QoSProfile.__init__(**kwargs) unannotated (the package has py.typed).
    return QoSProfile(  # type: ignore[no-untyped-call]
        history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
        depth=qos.depth,
        reliability=(
            ReliabilityPolicy.RELIABLE
            if qos.reliability == "reliable"
            else ReliabilityPolicy.BEST_EFFORT
        ),
        durability=(
            DurabilityPolicy.TRANSIENT_LOCAL
            if qos.durability == "transient_local"
            else DurabilityPolicy.VOLATILE
        ),
    )
