"""Every topic of the mreseat node graph, defined once: name, type, QoS, units, frame, rate.

This module is plain Python (no rclpy import) so that the launcher, the docs generator and the
bag tools can read the contract without a ROS install; :mod:`mreseat_msgs_py.qos` turns a
:class:`QosSpec` into an ``rclpy`` profile.

Topic names are *relative* (no leading slash) except ``/clock`` and ``/diagnostics``, which
ROS tools expect at the root; a launch file's ``namespace`` therefore moves a whole seat rig
under e.g. ``/rig1/...``, and a ``remap`` swaps in a real driver's topics without code changes.

Notes
-----
Only standard message types from ``common_interfaces`` (Jazzy) are used:

- the floor motion the plant needs (displacement, velocity, acceleration of the base, Thesis
  Eqs 4-24..29 take ``x0`` and ``x0'``) travels as ``trajectory_msgs/JointTrajectory`` chunks
  on ``floor/trajectory``: one joint ``floor``, one point per plant step with ``positions``,
  ``velocities``, ``accelerations`` and ``time_from_start``. The excitation streams it ahead of
  the plant into a bounded buffer keyed by time, so it costs no hop per simulated step;
- the plant's per-step state (what the controller sees,
  :class:`mreseat_core.interfaces.Measurement`)
  is one ``trajectory_msgs/JointTrajectory`` with a single point on ``suspension/state``: one
  message per step keeps the lock-step loop at three hops and every field of a step atomic.
  ``control_msgs/JointTrajectoryControllerState`` uses a ``JointTrajectoryPoint`` the same way
  for measured state;
- the accelerometers a rig has (floor, seat, head) are ``geometry_msgs/AccelStamped``, the coil
  current command and the measured coil current plain ``std_msgs/Float64`` (what a
  microcontroller coil driver, e.g. micro-ROS, would subscribe to and publish);
- the coil driver declares its current limit [A] once, as a latched (transient-local, depth
  1) ``std_msgs/Float64`` on ``coil/current_limit``: a reader that joins later (the
  recorder, a restarted plant or controller) still receives it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

__all__ = [
    "CLOCK",
    "COIL_CURRENT",
    "COIL_CURRENT_CMD",
    "COIL_CURRENT_LIMIT",
    "DIAGNOSTICS",
    "END_OF_RUN_FRAME",
    "FLOOR_ACCEL",
    "FLOOR_JOINT",
    "FLOOR_TRAJECTORY",
    "HEAD_ACCEL",
    "SEAT_ACCEL",
    "STATE_JOINTS",
    "SUSPENSION_STATE",
    "TOPICS",
    "QosSpec",
    "TopicSpec",
    "markdown_table",
    "topic",
]

Reliability = Literal["reliable", "best_effort"]
Durability = Literal["volatile", "transient_local"]


@dataclass(frozen=True, slots=True)
class QosSpec:
    """A ROS 2 QoS profile in plain data (history is always KEEP_LAST ``depth``)."""

    reliability: Reliability = "reliable"
    durability: Durability = "volatile"
    depth: int = 10

    def __post_init__(self) -> None:
        if self.depth < 1:
            msg = f"depth={self.depth!r} is out of range; expected an integer >= 1"
            raise ValueError(msg)

    def describe(self) -> str:
        """Short human-readable form, e.g. ``reliable, volatile, depth 10``."""
        return f"{self.reliability}, {self.durability}, depth {self.depth}"


# Lock-step topics are reliable: a lost sample would stall or desynchronise the loop. The depth
# bounds the history a slow reader (the recorder) may lag behind: 100 samples = 0.1 s at 1 kHz.
# Much deeper histories make every FastDDS publish slower.
_LOOP_QOS = QosSpec("reliable", "volatile", 100)
_STREAM_QOS = QosSpec("reliable", "transient_local", 100)
_CLOCK_QOS = QosSpec("reliable", "volatile", 100)
_DIAG_QOS = QosSpec("reliable", "volatile", 10)
# Latched: published once, kept by the writer for every reader that joins later (a recorder
# started late, a restarted plant or controller gets it on matching).
_LATCHED_QOS = QosSpec("reliable", "transient_local", 1)


@dataclass(frozen=True, slots=True)
class TopicSpec:
    """One topic of the contract.

    Attributes
    ----------
    name : str
        Relative (namespace-able) topic name, or absolute for ``/clock`` and ``/diagnostics``.
    msg_type : str
        ROS 2 type name ``pkg/msg/Type`` (also the rosbag2 ``type`` field).
    qos : QosSpec
        Profile used by publishers and subscribers of the graph.
    units : str
        Units of the payload fields.
    frame_id : str
        ``header.frame_id`` written by the publisher ("" for header-less types).
    rate : str
        Publication rate, human readable.
    publisher : str
        Node publishing it.
    subscribers : tuple[str, ...]
        Nodes of the graph subscribing to it (the recorder records every topic).
    fields : str
        Which message fields carry data, and their meaning.
    """

    name: str
    msg_type: str
    qos: QosSpec
    units: str
    frame_id: str
    rate: str
    publisher: str
    subscribers: tuple[str, ...]
    fields: str
    recorded: bool = field(default=True)


FLOOR_JOINT = "floor"
"""Joint name of the floor (base) motion in ``floor/trajectory``."""

STATE_JOINTS: tuple[str, ...] = ("floor", "seat", "connector", "head")
"""Joint names of ``suspension/state``, in order: absolute vertical DOFs of the 6-DOF model."""

END_OF_RUN_FRAME = "end_of_run"
"""``header.frame_id`` of the ``suspension/state`` end-of-run marker (a state is ``world``)."""

FLOOR_TRAJECTORY = TopicSpec(
    name="floor/trajectory",
    msg_type="trajectory_msgs/msg/JointTrajectory",
    qos=_STREAM_QOS,
    units="positions m, velocities m/s, accelerations m/s^2, time_from_start s",
    frame_id="world",
    rate="chunks of `chunk_size` plant steps, streamed `lookahead_s` ahead of /clock",
    publisher="excitation",
    subscribers=("plant",),
    fields=(
        "joint_names=['floor']; header.stamp = time of points[0] (simulated time); "
        "points[i]: positions=[x0], velocities=[x0'], accelerations=[x0''], "
        "time_from_start = sample time - header.stamp"
    ),
)
FLOOR_ACCEL = TopicSpec(
    name="floor/accel",
    msg_type="geometry_msgs/msg/AccelStamped",
    qos=_LOOP_QOS,
    units="m/s^2 (absolute, positive up)",
    frame_id="floor",
    rate="every plant step (plant rate_hz; publish_sensor_topics, on by default)",
    publisher="plant",
    subscribers=(),
    fields="accel.linear.z = floor vertical acceleration applied at this step",
)
SEAT_ACCEL = TopicSpec(
    name="seat/accel",
    msg_type="geometry_msgs/msg/AccelStamped",
    qos=_LOOP_QOS,
    units="m/s^2 (absolute, positive up)",
    frame_id="seat",
    rate="every plant step (plant rate_hz; publish_sensor_topics, on by default)",
    publisher="plant",
    subscribers=(),
    fields="accel.linear.z = seat vertical acceleration",
)
HEAD_ACCEL = TopicSpec(
    name="head/accel",
    msg_type="geometry_msgs/msg/AccelStamped",
    qos=_LOOP_QOS,
    units="m/s^2 (absolute, positive up)",
    frame_id="head",
    rate="every plant step (plant rate_hz; publish_sensor_topics, on by default)",
    publisher="plant",
    subscribers=(),
    fields="accel.linear.z = head vertical acceleration",
)
SUSPENSION_STATE = TopicSpec(
    name="suspension/state",
    msg_type="trajectory_msgs/msg/JointTrajectory",
    qos=_LOOP_QOS,
    units="positions m, velocities m/s, accelerations m/s^2, effort A",
    frame_id="world",
    rate="every plant step (plant rate_hz)",
    publisher="plant",
    subscribers=("controller",),
    fields=(
        "joint_names=['floor','seat','connector','head']; header.stamp = step time; one point: "
        "positions/velocities/accelerations = absolute vertical displacement/velocity/"
        "acceleration of each DOF; effort = [0, 0, I, 0]: the measured coil current I [A] "
        "driving the MRE (connector) during the step. Relative velocity = seat - floor "
        "velocity; MRE deflection = connector - floor position. A message with frame_id "
        "'end_of_run', the same joints and no point marks the end of the run (the plant "
        "stopped stepping: the duration reached, a fault or a stop; stamped with the step "
        "not taken): the "
        "controller commands 0 A and does not report a stale input"
    ),
)
COIL_CURRENT_CMD = TopicSpec(
    name="coil/current_cmd",
    msg_type="std_msgs/msg/Float64",
    qos=_LOOP_QOS,
    units=("A (0..2 A; a non-finite or out-of-range command is rejected by the driver, "
           "counted and not obeyed)"),
    frame_id="",
    rate="one per suspension/state message",
    publisher="controller",
    subscribers=("coil_driver",),
    fields="data = commanded coil current",
)
COIL_CURRENT = TopicSpec(
    name="coil/current",
    msg_type="std_msgs/msg/Float64",
    qos=_LOOP_QOS,
    units="A (0..2 A)",
    frame_id="",
    rate="one per coil/current_cmd message (lock-step), or the driver's own rate",
    publisher="coil_driver",
    subscribers=("plant",),
    fields="data = measured coil current (the current the MRE sees)",
)
COIL_CURRENT_LIMIT = TopicSpec(
    name="coil/current_limit",
    msg_type="std_msgs/msg/Float64",
    qos=_LATCHED_QOS,
    units="A (finite, > 0; the model coil's is 2 A)",
    frame_id="",
    rate="once, latched, when the driver starts (a real driver MUST publish it)",
    publisher="coil_driver",
    subscribers=("plant", "controller"),
    fields=(
        "data = the largest current the driver accepts and drives: the controller commands "
        "at most min(its max_current_a, data), the plant counts measured currents above it"
    ),
)
CLOCK = TopicSpec(
    name="/clock",
    msg_type="rosgraph_msgs/msg/Clock",
    qos=_CLOCK_QOS,
    units="s, ns (simulated time)",
    frame_id="",
    rate="every clock_period_steps plant steps (default 10: 100 Hz) in lock-step mode; "
    "not published in real-time mode",
    publisher="plant",
    subscribers=("excitation", "recorder"),
    fields="clock = simulated time of the step just published",
)
DIAGNOSTICS = TopicSpec(
    name="/diagnostics",
    msg_type="diagnostic_msgs/msg/DiagnosticArray",
    qos=_DIAG_QOS,
    units="counts, s",
    frame_id="",
    rate="diagnostics_period_s (default 1 s wall clock) from every node",
    publisher="every node",
    subscribers=(),
    fields=(
        "one DiagnosticStatus per node: steps, bad_messages, late_commands, deadline_misses, "
        "latency_p50_s/p99_s/max_s, clamped_commands, ..."
    ),
)

TOPICS: dict[str, TopicSpec] = {
    spec.name: spec
    for spec in (
        FLOOR_TRAJECTORY,
        FLOOR_ACCEL,
        SEAT_ACCEL,
        HEAD_ACCEL,
        SUSPENSION_STATE,
        COIL_CURRENT_CMD,
        COIL_CURRENT,
        COIL_CURRENT_LIMIT,
        CLOCK,
        DIAGNOSTICS,
    )
}
"""Every topic of the graph, keyed by its (relative) name."""


def topic(name: str) -> TopicSpec:
    """Return the :class:`TopicSpec` named ``name``; raise KeyError listing the known names."""
    try:
        return TOPICS[name]
    except KeyError:
        msg = f"unknown topic {name!r}; expected one of {sorted(TOPICS)}"
        raise KeyError(msg) from None


def markdown_table() -> str:
    """The contract as a Markdown table (for the README and ``docs/node_graph.md``)."""
    header = (
        "| topic | type | QoS | units | frame_id | rate | publisher | subscribers | fields |\n"
        "|---|---|---|---|---|---|---|---|---|\n"
    )
    rows = [
        f"| `{s.name}` | `{s.msg_type}` | {s.qos.describe()} | {s.units} | "
        f"{s.frame_id or '-'} | {s.rate} | {s.publisher} | "
        f"{', '.join(s.subscribers) or '-'} (+ recorder) | {s.fields} |"
        for s in TOPICS.values()
    ]
    return header + "\n".join(rows) + "\n"


if __name__ == "__main__":  # pragma: no cover - docs helper
    print(markdown_table(), end="")
