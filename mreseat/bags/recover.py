"""A damaged MCAP bag: how to tell (:func:`damage`) and how to rebuild it (:func:`recover_bag`).

A recorder killed mid-run (SIGKILL, power loss) leaves a rosbag2 directory without
``metadata.yaml`` whose ``.mcap`` ends after its last flushed chunk: no summary, no index,
no footer, and readers (rosbags' AnyReader, the ``mcap`` reader) refuse it. A ``.mcap`` cut
by a full disk or a copy ends anywhere, even inside a record.

:func:`recover_bag` reads the file sequentially with the ``mcap`` package's
:class:`~mcap.stream_reader.StreamReader` (header, schemas, channels, chunks, loose messages)
up to the first record it cannot read completely; the messages of a chunk cut by the end
are salvaged too when the chunk is uncompressed (every message record that is complete).
It writes every complete message, with its log time, topic, type, definition and offered
QoS, into a new rosbag2 bag (MCAP storage, summary, index and ``metadata.yaml``: rosbags'
``Writer``), ``<bag>.recovered`` by default. The original is never modified or deleted.

No rclpy import (``tests/test_architecture.py``).
"""

from __future__ import annotations

import shutil
import struct
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO, Final

from mreseat_core.errors import BagError

if TYPE_CHECKING:
    from rosbags.interfaces import Connection
    from rosbags.rosbag2 import Writer

__all__ = [
    "MCAP_MAGIC",
    "NotABagError",
    "RecoveryReport",
    "damage",
    "find_mcap",
    "recover_bag",
]

MCAP_MAGIC: Final = b"\x89MCAP0\r\n"
"""The 8 bytes an MCAP file starts and ends with."""
_CHUNK = 0x06
_CHUNK_FIXED = struct.Struct("<QQQI")  # start, end, uncompressed size, crc
_NS_PER_S: Final = 1e-9


class NotABagError(BagError):
    """The path is neither a rosbag2 directory with an ``.mcap`` nor an ``.mcap`` file."""


def find_mcap(path: str | Path) -> Path:
    """The ``.mcap`` file of ``path`` (a rosbag2 directory holding one, or the file itself).

    Raises
    ------
    NotABagError
        Missing path, no or several ``.mcap`` files, or a file that does not start with the
        MCAP magic.
    """
    bag = Path(path)
    if bag.is_dir():
        files = sorted(bag.glob("*.mcap"))
        if len(files) != 1:
            found = [f.name for f in files]
            msg = (f"{str(bag)!r} is not an MCAP bag: expected one .mcap file in the "
                   f"directory, found {found}")
            raise NotABagError(msg)
        bag = files[0]
    elif not bag.is_file():
        msg = f"bag {str(bag)!r} does not exist; expected a rosbag2 directory or a .mcap file"
        raise NotABagError(msg)
    with bag.open("rb") as f:
        head = f.read(len(MCAP_MAGIC))
    if head != MCAP_MAGIC:
        msg = f"{str(bag)!r} is not an MCAP file (it does not start with the MCAP magic)"
        raise NotABagError(msg)
    return bag


def damage(path: str | Path) -> str:
    """Why the MCAP bag at ``path`` is damaged ('' when it looks whole, or is not MCAP).

    Cheap checks, no full read: a rosbag2 directory without ``metadata.yaml``, or an
    ``.mcap`` file that does not end with the MCAP magic (its writer died, or it was cut).
    """
    bag = Path(path)
    try:
        mcap = find_mcap(bag)
    except NotABagError:
        return ""
    problems = []
    if bag.is_dir() and not (bag / "metadata.yaml").is_file():
        problems.append("it has no metadata.yaml (its writer did not close it)")
    size = mcap.stat().st_size
    with mcap.open("rb") as f:
        f.seek(max(0, size - len(MCAP_MAGIC)))
        tail = f.read()
    if size < 2 * len(MCAP_MAGIC) or tail != MCAP_MAGIC:
        problems.append(f"{mcap.name} ends without the MCAP end magic after {size} bytes "
                        "(truncated: no summary, no index)")
    return "; ".join(problems)


@dataclass
class RecoveryReport:
    """What :func:`recover_bag` salvaged (``mreseat bag recover`` prints it)."""

    source: str
    output: str
    topics: dict[str, int] = field(default_factory=dict)
    """Messages recovered per topic."""
    types: dict[str, str] = field(default_factory=dict)
    start_time_ns: int = 0
    end_time_ns: int = 0
    file_bytes: int = 0
    read_bytes: int = 0
    """Bytes of the ``.mcap`` up to the end of the last record used."""
    partial_chunk_messages: int = 0
    """Messages salvaged from a chunk cut by the end of the file."""
    skipped_records: int = 0
    """Complete records that could not be used (a corrupt chunk, a message of an unknown
    channel)."""
    stopped: str = ""
    """Why reading stopped before the footer ('' when the file was whole)."""

    @property
    def message_count(self) -> int:
        return sum(self.topics.values())

    @property
    def skipped_bytes(self) -> int:
        """Bytes at the end that held no complete record."""
        return self.file_bytes - self.read_bytes

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready dictionary (``--json``)."""
        span = (self.end_time_ns - self.start_time_ns) * _NS_PER_S if self.topics else 0.0
        return {
            "source": self.source, "output": self.output,
            "message_count": self.message_count,
            "topics": {t: {"type": self.types[t], "count": n} for t, n in self.topics.items()},
            "start_time_ns": self.start_time_ns, "end_time_ns": self.end_time_ns,
            "duration_s": span, "file_bytes": self.file_bytes, "read_bytes": self.read_bytes,
            "skipped_bytes": self.skipped_bytes,
            "partial_chunk_messages": self.partial_chunk_messages,
            "skipped_records": self.skipped_records, "stopped": self.stopped,
        }


class _Rebuild:
    """The new bag, fed record by record."""

    def __init__(self, writer: Writer, report: RecoveryReport) -> None:
        from rosbags.typesys import Stores, get_typestore

        self.writer = writer
        self.report = report
        self.store = get_typestore(Stores.ROS2_JAZZY)
        self.schemas: dict[int, Any] = {}
        self.channels: dict[int, Connection | None] = {}

    def record(self, rec: Any) -> None:
        from mcap.records import Channel, Message, Schema

        if isinstance(rec, Schema):
            self.schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            if rec.id not in self.channels:
                self.channels[rec.id] = self._connection(rec)
        elif isinstance(rec, Message):
            self.message(rec.channel_id, rec.log_time, rec.data)

    def message(self, channel_id: int, log_ns: int, data: bytes) -> None:
        conn = self.channels.get(channel_id)
        if conn is None:
            self.report.skipped_records += 1
            return
        try:
            self.writer.write(conn, log_ns, data)
        except Exception:  # a log time a rosbag2 bag cannot hold
            self.report.skipped_records += 1
            return
        r = self.report
        if not r.message_count:
            r.start_time_ns = r.end_time_ns = log_ns
        r.topics[conn.topic] = r.topics.get(conn.topic, 0) + 1
        r.start_time_ns = min(r.start_time_ns, log_ns)
        r.end_time_ns = max(r.end_time_ns, log_ns)

    def _connection(self, channel: Any) -> Connection | None:
        from rosbags.rosbag2.metadata import parse_qos

        schema = self.schemas.get(channel.schema_id)
        if schema is None or channel.topic in self.report.types:
            self.report.skipped_records += 1
            return None
        msgtype = str(schema.name)
        try:
            rihs01 = self.store.hash_rihs01(msgtype)
        except Exception:  # a type this typestore does not know: no hash to give
            rihs01 = "RIHS01_" + "0" * 64
        qos_text = channel.metadata.get("offered_qos_profiles", "")
        try:
            qos = parse_qos(qos_text) if qos_text else []
        except Exception:
            qos = []
        conn = self.writer.add_connection(
            channel.topic, msgtype, msgdef=schema.data.decode(), rihs01=rihs01,
            serialization_format=channel.message_encoding, offered_qos_profiles=qos)
        self.report.types[channel.topic] = msgtype
        self.report.topics.setdefault(channel.topic, 0)
        return conn


def _salvage_partial_chunk(f: BinaryIO, start: int, rebuild: _Rebuild) -> int:
    """Messages of the uncompressed chunk record cut by the end that starts at ``start``;
    returns the end offset of the last complete record salvaged (``start`` if none)."""
    from mcap.stream_reader import StreamReader

    f.seek(start)
    head = f.read(9 + _CHUNK_FIXED.size + 4)
    if len(head) < 9 + _CHUNK_FIXED.size + 4 or head[0] != _CHUNK:
        return start
    (name_len,) = struct.unpack_from("<I", head, 9 + _CHUNK_FIXED.size)
    compression = f.read(name_len)
    size_bytes = f.read(8)
    if compression != b"" or len(size_bytes) < 8:
        return start  # a compressed chunk cannot be read in part
    records_start = f.tell()
    data = f.read(struct.unpack("<Q", size_bytes)[0])
    stream = BytesIO(data)
    reader = StreamReader(stream, skip_magic=True)
    end = 0
    before = rebuild.report.message_count
    try:
        for rec in reader.records:
            rebuild.record(rec)
            end = stream.tell()
    except Exception:  # the cut record (EndOfFile, or garbage at the end)
        pass
    rebuild.report.partial_chunk_messages += rebuild.report.message_count - before
    return records_start + end if end else start


def recover_bag(path: str | Path, out: str | Path | None = None) -> RecoveryReport:
    """Rebuild the MCAP bag at ``path`` into ``out`` (default ``<path>.recovered``).

    Reads the ``.mcap`` up to its first incomplete record (see the module docstring); the
    original is left untouched. Works on a whole bag too (then it is a copy).

    Raises
    ------
    NotABagError
        ``path`` is not an MCAP bag.
    BagError
        ``out`` exists, or the new bag cannot be written.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer

    source = Path(path)
    mcap = find_mcap(source)
    target = Path(out) if out is not None else source.with_name(source.name + ".recovered")
    if target.exists():
        msg = f"{str(target)!r} already exists; choose another --out (nothing was written)"
        raise BagError(msg)
    report = RecoveryReport(str(source), str(target), file_bytes=mcap.stat().st_size)
    writer = Writer(target, version=8, storage_plugin=StoragePlugin.MCAP)
    try:
        writer.open()
    except Exception as err:
        msg = f"cannot create {str(target)!r}: {err}"
        raise BagError(msg) from err
    rebuild = _Rebuild(writer, report)
    try:
        with mcap.open("rb") as f:
            report.read_bytes = _read(f, rebuild)
    finally:
        writer.close()
    if not report.message_count:
        shutil.rmtree(target)  # our own, empty: nothing to keep
        report.output = ""
    return report


def _read(f: BinaryIO, rebuild: _Rebuild) -> int:
    """Feed every complete record of the open ``.mcap`` ``f`` to ``rebuild``; returns the
    end offset of the last complete record (the file size when the footer was reached)."""
    from mcap.records import Chunk, Footer
    from mcap.stream_reader import StreamReader, breakup_chunk

    report = rebuild.report
    reader = StreamReader(f, emit_chunks=True)
    good_end = len(MCAP_MAGIC)
    try:
        for rec in reader.records:
            if isinstance(rec, Chunk):
                try:
                    for inner in breakup_chunk(rec, validate_crc=True):
                        rebuild.record(inner)
                except Exception:  # a corrupt chunk: skip it, keep reading
                    report.skipped_records += 1
            else:
                rebuild.record(rec)
            good_end = f.tell()
            if isinstance(rec, Footer):
                return report.file_bytes
        report.stopped = "the file ended without a footer"
    except Exception as err:
        name = "the end of the file" if type(err).__name__ == "EndOfFile" else repr(err)
        report.stopped = f"{name} inside the record at byte {good_end}"
        good_end = _salvage_partial_chunk(f, good_end, rebuild)
    return good_end
