"""Where a serialized message carries its stamp: the recorder's log time, without parsing.

A message whose first field is a ``std_msgs/Header`` (AccelStamped, JointTrajectory,
DiagnosticArray, Imu, ...) or the ``builtin_interfaces/Time`` of ``rosgraph_msgs/Clock``
has its stamp right after the 4-byte CDR encapsulation header: ``sec`` (int32) then
``nanosec`` (uint32), little endian in the graph's messages (:data:`STAMP`).

The message definitions come from a rosbags typestore (the recorder's, Jazzy's), so this
module is ROS-free (``tests/test_architecture.py``).
"""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING, Final

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore

__all__ = ["STAMP", "stamp_offset"]

STAMP: Final = struct.Struct("<iI")
"""``builtin_interfaces/Time`` in little-endian CDR: ``sec`` [s], ``nanosec`` [ns]."""

_CDR_HEADER = 4  # encapsulation: representation id, options
_HEADER_TYPE = "std_msgs/msg/Header"
_CLOCK_TYPE = "rosgraph_msgs/msg/Clock"


def stamp_offset(msg_type: str, typestore: Typestore) -> int | None:
    """Byte offset of the stamp a CDR message of ``msg_type`` starts with, or None.

    Parameters
    ----------
    msg_type : str
        ``package/msg/Name``.
    typestore : rosbags.typesys.store.Typestore
        Knows the message definitions (a type it does not know has no stamp offset).

    Returns
    -------
    int or None
        4 for ``rosgraph_msgs/msg/Clock`` and for a type whose first field is a
        ``std_msgs/msg/Header``; None otherwise (the recorder then uses the latest stamp).
    """
    if msg_type == _CLOCK_TYPE:
        return _CDR_HEADER
    definition = typestore.fielddefs.get(msg_type)
    if definition is None:
        return None
    fields = definition[1]
    if fields and fields[0][1][1] == _HEADER_TYPE:
        return _CDR_HEADER
    return None
