"""The controller's input watchdog on a fake clock (mreseat.actuation.stale_input, no ROS)."""

from __future__ import annotations

import math

import pytest

from mreseat.actuation.stale_input import StaleInput, StaleTrip, check_period_s
from mreseat_core.errors import ParameterError

# Binary fractions: every clock difference below is exact in floating point, so "exactly
# at the timeout" and "one ulp-free step after it" mean what they say.
TIMEOUT_S = 2.0**-6  # 15.625 ms
TICK_S = 2.0**-10  # ~1 ms


def test_not_armed_before_the_first_input() -> None:
    watch = StaleInput(TIMEOUT_S)
    assert watch.check(1e6) is None
    assert (watch.trips, watch.stale, watch.age_s(1e6)) == (0, False, None)


def test_trips_exactly_after_the_timeout_and_once_per_silence() -> None:
    watch = StaleInput(TIMEOUT_S)
    assert watch.feed(10.0) is False
    assert watch.check(10.0 + TIMEOUT_S) is None  # age == timeout: still fresh
    assert not watch.stale
    trip = watch.check(10.0 + TIMEOUT_S + TICK_S)
    assert trip == StaleTrip(age_s=TIMEOUT_S + TICK_S, trip=1)
    assert watch.stale
    # the same silence trips once, however long it lasts
    assert watch.check(10.0 + TIMEOUT_S + 2 * TICK_S) is None
    assert watch.check(20.0) is None
    assert (watch.trips, watch.resumes) == (1, 0)
    assert watch.max_age_s == 10.0


def test_inputs_within_the_timeout_never_trip() -> None:
    watch = StaleInput(TIMEOUT_S)
    now = 0.0
    for _ in range(1000):
        assert watch.feed(now) is False
        assert watch.check(now + TIMEOUT_S) is None
        now += TIMEOUT_S  # the largest accepted gap, every time
    assert (watch.trips, watch.stale, watch.max_age_s) == (0, False, TIMEOUT_S)


def test_resumes_on_the_next_input_and_counts_each_trip() -> None:
    watch = StaleInput(TIMEOUT_S)
    watch.feed(0.0)
    assert watch.check(0.5) == StaleTrip(age_s=0.5, trip=1)
    assert watch.feed(0.75) is True  # the input is back: resume
    assert (watch.stale, watch.resumes, watch.age_s(0.75)) == (False, 1, 0.0)
    assert watch.feed(0.75 + TICK_S) is False  # an ordinary input after the resume
    assert watch.check(0.75 + TICK_S + TIMEOUT_S) is None
    assert watch.check(1.0) == StaleTrip(age_s=1.0 - 0.75 - TICK_S, trip=2)
    assert watch.feed(1.25) is True
    assert (watch.trips, watch.resumes, watch.stale) == (2, 2, False)


def test_the_detection_delay_is_bounded_by_timeout_plus_one_check_period() -> None:
    """A caller checking every check_period_s trips within timeout_s + check_period_s of
    the last input, whatever the phase of its checks against the input."""
    period_s = check_period_s(TIMEOUT_S)
    assert period_s == TIMEOUT_S / 4
    for phase_s in (0.0, 2.0**-12, 2.0**-9, period_s - 2.0**-14):
        watch = StaleInput(TIMEOUT_S)
        watch.feed(1.0)
        k = 0
        while (trip := watch.check(1.0 + phase_s + k * period_s)) is None:
            k += 1
        delay_s = phase_s + k * period_s
        assert TIMEOUT_S < delay_s <= TIMEOUT_S + period_s, phase_s
        assert trip.age_s == delay_s


def test_check_period() -> None:
    assert check_period_s(0.02) == 0.005  # the controller node's default: 5 ms
    assert check_period_s(0.002) == 0.001
    assert check_period_s(1.0) == 0.25


@pytest.mark.parametrize("bad", [0.0, -0.02, math.inf, math.nan])
def test_timeout_must_be_positive_and_finite(bad: float) -> None:
    with pytest.raises(ParameterError, match=r"timeout_s=.* is out of range"):
        StaleInput(bad)



def test_disarm_after_an_end_of_run_no_trip_until_the_next_input() -> None:
    """The plant's end-of-run marker disarms the watchdog: a silence after it never trips
    (nor does one during a trip resume it); the next input arms it again."""
    watch = StaleInput(TIMEOUT_S)
    watch.feed(10.0)
    watch.disarm()
    assert watch.check(10.0 + 100 * TIMEOUT_S) is None
    assert (watch.trips, watch.stale, watch.age_s(11.0)) == (0, False, None)
    watch.feed(20.0)  # a new run
    assert watch.check(20.0 + TIMEOUT_S + TICK_S) == StaleTrip(age_s=TIMEOUT_S + TICK_S, trip=1)
    watch.disarm()  # a marker during a trip: no longer stale, not a resume
    assert (watch.stale, watch.resumes) == (False, 0)
    assert watch.feed(30.0) is False
