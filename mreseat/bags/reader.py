"""Opening a bag, finding its topics, iterating its messages and reading a message's fields.

Reads rosbag2 bag directories (MCAP or sqlite3 storage, ``metadata.yaml``) and bare ``.mcap``
files through :class:`rosbags.highlevel.AnyReader` with the ROS 2 Jazzy typestore, so bags
written by ``ros2 bag record``, by ``rosbags``, by Foxglove or by the mreseat recorder all work.
Errors of rosbags (and of the storage below it) become :class:`~mreseat_core.errors.BagError`
naming the bag; a damaged MCAP bag (no ``metadata.yaml``, or a ``.mcap`` without its end: a
writer killed, a file cut) is :class:`BagDamagedError`, whose message says why and suggests
``mreseat bag recover`` (:mod:`mreseat.bags.recover`). Times are int nanoseconds at this boundary.
"""

from __future__ import annotations

import struct
import warnings
from collections.abc import Collection, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np

from mreseat.bags.recover import NotABagError, damage
from mreseat.recording.step_gaps import StepGaps
from mreseat_core.errors import BagError

if TYPE_CHECKING:
    from rosbags.highlevel import AnyReader
    from rosbags.interfaces import Connection
    from rosbags.typesys.store import Typestore

__all__ = [
    "DEFAULT_ACCEL_FIELDS",
    "BagDamagedError",
    "BagInfo",
    "TopicInfo",
    "UndecodableMessages",
    "bag_info",
    "find_topic",
    "get_field",
    "iter_messages",
    "iter_topics",
    "not_a_bag",
    "stamp_ns",
]

DEFAULT_ACCEL_FIELDS: dict[str, str] = {
    "geometry_msgs/msg/AccelStamped": "accel.linear.z",
    "geometry_msgs/msg/Accel": "linear.z",
    "sensor_msgs/msg/Imu": "linear_acceleration.z",
    "std_msgs/msg/Float64": "data",
    "std_msgs/msg/Float32": "data",
}
"""Scalar vertical-acceleration field of the standard message types an accelerometer publishes."""


class TopicInfo(TypedDict):
    """One topic of :func:`bag_info`: its ROS 2 type name and message count."""

    type: str
    count: int


class BagInfo(TypedDict):
    """What ``mreseat bag info`` prints (times in ns and s as the key says).

    ``lost_states``: ``suspension/state`` messages missing from the bag, counted from the
    gaps in their step stamps at the bag's own step period (the median stamp difference;
    :class:`mreseat.recording.step_gaps.StepGaps`); 0 for a bag without states.
    ``missing_commands``: ``coil/current_cmd`` messages fewer than the state steps they
    answer (one each), up to the end-of-run marker, beyond the one that may be in flight
    (:class:`mreseat.recording.command_tally.CommandTally`); 0 for a bag without both.
    ``drain_cut``: the recorder said (its last ``/diagnostics`` status in the bag) that its
    drain after the run was cut with messages still arriving: the graph's last messages may
    be missing, uncounted where they carry no sequence (commands mixed with a stranger's).
    """

    path: str
    message_count: int
    duration_s: float
    start_time_ns: int
    topics: dict[str, TopicInfo]
    lost_states: int
    missing_commands: int
    drain_cut: bool


def _typestore() -> Typestore:
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def _open(path: str | Path) -> AnyReader:
    """An opened-on-enter AnyReader for ``path``; foreign errors become :class:`BagError`."""
    from rosbags.highlevel import AnyReader

    bag = Path(path)
    if not bag.exists():
        msg = f"bag {str(bag)!r} does not exist; expected a rosbag2 directory or a .mcap file"
        raise NotABagError(msg)
    wrong = not_a_bag(bag)
    if wrong:
        raise NotABagError(wrong)
    problem = damage(bag)
    if problem:
        raise BagDamagedError(_damaged_message(bag, problem))
    try:
        return AnyReader([bag], default_typestore=_typestore())
    except Exception as err:
        msg = f"cannot open bag {str(bag)!r}: {err}"
        raise BagError(msg) from err


_BAG_FILES = (".mcap", ".db3")


def not_a_bag(path: Path) -> str:
    """Why the existing ``path`` is not a bag, in the words a newcomer needs ('' if it may
    be one): a folder of bags (``bags/``) where one bag is expected, a file inside a bag
    directory (its ``metadata.yaml``) where the directory is expected, or another file."""
    if path.is_dir():
        if (path / "metadata.yaml").is_file() or any(
                f.suffix in _BAG_FILES for f in path.iterdir() if f.is_file()):
            return ""  # a bag (perhaps damaged: damage() says so)
        bags = sorted(d.name for d in path.iterdir()
                      if d.is_dir() and ((d / "metadata.yaml").is_file()
                                         or any(d.glob("*.mcap"))))
        if bags:
            return (f"{str(path)!r} is a folder of {len(bags)} bags, not one bag; expected a "
                    f"bag directory such as {str(path / bags[-1])!r}")
        return (f"{str(path)!r} is a directory without metadata.yaml or .mcap; expected a "
                "rosbag2 directory or a .mcap file")
    if path.suffix == ".mcap":
        return ""
    if (path.parent / "metadata.yaml").is_file():
        return (f"{str(path)!r} is a file inside the bag {str(path.parent)!r}; expected the "
                f"bag directory itself: {str(path.parent)!r}")
    return f"{str(path)!r} is a file; expected a rosbag2 directory or a .mcap file"


class BagDamagedError(BagError):
    """The bag's writer died or the file was cut: ``mreseat bag recover`` rebuilds it."""


def _damaged_message(bag: Path, problem: str) -> str:
    return (f"bag {str(bag)!r} is damaged: {problem}. Its complete messages can be "
            f"salvaged into a new bag with: mreseat bag recover {str(bag)!r}")


def find_topic(topics: list[str], name: str) -> str:
    """Resolve ``name`` against the bag's topic list.

    An exact match wins; otherwise a relative name (``floor/accel``) matches a unique topic
    ending in ``/floor/accel`` (any namespace).

    Raises
    ------
    BagError
        No topic matches, or a relative name matches more than one.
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


@contextmanager
def _read_errors(path: str | Path) -> Iterator[None]:
    """Foreign errors while reading ``path`` become :class:`BagError` naming the bag."""
    try:
        yield
    except BagError:
        raise
    except Exception as err:
        msg = f"cannot read bag {str(path)!r}: {err}"
        raise BagError(msg) from err


class UndecodableMessages(UserWarning):
    """Messages of a bag that do not decode as their type were skipped (and counted)."""


class _Decoder:
    """Deserializes a bag's messages; one that does not decode as its type (the recorder
    records garbage bytes as received) is skipped, counted per topic, and reported once by
    :meth:`report` as an :class:`UndecodableMessages` warning."""

    def __init__(self, reader: AnyReader, path: str | Path) -> None:
        self.reader = reader
        self.path = path
        self.skipped: dict[str, int] = {}
        self.first_error = ""

    def __call__(self, connection: Connection, raw: bytes) -> Any | None:
        try:
            return self.reader.deserialize(raw, connection.msgtype)
        except Exception as err:
            if not self.skipped:
                self.first_error = f"a {connection.msgtype} on {connection.topic!r}: {err}"
            self.skipped[connection.topic] = self.skipped.get(connection.topic, 0) + 1
            return None

    def report(self) -> None:
        if self.skipped:
            total = sum(self.skipped.values())
            msg = (f"bag {str(self.path)!r}: skipped {total} messages that do not decode as "
                   f"their type ({self.skipped}; the first: {self.first_error})")
            warnings.warn(msg, UndecodableMessages, stacklevel=3)


def iter_messages(path: str | Path, topic: str) -> Iterator[tuple[int, str, Any]]:
    """Yield ``(log_time_ns, msgtype, message)`` of ``topic`` in log-time order.

    ``message`` is the rosbags dataclass of ``msgtype`` (typed ``Any``: its class is built
    from the bag's message definitions at run time). A message that does not decode as its
    type is skipped; the count is reported once, as an :class:`UndecodableMessages` warning.

    Raises
    ------
    BagError
        Missing, damaged or unreadable bag, missing topic.
    """
    reader = _open(path)
    decode = _Decoder(reader, path)
    try:
        with _read_errors(path), reader:
            name = find_topic([c.topic for c in reader.connections], topic)
            conns = [c for c in reader.connections if c.topic == name]
            for conn, log_ns, raw in reader.messages(connections=conns):
                message = decode(conn, raw)
                if message is not None:
                    yield int(log_ns), conn.msgtype, message
    finally:
        decode.report()


def iter_topics(
    path: str | Path, topics: Sequence[str], *, optional: Collection[str] = ()
) -> Iterator[tuple[str, int, str, Any]]:
    """Yield ``(topic, log_time_ns, msgtype, message)`` of several topics in one pass.

    Messages come in log-time order; ``topic`` is the name as requested (before
    :func:`find_topic` resolved it). Each topic keeps the order :func:`iter_messages` gives it.

    Parameters
    ----------
    path : str or Path
        rosbag2 directory or bare ``.mcap`` file.
    topics : sequence of str
        Topic names (relative names match any namespace).
    optional : collection of str
        Those of ``topics`` the bag may lack (or match ambiguously): they are skipped.

    Messages that do not decode as their type are skipped and reported as in
    :func:`iter_messages`.

    Raises
    ------
    BagError
        Missing, damaged or unreadable bag, missing required topic.
    """
    reader = _open(path)
    decode = _Decoder(reader, path)
    try:
        with _read_errors(path), reader:
            names = [c.topic for c in reader.connections]
            requested: dict[str, list[str]] = {}
            for topic in topics:
                try:
                    requested.setdefault(find_topic(names, topic), []).append(topic)
                except BagError:
                    if topic not in optional:
                        raise
            conns = [c for c in reader.connections if c.topic in requested]
            for conn, log_ns, raw in reader.messages(connections=conns):
                message = decode(conn, raw)
                if message is None:
                    continue
                for topic in requested[conn.topic]:
                    yield topic, int(log_ns), conn.msgtype, message
    finally:
        decode.report()


def bag_info(path: str | Path) -> BagInfo:
    """Topics, types, message counts and duration of a bag (for ``mreseat bag info``)."""
    reader = _open(path)
    try:
        with reader:
            topics: dict[str, TopicInfo] = {
                c.topic: {"type": c.msgtype, "count": int(c.msgcount)} for c in reader.connections
            }
            duration_ns = int(reader.duration) if reader.message_count else 0
            states = [c for c in reader.connections  # in any namespace
                      if c.topic.lstrip("/").endswith("suspension/state")
                      and c.msgtype == "trajectory_msgs/msg/JointTrajectory"]
            commands = [c for c in reader.connections
                        if c.topic.lstrip("/").endswith("coil/current_cmd")
                        and c.msgtype == "std_msgs/msg/Float64"]
            lost = _lost_states(reader, states) if states else 0
            return {
                "path": str(path),
                "message_count": int(reader.message_count),
                "duration_s": duration_ns * 1e-9,
                "start_time_ns": int(reader.start_time) if reader.message_count else 0,
                "topics": topics,
                "lost_states": lost,
                "missing_commands": (_missing_commands(reader, states, commands, lost)
                                     if states and commands else 0),
                "drain_cut": _drain_cut(reader),
            }
    except Exception as err:
        msg = f"cannot read bag {str(path)!r}: {err}"
        raise BagError(msg) from err


def _lost_states(reader: Any, connections: list[Any]) -> int:
    """States missing from the bag (see :class:`BagInfo`): the header stamps read from the
    raw CDR (sec, nanosec at bytes 4..12), no deserialisation."""
    stamps: list[int] = []
    for _, _, raw in reader.messages(connections=connections):
        if len(raw) >= 12:
            sec, nanosec = struct.unpack_from("<iI", raw, 4)
            stamps.append(sec * 1_000_000_000 + nanosec)
    if len(stamps) < 3:
        return 0
    stamps.sort()
    period_ns = float(np.median(np.diff(stamps)))
    if period_ns <= 0.0:
        return 0
    gaps = StepGaps(1e9 / period_ns)
    for stamp in stamps:
        gaps.feed(stamp)
    return gaps.lost


def _drain_cut(reader: Any) -> bool:
    """True when a recorder's status in the bag's ``/diagnostics`` says ``drain_cut: yes``
    (the raw CDR is searched for the status text a cut writes first: every recorder status
    carries the key, only a cut one the text, so an uncut bag deserialises nothing)."""
    conns = [c for c in reader.connections if c.topic.lstrip("/").endswith("diagnostics")
             and c.msgtype == "diagnostic_msgs/msg/DiagnosticArray"]
    if not conns:
        return False
    store = _typestore()
    for conn, _, raw in reader.messages(connections=conns):
        if b"the drain was cut" not in raw:
            continue
        array = store.deserialize_cdr(bytes(raw), conn.msgtype)
        for status in array.status:
            if any(v.key == "drain_cut" and v.value == "yes" for v in status.values):
                return True
    return False


def _missing_commands(reader: Any, states: list[Any], commands: list[Any],
                      lost_states: int) -> int:
    """Commands missing against the states (see :class:`BagInfo`), in the bag's order."""
    from mreseat.recording.command_tally import CommandTally
    from mreseat_msgs_py.wire import is_end_of_run_cdr

    state_ids = {id(c) for c in states}
    tally = CommandTally()
    tally.steps = lost_states  # the lost steps; the loop adds the states received
    for conn, _, raw in reader.messages(connections=[*states, *commands]):
        if id(conn) not in state_ids:
            tally.command()
        elif is_end_of_run_cdr(raw):
            tally.end()
        else:
            tally.state()
    return tally.missing


def get_field(message: Any, field: str, msgtype: str) -> float:
    """The scalar at dotted ``field`` of ``message`` (integer parts index arrays).

    Raises
    ------
    BagError
        The path does not exist in ``msgtype``, or its value is not a number.
    """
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


def stamp_ns(stamp: Any) -> int:
    """A ``builtin_interfaces/Time`` or ``Duration`` (``sec``, ``nanosec``) in int ns."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
