"""Fixtures shared by the test modules."""

from __future__ import annotations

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


@pytest.fixture
def context(monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    """An initialised rclpy context of its own: a random ROS domain, localhost discovery."""
    rclpy = pytest.importorskip("rclpy")
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=random_domain_id())
    yield ctx
    rclpy.try_shutdown(context=ctx)
