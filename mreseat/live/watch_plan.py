"""Which topics the connected Foxglove clients watch (ROS-free).

The bridge reads a topic from DDS only while at least one client is subscribed to its
channel (as ``foxglove_bridge`` does): with the Foxglove app closed the bridge receives
nothing and costs the graph nothing. The WebSocket server reports subscriptions from its own
threads (:meth:`WatchPlan.subscribe` / :meth:`~WatchPlan.unsubscribe`); the node's executor
applies :meth:`~WatchPlan.changes` on a timer, so ROS subscriptions are only ever created and
destroyed in the executor's thread.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Set

__all__ = ["WatchPlan"]


class WatchPlan:
    """Clients per topic; ``watch_all`` reads every topic whether watched or not."""

    def __init__(self, topics: Iterable[str], *, watch_all: bool = False) -> None:
        self.topics = tuple(topics)
        self.watch_all = watch_all
        self._clients: dict[str, set[int]] = {t: set() for t in self.topics}
        self._lock = threading.Lock()

    def _check(self, topic: str) -> set[int]:
        try:
            return self._clients[topic]
        except KeyError:
            msg = f"topic {topic!r} is not served; expected one of {list(self.topics)}"
            raise KeyError(msg) from None

    def subscribe(self, client_id: int, topic: str) -> None:
        """Client ``client_id`` subscribed to ``topic``'s channel."""
        with self._lock:
            self._check(topic).add(client_id)

    def unsubscribe(self, client_id: int, topic: str) -> None:
        """Client ``client_id`` unsubscribed from ``topic`` (or disconnected)."""
        with self._lock:
            self._check(topic).discard(client_id)

    def watchers(self, topic: str) -> int:
        """How many clients watch ``topic``."""
        with self._lock:
            return len(self._check(topic))

    def wanted(self) -> frozenset[str]:
        """The topics to read now."""
        with self._lock:
            if self.watch_all:
                return frozenset(self.topics)
            return frozenset(t for t, c in self._clients.items() if c)

    def changes(self, reading: Set[str]) -> tuple[list[str], list[str]]:
        """``(to_read, to_stop)``, in table order, given the topics read now."""
        wanted = self.wanted()
        return ([t for t in self.topics if t in wanted and t not in reading],
                [t for t in self.topics if t in reading and t not in wanted])
