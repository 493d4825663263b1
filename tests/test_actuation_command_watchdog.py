"""The coil driver's setpoint watchdog on a fake clock (mreseat.actuation.command_watchdog).

No ROS. Times are binary fractions, so every clock difference is exact in floating point:
"at the timeout" and "one tick after it" mean exactly that.
"""

from __future__ import annotations

import math

import pytest

from mreseat.actuation.command_watchdog import DEFAULT_COMMAND_TIMEOUT_S, CommandWatchdog
from mreseat_core.errors import ParameterError

TIMEOUT_S = 2.0**-6  # 15.625 ms
TICK_S = 2.0**-10  # ~1 ms
T0 = 100.0


def test_default_timeout_is_20_ms() -> None:
    assert DEFAULT_COMMAND_TIMEOUT_S == 0.02
    assert CommandWatchdog().timeout_s == 0.02


def test_unarmed_before_the_first_command_and_after_a_zero_command() -> None:
    wd = CommandWatchdog(TIMEOUT_S, 2.0)
    assert wd.check(1e6) is False  # nothing commanded yet: nothing to de-energise
    assert wd.deadline_s() == math.inf
    assert wd.silent_s(1e6) == math.inf
    assert wd.offer(0.0, T0) == "valid"
    assert not wd.armed
    assert wd.check(T0 + 10.0) is False  # silence after 0 A: already the fail-safe state
    assert (wd.trips, wd.tripped) == (0, False)
    assert wd.silent_s(T0 + 10.0) == 10.0


def test_trips_exactly_after_the_timeout_not_before_and_once_per_silence() -> None:
    wd = CommandWatchdog(TIMEOUT_S, 2.0)
    assert wd.offer(1.5, T0) == "valid"
    assert wd.armed
    assert wd.deadline_s() == T0 + TIMEOUT_S
    # every tick up to and including the timeout: no trip
    for k in range(1, 17):
        assert wd.check(T0 + k * TICK_S) is False, k  # 16 ticks = 15.625 ms = the timeout
    assert wd.silent_s(T0 + 16 * TICK_S) == TIMEOUT_S
    assert not wd.tripped
    assert wd.check(T0 + 17 * TICK_S) is True  # the first instant past it
    assert (wd.tripped, wd.trips) == (True, 1)
    assert wd.deadline_s() == math.inf
    # the same silence is one trip however long it lasts
    assert wd.check(T0 + 18 * TICK_S) is False
    assert wd.check(T0 + 1000.0) is False
    assert wd.trips == 1
    assert wd.command_a == 1.5  # the last valid command is remembered


def test_commands_within_the_timeout_never_trip() -> None:
    wd = CommandWatchdog(TIMEOUT_S, 2.0)
    for k in range(1000):  # a command every 15.625 ms exactly: the gap is never > timeout
        now = T0 + k * TIMEOUT_S
        assert wd.check(now) is False
        assert wd.offer(1.0, now) == "valid"
    assert (wd.trips, wd.valid_commands) == (0, 1000)


def test_a_valid_command_resumes_and_rearms() -> None:
    wd = CommandWatchdog(TIMEOUT_S, 2.0)
    wd.offer(2.0, T0)
    assert wd.check(T0 + TIMEOUT_S + TICK_S)
    assert wd.offer(0.75, T0 + 1.0) == "resumed"
    assert not wd.tripped
    assert wd.command_a == 0.75
    assert wd.offer(0.5, T0 + 1.0 + TICK_S) == "valid"  # resumed once, then plain valid
    # a second silence is a second trip, timed from the last valid command
    last = T0 + 1.0 + TICK_S
    for k in range(17):
        assert wd.check(last + k * TICK_S) is False, k
    assert wd.check(last + 17 * TICK_S) is True
    assert wd.trips == 2
    # resuming with 0 A clears the trip and disarms
    assert wd.offer(0.0, last + 1.0) == "resumed"
    assert not wd.armed
    assert wd.check(last + 100.0) is False
    assert wd.trips == 2


@pytest.mark.parametrize(("command_a", "verdict"), [
    (math.nan, "non_finite"), (math.inf, "non_finite"), (-math.inf, "non_finite"),
    (2.0 + 2.0**-50, "out_of_range"), (7.5, "out_of_range"), (-1e-12, "out_of_range"),
])
def test_a_rejected_command_is_counted_not_obeyed_and_does_not_feed(
        command_a: float, verdict: str) -> None:
    wd = CommandWatchdog(TIMEOUT_S, 2.0)
    assert wd.offer(1.25, T0) == "valid"
    # garbage every tick: rejected, counted, the last valid command is held ...
    for k in range(1, 17):
        assert wd.offer(command_a, T0 + k * TICK_S) == verdict
        assert wd.check(T0 + k * TICK_S) is False
    assert wd.command_a == 1.25
    assert wd.rejected_commands == 16
    assert (wd.non_finite_commands if verdict == "non_finite"
            else wd.out_of_range_commands) == 16
    assert wd.valid_commands == 1
    # ... and the silence of *valid* commands trips on time, garbage or not
    assert wd.offer(command_a, T0 + 17 * TICK_S) == verdict
    assert wd.check(T0 + 17 * TICK_S) is True
    assert wd.since_message_s(T0 + 17 * TICK_S) == 0.0
    assert wd.silent_s(T0 + 17 * TICK_S) == 17 * TICK_S
    assert wd.last_rejected


def test_range_ends_are_valid() -> None:
    wd = CommandWatchdog(TIMEOUT_S, 1.8)
    assert wd.offer(0.0, T0) == "valid"
    assert wd.offer(-0.0, T0) == "valid"
    assert wd.offer(1.8, T0) == "valid"
    assert wd.offer(2.0, T0) == "out_of_range"  # a 1.8 A driver rejects the 2 A command
    assert wd.command_a == 1.8


def test_a_malformed_message_is_counted_and_does_not_feed() -> None:
    wd = CommandWatchdog(TIMEOUT_S, 2.0)
    wd.offer(1.0, T0)
    assert wd.offer_malformed(T0 + TICK_S, "12 bytes of nonsense") == "malformed"
    assert (wd.malformed_commands, wd.rejected_commands) == (1, 1)
    assert wd.last_rejected == "12 bytes of nonsense"
    assert wd.check(T0 + TIMEOUT_S + TICK_S) is True


def test_invalid_parameters_name_the_value() -> None:
    with pytest.raises(ParameterError, match="timeout_s"):
        CommandWatchdog(0.0, 2.0)
    with pytest.raises(ParameterError, match="max_current_a"):
        CommandWatchdog(0.02, -1.0)


def test_a_stall_of_the_driver_itself_defers_the_decision() -> None:
    """A check long after the previous one (the driver's process was stalled): commands
    queued meanwhile come first; without them the trip comes after the grace."""
    wd = CommandWatchdog(TIMEOUT_S, 2.0, stall_s=4 * TICK_S, grace_s=2 * TICK_S)
    wd.offer(1.0, T0)
    assert wd.check(T0 + TICK_S) is False
    # the driver stalls for 40 ticks; the commander went on sending meanwhile
    assert wd.check(T0 + 41 * TICK_S) is False  # decides nothing: queued commands first
    assert wd.check(T0 + 42 * TICK_S) is False  # still within the grace
    assert wd.stalled_checks == 2
    assert wd.offer(1.0, T0 + 42 * TICK_S) == "valid"  # the queue drains: no trip at all
    assert wd.check(T0 + 43 * TICK_S) is False
    assert wd.trips == 0
    # a stall during a real silence: the trip comes right after the grace
    assert wd.check(T0 + 90 * TICK_S) is False
    assert wd.check(T0 + 91 * TICK_S) is False
    assert wd.check(T0 + 92 * TICK_S) is False  # grace_until is inclusive
    assert wd.check(T0 + 93 * TICK_S) is True
    assert wd.trips == 1
