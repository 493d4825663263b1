"""The bridge's channel table: graph topics as Foxglove WebSocket channels (ROS-free).

Each channel is served as a real ``foxglove_bridge`` (the ROS 2 package) serves it: message
encoding ``cdr`` (the payload is the CDR bytes DDS delivered, untouched), schema encoding
``ros2msg`` and schema name ``pkg/msg/Type``, the schema text being the message definition
with its dependencies concatenated (``====`` separated, ``MSG: pkg/Type`` headed), exactly
the text rosbag2 and :mod:`mreseat.nodes.recorder_node` embed in MCAP files (both come from
the rosbags Jazzy typestore), so the Foxglove app decodes a live channel and the same topic
of a recorded bag alike.

The bridge's reader of a per-step topic is **best effort** (KEEP_LAST depth
:data:`READER_DEPTH`): a reliable writer never waits for a best-effort reader, so a slow
bridge (or a slow browser behind it) loses samples instead of holding up the 1 kHz loop.
Latched topics (transient local: ``coil/current_limit``, published once) keep the contract's
reliable, transient-local profile, else a viewer that connects after the declaration would
never see it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache

from mreseat_core.errors import ParameterError
from mreseat_msgs_py.topics import TOPICS, QosSpec, TopicSpec

__all__ = [
    "MESSAGE_ENCODING",
    "READER_DEPTH",
    "SCHEMA_ENCODING",
    "BridgeChannel",
    "channel_table",
    "reader_qos",
    "ros2msg_schema",
]

MESSAGE_ENCODING = "cdr"
"""Message encoding of every channel (Foxglove's name for ROS 2's serialization)."""

SCHEMA_ENCODING = "ros2msg"
"""Schema encoding of every channel (ROS 2 ``.msg`` text with its dependencies)."""

READER_DEPTH = 10
"""History depth of the bridge's best-effort readers (10 ms of a 1 kHz topic)."""


@dataclass(frozen=True, slots=True)
class BridgeChannel:
    """One topic the bridge serves.

    Attributes
    ----------
    topic : str
        Fully resolved ROS name (``/suspension/state``; in a namespace ``/rig1/...``): the
        Foxglove channel's topic, as ``foxglove_bridge`` names it.
    msg_type : str
        ``pkg/msg/Type``: the channel's schema name.
    schema_text : str
        The ``ros2msg`` schema (:func:`ros2msg_schema`).
    reader_qos : QosSpec
        The QoS of the bridge's DDS reader (:func:`reader_qos`).
    contract_name : str
        The topic's name in :data:`mreseat_msgs_py.topics.TOPICS` (relative).
    """

    topic: str
    msg_type: str
    schema_text: str
    reader_qos: QosSpec
    contract_name: str

    @property
    def schema_name(self) -> str:
        """The Foxglove schema name: the ROS 2 type ``pkg/msg/Type``."""
        return self.msg_type


@cache
def ros2msg_schema(msg_type: str) -> str:
    """The ``ros2msg`` schema text of ``msg_type`` (``pkg/msg/Type``), from the rosbags
    Jazzy typestore: the definition the recorder's MCAP bags carry.

    Raises
    ------
    ParameterError
        ``msg_type`` is not a type of the Jazzy typestore.
    """
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    if msg_type not in store.fielddefs:
        msg = (f"msg_type={msg_type!r} is not a ROS 2 Jazzy message type; expected "
               "'pkg/msg/Type' of common_interfaces (e.g. 'geometry_msgs/msg/AccelStamped')")
        raise ParameterError(msg)
    text, _md5 = store.generate_msgdef(msg_type, ros_version=2)
    return text


def reader_qos(spec: TopicSpec) -> QosSpec:
    """The bridge reader's QoS for a contract topic (module docstring): best effort and
    volatile, depth :data:`READER_DEPTH`, except for a latched (transient-local) topic,
    which keeps its contract profile."""
    if spec.qos.durability == "transient_local" and spec.qos.depth == 1:
        return spec.qos
    return QosSpec("best_effort", "volatile", READER_DEPTH)


def channel_table(topics: Sequence[str], resolve: Callable[[str], str]) -> list[BridgeChannel]:
    """The channels the bridge serves, in contract order for the default.

    Parameters
    ----------
    topics : sequence of str
        Contract topic names (``head/accel``, ``/diagnostics``; a leading ``/`` on a
        relative name is accepted); empty = every topic of the contract.
    resolve : callable
        Turns a contract name into the fully resolved ROS name (the node's
        ``resolve_topic_name``: namespace and remaps applied).

    Raises
    ------
    ParameterError
        A name is not in the contract (the message lists the known names).
    """
    names = list(topics) or list(TOPICS)
    table: list[BridgeChannel] = []
    seen: set[str] = set()
    for name in names:
        spec = TOPICS.get(name) or TOPICS.get(name.lstrip("/"))
        if spec is None:
            msg = (f"topic {name!r} is not in the contract; expected one of "
                   f"{sorted(TOPICS)}")
            raise ParameterError(msg)
        resolved = resolve(spec.name)
        if resolved in seen:
            continue
        seen.add(resolved)
        table.append(BridgeChannel(resolved, spec.msg_type, ros2msg_schema(spec.msg_type),
                                   reader_qos(spec), spec.name))
    return table
