"""Issue 12: a flood is rate-limited at the subscriber, counted and reported; a stranger
publishing on a loop topic is named (``mreseat.runtime.input_guard``, ROS-free)."""

from __future__ import annotations

import pytest

from mreseat.runtime.input_guard import InputGuard, input_burst, input_rate_hz, join_problems
from mreseat_core.errors import ParameterError


def test_a_flood_is_admitted_at_the_limit_rate_and_the_rest_counted() -> None:
    """20 kmsg/s for 2 s against a 2 kHz limit with a bucket of 100: exactly
    100 + 2000 * 2 s (the bucket, then the refill; closed form of the token bucket) pass."""
    guard = InputGuard("/coil/current_cmd", 2000.0, burst=100)
    n = 40_000
    admitted = sum(guard.admit(k / 20_000.0) for k in range(n))
    refill = round((n - 1) / 20_000.0 * 2000.0)
    assert abs(admitted - (100 + refill)) <= 1
    assert guard.rate_limited == n - admitted
    assert guard.admitted == admitted  # what arrived = admitted + rate_limited
    assert "over the rate limit of 2000 msg/s dropped" in guard.problem()


def test_a_healthy_input_at_the_loop_rate_is_never_limited() -> None:
    """1 kHz against a 2 kHz limit, with a 50 ms stall whose backlog arrives at once."""
    guard = InputGuard("/suspension/state", 2000.0, burst=100)
    times = [k * 1e-3 for k in range(1000)] + [1.05] * 50 + [1.05 + k * 1e-3 for k in range(1000)]
    assert all(guard.admit(t) for t in times)
    assert guard.rate_limited == 0
    assert guard.problem() == ""


def test_lock_step_inputs_have_no_rate_limit() -> None:
    assert input_rate_hz(2.0, 1000.0, realtime=False) is None
    assert input_rate_hz(0.0, 1000.0, realtime=True) is None
    assert input_rate_hz(2.0, 1000.0, realtime=True) == 2000.0
    guard = InputGuard("/x", None)
    assert all(guard.admit(0.0) for _ in range(10_000))
    assert guard.admitted == 10_000


def test_a_second_publisher_is_named() -> None:
    guard = InputGuard("/coil/current_cmd", None)
    guard.census(["/controller"])
    assert guard.problem() == ""
    guard.census(["/controller", "/intruder"])
    guard.census(["/controller"])  # gone again: still reported (it was there)
    assert guard.most_publishers == 2
    assert guard.problem() == ("2 publishers on /coil/current_cmd (expected 1): "
                               "/controller, /intruder")
    assert join_problems("watchdog tripped", guard.problem()).startswith("watchdog tripped; 2 ")
    assert join_problems("", "") == ""


@pytest.mark.parametrize("rate", [0.0, -1.0, float("nan"), float("inf")])
def test_a_bad_rate_is_refused_by_name(rate: float) -> None:
    with pytest.raises(ParameterError, match=r"max_rate_hz=.* for '/x' is out of range"):
        InputGuard("/x", rate)


def test_a_stall_backlog_of_a_second_is_admitted_not_a_flood() -> None:
    """The nodes' burst is one second of the loop (at least 100): a node stalled for 0.5 s at
    1 kHz receives its 500 queued messages at once and drops none; a flood beyond the mean
    rate is still limited after that second's worth."""
    assert input_burst(1000.0) == 1000
    assert input_burst(50.0) == 100
    guard = InputGuard("/coil/current_cmd", input_rate_hz(2.0, 1000.0, True),
                       burst=input_burst(1000.0))
    t = 0.0
    for _ in range(2000):  # healthy, 1 kHz
        assert guard.admit(t)
        t += 1e-3
    t += 0.5  # the node's own stall: 500 messages queued, delivered back to back
    assert all(guard.admit(t) for _ in range(500))
    assert guard.rate_limited == 0
    # then 5000 more at once, a flood: the bucket's 500 left pass, the rest is counted
    admitted = sum(guard.admit(t) for _ in range(5000))
    assert admitted == 500
    assert guard.rate_limited == 4500
