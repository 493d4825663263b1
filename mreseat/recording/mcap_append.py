"""The recorder's write path: message records appended to rosbags' open MCAP chunk directly.

rosbags' ``McapWriter.write`` builds every message record from a fresh ``BytesIO`` with one
write per field, ``Writer.write`` looks the connection up in a list, and
``McapWriter.close_chunk`` writes each chunk's message index with two ``int.to_bytes``
calls per message; the recorder writes every message of the graph, in the graph's loop
when it runs in one process. :func:`bag_appender` returns a ``write(connection, log_ns,
data)`` that appends the MCAP message record (one ``struct`` pack) to the writer's open chunk
itself, keeps the storage's and the writer's counters, and closes a full chunk with one
``struct`` pack per index (:func:`_close_chunk`): the bag is byte for byte the one
``Writer.write`` makes (``tests/test_mcap_append.py``).

:attr:`BagAppender.flush` closes the open chunk (if it holds a message) and flushes the file
to the OS, on either path with the same bytes (``_close_chunk`` here, rosbags'
``McapWriter.close_chunk`` on the library path): the recorder calls it every
``chunk_period_s`` (0.1 s), so a SIGKILL loses only the open chunk, and the schemas and
channels (rosbags writes them into the first chunk) are in the file from the first flush.

That reaches into rosbags' internals (``McapWriter.chunk``, ``channel_stats``, the
``PendingChunk`` layout, ``Writer.counts``), so the direct path is taken only with the
rosbags version it was checked against, :data:`CHECKED_ROSBAGS_VERSION` (the pin of
``constraints.txt``), for an open, uncompressed MCAP writer that has every attribute it
touches. Otherwise :func:`bag_appender` returns rosbags' own ``Writer.write`` and the reason,
which the recorder logs once.

No rclpy import: this module is ROS-free (``tests/test_architecture.py``).
"""

from __future__ import annotations

import importlib.metadata
import struct
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from io import BytesIO
from typing import TYPE_CHECKING, Final, Literal, TypeAlias, cast

if TYPE_CHECKING:
    from rosbags.interfaces import Connection
    from rosbags.rosbag2 import Writer
    from rosbags.rosbag2.storage_mcap import McapWriter

__all__ = [
    "CHECKED_ROSBAGS_VERSION",
    "FAST_PATH",
    "LIBRARY_PATH",
    "AppendPath",
    "BagAppender",
    "WriteFunction",
    "bag_appender",
    "installed_rosbags_version",
]

CHECKED_ROSBAGS_VERSION: Final = "0.11.9"
"""The rosbags release whose MCAP writer the direct appending reproduces (constraints.txt)."""

AppendPath: TypeAlias = Literal["mcap-append", "rosbags-writer"]
FAST_PATH: Final = "mcap-append"
"""The records appended to the open chunk here."""
LIBRARY_PATH: Final = "rosbags-writer"
"""rosbags' own ``Writer.write``."""

WriteFunction: TypeAlias = Callable[["Connection", int, "bytes | memoryview"], None]
"""``write(connection, log_ns, data)``: one serialized message with its log time [ns]."""

_MCAP_MESSAGE = struct.Struct("<BQHIQQ")  # opcode, record length, channel, sequence, times
_MCAP_MESSAGE_FIXED = 2 + 4 + 8 + 8  # record bytes before the message data
_STORAGE_ATTRIBUTES = ("chunk", "chunks", "bio", "channel_stats", "message_start_time",
                       "message_end_time", "compression", "compressor", "close_chunk")
_WRITER_ATTRIBUTES = ("counts", "min_timestamp", "max_timestamp", "compression_mode")


@dataclass(frozen=True, slots=True)
class BagAppender:
    """How the recorder writes into one bag: the function, which path it is, and why."""

    write: WriteFunction
    path: AppendPath
    fallback_reason: str = ""
    """Why :data:`LIBRARY_PATH` was taken ('' on :data:`FAST_PATH`)."""
    flush: Callable[[], bool] = lambda: False
    """Close the open chunk if it holds a message and flush the file to the OS (both paths,
    the same bytes); True when a chunk was closed. The recorder calls it every
    ``chunk_period_s``: what a SIGKILL can lose is the open chunk."""


def installed_rosbags_version() -> str:
    """The installed rosbags distribution's version ('unknown' if it has no metadata)."""
    try:
        return importlib.metadata.version("rosbags")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def _fast_path_problem(writer: Writer) -> str:
    """Why the direct appending cannot serve ``writer`` ('' when it can)."""
    version = installed_rosbags_version()
    if version != CHECKED_ROSBAGS_VERSION:
        return (f"rosbags {version} is not {CHECKED_ROSBAGS_VERSION}, the version the "
                "direct MCAP appending was checked against")
    try:
        from rosbags.rosbag2.enums import CompressionMode
        from rosbags.rosbag2.storage_mcap import McapWriter, PendingChunk
    except ImportError as err:
        return f"rosbags' MCAP writer internals are not importable ({err})"
    storage = getattr(writer, "storage", None)
    if type(storage) is not McapWriter:
        return f"the bag's storage is {type(storage).__name__}, not an open McapWriter"
    missing = ([n for n in _STORAGE_ATTRIBUTES if not hasattr(storage, n)]
               + [n for n in _WRITER_ATTRIBUTES if not hasattr(writer, n)])
    if missing:
        return f"rosbags' writer lacks {missing}"
    if writer.compression_mode != CompressionMode.NONE:
        return f"the bag is compressed ({writer.compression_mode.name})"
    if not isinstance(storage.chunk, PendingChunk):
        return f"the writer's open chunk is a {type(storage.chunk).__name__}"
    return ""


def bag_appender(writer: Writer) -> BagAppender:
    """The write function for the open rosbags ``writer`` (see the module docstring).

    Parameters
    ----------
    writer : rosbags.rosbag2.Writer
        Opened (``open()`` called); connections may be added later.

    Returns
    -------
    BagAppender
        ``write`` equal in effect to ``writer.write`` (the same bag bytes), its path
        (:data:`FAST_PATH` or :data:`LIBRARY_PATH`) and, for the library path, the reason.
    """
    problem = _fast_path_problem(writer)
    if problem:
        return BagAppender(writer.write, LIBRARY_PATH, problem, _flush_function(writer, False))
    return BagAppender(_append_function(writer), FAST_PATH, "", _flush_function(writer, True))


def _flush_function(writer: Writer, fast: bool) -> Callable[[], bool]:
    """``flush()`` of :class:`BagAppender`: close the open chunk if it holds a message (with
    :func:`_close_chunk` on the fast path, rosbags' ``McapWriter.close_chunk`` otherwise:
    the same bytes) and flush the file object to the OS.

    A writer without an MCAP chunk (another storage or rosbags version) only flushes its
    file, if it has one."""
    storage = getattr(writer, "storage", None)
    close_chunk = getattr(storage, "close_chunk", None)

    def flush() -> bool:
        closed = False
        chunk = getattr(storage, "chunk", None)
        if chunk is not None and getattr(chunk, "msgs", None) and close_chunk is not None:
            if fast:
                _close_chunk(cast("McapWriter", storage))
            else:
                close_chunk()
            closed = True
        bio = getattr(storage, "bio", None)
        if bio is not None and hasattr(bio, "flush"):
            bio.flush()
        return closed

    return flush


def _append_function(writer: Writer) -> WriteFunction:
    """``writer.write`` for an open, uncompressed MCAP writer of rosbags 0.11.9."""
    storage = cast("McapWriter", writer.storage)  # checked by _fast_path_problem
    counts = writer.counts
    stats = storage.channel_stats
    pack = _MCAP_MESSAGE.pack
    fixed = _MCAP_MESSAGE_FIXED

    def write(connection: Connection, log_ns: int, data: bytes | memoryview) -> None:
        # rosbags.rosbag2.storage_mcap.McapWriter.write, same fields in the same order
        cid = connection.id
        if log_ns < storage.message_start_time:
            storage.message_start_time = log_ns
        if log_ns > storage.message_end_time:
            storage.message_end_time = log_ns
        stats[cid] += 1
        chunk = storage.chunk
        if log_ns < chunk.message_start_time:
            chunk.message_start_time = log_ns
        if log_ns > chunk.message_end_time:
            chunk.message_end_time = log_ns
        bio = chunk.bio
        chunk.msgs[cid].append((log_ns, bio.tell()))
        bio.write(pack(0x05, fixed + len(data), cid, 0, log_ns, log_ns))
        bio.write(data)
        if bio.tell() > 2**20:  # McapWriter.write's chunk size
            _close_chunk(storage)
        # rosbags.rosbag2.Writer.write: message counts and the bag's time span
        counts[cid] += 1
        if log_ns < writer.min_timestamp:
            writer.min_timestamp = log_ns
        if log_ns > writer.max_timestamp:
            writer.max_timestamp = log_ns

    return write


def _close_chunk(storage: McapWriter) -> None:
    """``McapWriter.close_chunk`` of rosbags 0.11.9 for an uncompressed chunk, same bytes.

    rosbags writes the message index with two ``int.to_bytes`` calls per message; here each
    channel's index is one ``struct.pack``. The chunk record, the message indexes and the
    chunk index are the ones rosbags writes.
    """
    from rosbags.rosbag2.storage_mcap import PendingChunk

    chunk = storage.chunk
    size = chunk.bio.tell()
    compression = storage.compression.encode()
    compressed = storage.compressor(chunk.bio.getvalue())
    head = (struct.pack("<QQQI", chunk.message_start_time, chunk.message_end_time, size, 0)
            + struct.pack("<I", len(compression)) + compression
            + struct.pack("<Q", len(compressed)))
    bio = storage.bio
    chunk_start = bio.tell()
    bio.write(struct.pack("<BQ", 0x06, len(head) + len(compressed)))
    bio.write(head)
    bio.write(compressed)
    chunk_end = bio.tell()
    offsets: list[tuple[int, int]] = []
    for cid, msgs in chunk.msgs.items():
        offsets.append((cid, bio.tell()))
        flat = [v for entry in msgs for v in entry]
        body = struct.pack(f"<HI{len(flat)}Q", cid, len(msgs) * 16, *flat)
        bio.write(struct.pack("<BQ", 0x07, len(body)))
        bio.write(body)
    index = [struct.pack("<QQQQI", chunk.message_start_time, chunk.message_end_time,
                         chunk_start, chunk_end - chunk_start, len(offsets) * 10)]
    index += [struct.pack("<HQ", cid, offset) for cid, offset in offsets]
    index.append(struct.pack("<QI", bio.tell() - chunk_end, len(compression)) + compression
                 + struct.pack("<QQ", len(compressed), size))
    rec = BytesIO()
    rec.write(b"".join(index))
    storage.chunks.append(rec)
    storage.chunk = PendingChunk(2**63 - 1, 0, BytesIO(), defaultdict(list))
