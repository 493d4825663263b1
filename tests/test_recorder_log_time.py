"""The recorder's log time of a message with a bad stamp (ROS-free: LogClock)."""

from __future__ import annotations

import struct

from mreseat.recording.log_time import FUTURE_MARGIN_NS, LogClock
from mreseat.recording.stamps import STAMP

WALL_NS = 1_800_000_000 * 10**9  # the test's wall clock


def _cdr(sec: int, nanosec: int) -> bytes:
    return b"\x00\x01\x00\x00" + STAMP.pack(sec, nanosec) + b"\x05\x00\x00\x00world\x00"


def test_good_stamps_are_the_log_time_and_header_less_messages_get_the_latest() -> None:
    clock = LogClock(lambda: WALL_NS)
    assert clock.from_bytes(_cdr(7, 250_000_001), 4) == 7_250_000_001
    assert clock.from_bytes(_cdr(3, 0), 4) == 3_000_000_000  # older: fine, latest kept
    assert clock.from_bytes(b"\x00\x01\x00\x00" + bytes(8), None) == 7_250_000_001
    assert clock.bad_stamps == 0
    # a wall-clock stamp (real time, ros2 bag record style) is a time too
    assert clock.from_stamp(WALL_NS // 10**9, 5) == WALL_NS + 5


def test_unusable_stamps_get_the_latest_stamp_and_are_counted() -> None:
    clock = LogClock(lambda: WALL_NS)
    assert clock.from_bytes(b"\x00\x01", 4) == 0  # too short, before any stamp: 0
    assert clock.from_bytes(_cdr(2, 0), 4) == 2_000_000_000
    cases = [
        _cdr(-1, 0),  # stamp -1: the one that killed the recorder (uint64 packing)
        _cdr(-2**31, 999_999_999),
        _cdr(4, 1_000_000_000),  # nanosec out of range
        _cdr(2**31 - 1, 0),  # year 2038: more than a day ahead of the wall clock
        struct.pack("<4sii", b"\x00\x01\x00\x00", -5, -5),  # garbage
        b"\xff" * 7,
    ]
    for k, data in enumerate(cases, start=1):
        assert clock.from_bytes(data, 4) == 2_000_000_000
        assert clock.bad_stamps == k + 1
        assert clock.last_problem
    assert clock.latest_ns == 2_000_000_000  # never poisoned by a bad stamp
    ahead = WALL_NS + FUTURE_MARGIN_NS
    assert clock.from_stamp(ahead // 10**9, 0) == ahead  # exactly the margin: usable
    assert clock.from_stamp(ahead // 10**9 + 1, 0) == ahead
    assert clock.bad_stamps == len(cases) + 2
