"""Fixtures shared by the test modules."""

from __future__ import annotations

import random
from collections.abc import Iterator
from typing import Any

import pytest


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under pytest-xdist (``make test``: ``-n 2 --dist loadgroup``) every ROS test is in
    one group, so they run one after the other on one worker (graphs that share the CPU
    with each other miss their real-time rules); the ROS-free tests run on the other."""
    for item in items:
        if item.get_closest_marker("ros") is not None:
            item.add_marker(pytest.mark.xdist_group("ros"))


@pytest.fixture
def context(monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    """An initialised rclpy context of its own: a random ROS domain, localhost discovery."""
    rclpy = pytest.importorskip("rclpy")
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=random.SystemRandom().randint(1, 200))
    yield ctx
    rclpy.try_shutdown(context=ctx)
