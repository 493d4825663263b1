"""Fixtures shared by the test modules."""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

import pytest
from _ros_harness import random_domain_id

LOCKSTEP_ONLY_MODULES = frozenset({"test_demo", "test_demo_unchanged", "test_floor_injection",
                                   "test_foxglove_bridge", "test_run_paths",
                                   "test_launch_progress", "test_newcomer_errors"})
"""ROS test modules that run lock-step graphs only: their results do not depend on the CPU
they get (the plant paces the loop), so they may run beside the real-time tests. A single
test of another module says the same with the ``lockstep`` marker."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under pytest-xdist (``make test``: ``-n 2 --dist loadgroup``) every ROS test that runs
    a real-time graph or times a fault is in one group, so they run one after the other on
    one worker (two such graphs sharing the CPU miss their real-time rules); the ROS-free
    tests and the lock-step-only graphs run on the other or beside them. The lock-step tests
    of a module that also holds real-time ones stay together in a group of their own (their
    module-scoped fixtures, a recorded run, are then made once)."""
    for item in items:
        if item.get_closest_marker("ros") is None:
            continue
        module = item.module.__name__ if item.module is not None else ""
        if module in LOCKSTEP_ONLY_MODULES:
            continue
        if item.get_closest_marker("lockstep") is not None:
            item.add_marker(pytest.mark.xdist_group(f"lockstep-{module}"))
            continue
        item.add_marker(pytest.mark.xdist_group("ros"))
        # real-time graphs and fault timings depend on the CPU a shared VM gives: one more
        # run on a failure (pytest-rerunfailures; the summary names it RERUN), as ROS
        # 2's CI retests; a law or bound that is wrong fails both runs
        if item.get_closest_marker("flaky") is None:
            item.add_marker(pytest.mark.flaky(reruns=REALTIME_RERUNS))


REALTIME_RERUNS = 1
"""Extra runs of a failed test of the real-time group (none for the others)."""

REALTIME_GROUP_NICE = -10
"""Nice value of a test of the serial real-time group (and of every process it starts), when the
suite may raise priorities (root, as in CI). The real-time graphs then get the CPU before
the other worker's tests (a process pool, a Dask cluster, lock-step graphs of six busy
processes), as a real bench runs its loop above the rest of the machine; a CI run failed
when the other worker's tests took the plant's CPU (50 ticks in 1.17 s)."""


@pytest.fixture(autouse=True)
def _realtime_group_first(request: pytest.FixtureRequest) -> Iterator[None]:
    """Raise the priority of a test of the ``ros`` xdist group for its duration."""
    group = request.node.get_closest_marker("xdist_group")
    if group is None or tuple(group.args[:1]) != ("ros",):
        yield
        return
    before = os.getpriority(os.PRIO_PROCESS, 0)
    try:
        os.setpriority(os.PRIO_PROCESS, 0, REALTIME_GROUP_NICE)
    except PermissionError:  # not root: the tests run at the ordinary priority
        yield
        return
    try:
        yield
    finally:
        os.setpriority(os.PRIO_PROCESS, 0, before)


@pytest.fixture
def context(monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    """An initialised rclpy context of its own: a random ROS domain, localhost discovery."""
    rclpy = pytest.importorskip("rclpy")
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=random_domain_id())
    yield ctx
    rclpy.try_shutdown(context=ctx)
