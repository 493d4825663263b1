"""Pacer: the plant's real-time schedule on a hand-set clock (no ROS); and the percentiles
of its timing samples.

At 1024 Hz the period 1/1024 s and every deadline t0 + k/1024 with t0 = 8 s are exact in
binary, so due counts, lateness and misses below are exact.
"""

from __future__ import annotations

import math
from collections import deque

import pytest

from mreseat.plant_loop.pacer import Pacer
from mreseat.plant_loop.stats import percentiles

RATE_HZ = 1024.0
DT = 1 / 1024
T0 = 8.0


def started() -> Pacer:
    pacer = Pacer(RATE_HZ)
    pacer.start(T0)
    return pacer


@pytest.mark.parametrize(("now_s", "due"), [
    (T0, 1),                 # step 0 is due at t0
    (T0 + 0.5 * DT, 1),
    (T0 + DT, 2),            # step 1 at t0 + dt
    (T0 + 3.75 * DT, 4),
    (T0 - 0.5 * DT, 0),      # before t0: nothing due
])
def test_due(now_s: float, due: int) -> None:
    assert started().due(now_s) == due


def test_deadlines_and_lateness() -> None:
    pacer = started()
    assert pacer.deadline_s(0) == T0
    assert pacer.deadline_s(5) == T0 + 5 * DT
    now = T0 + 3.25 * DT  # steps 0..3 caught up in one tick
    for k in range(4):
        pacer.taken(k, now)
    assert list(pacer.lateness_s) == [3.25 * DT, 2.25 * DT, 1.25 * DT, 0.25 * DT]
    assert pacer.deadline_misses == 3  # lateness > one period: steps 0, 1, 2


def test_a_step_exactly_one_period_late_is_not_a_miss() -> None:
    pacer = started()
    pacer.taken(2, T0 + 3 * DT)
    assert pacer.lateness_s[-1] == DT
    assert pacer.deadline_misses == 0
    pacer.taken(3, T0 + 4 * DT + DT / 64)
    assert pacer.deadline_misses == 1


def test_next_tick_and_idle_window() -> None:
    pacer = Pacer(RATE_HZ)
    assert pacer.next_tick_s == math.inf  # no tick before the schedule starts
    assert pacer.idle(1e9)
    pacer.start(T0)
    pacer.schedule(4)
    assert pacer.next_tick_s == T0 + 4 * DT
    assert pacer.idle_margin_s == 0.4 * DT
    assert pacer.idle(T0 + 3.5 * DT)       # 0.5 periods to go
    assert not pacer.idle(T0 + 3.75 * DT)  # 0.25 periods to go
    assert not pacer.idle(T0 + 5 * DT)     # overdue


def test_lateness_samples_are_bounded() -> None:
    pacer = Pacer(RATE_HZ, sample_capacity=2)
    for k in range(3):
        pacer.taken(k, k * DT + 0.25 * DT)
    assert list(pacer.lateness_s) == [0.25 * DT, 0.25 * DT]


def test_percentiles() -> None:
    values = deque(float(v) for v in range(1, 101))
    # numpy's default (linear) percentiles: p50 of 1..100 is 50.5; p99 lies at position
    # 0.99 * 99 = 98.01, between 99 and 100
    stats = percentiles("latency", values)
    assert stats == pytest.approx({"latency_p50_s": 50.5, "latency_p99_s": 99.01,
                                   "latency_max_s": 100.0}, abs=1e-12)
    newest = percentiles("x", values, last=10)  # 91..100: p99 at 0.99 * 9 = 8.91
    assert newest == pytest.approx({"x_p50_s": 95.5, "x_p99_s": 99.91, "x_max_s": 100.0},
                                   abs=1e-12)
    assert percentiles("x", values, last=1000)["x_p50_s"] == 50.5
    empty = percentiles("x", deque())
    assert list(empty) == ["x_p50_s", "x_p99_s", "x_max_s"]
    assert all(math.isnan(v) for v in empty.values())
