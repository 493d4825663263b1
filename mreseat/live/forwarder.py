"""The bounded queue between the bridge's DDS callbacks and its WebSocket server (ROS-free).

The DDS callback only :meth:`~Forwarder.offer`\\ s the received bytes (an append under a
lock: microseconds); a thread of the bridge process :meth:`~Forwarder.run`\\ s the sends. The
queue holds at most ``capacity`` messages: when the sending side falls behind (a slow
browser, a busy CPU) the **oldest** message is dropped, since a live view wants the latest
data, and counted. A send that raises is counted as failed with its reason kept, and the
forwarding goes on. The counters go to the bridge's ``/diagnostics``: nothing is lost
silently.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable
from typing import Generic, TypeVar

__all__ = ["Forwarder"]

T = TypeVar("T")


class Forwarder(Generic[T]):
    """A bounded FIFO of messages to send, with its counters.

    Parameters
    ----------
    capacity : int
        Most messages waiting (>= 1).

    Attributes
    ----------
    offered : int
        Messages handed to :meth:`offer`.
    dropped : int
        Messages dropped unsent because the queue was full (the oldest each time).
    forwarded : int
        Messages the send function took without raising.
    failed : int
        Messages whose send raised.
    last_error : str
        The last send failure (``""`` if none).
    """

    def __init__(self, capacity: int) -> None:
        if capacity < 1:
            msg = f"capacity={capacity!r} is out of range; expected an integer >= 1"
            raise ValueError(msg)
        self.capacity = capacity
        self._queue: deque[T] = deque()
        self._ready = threading.Condition(threading.Lock())
        self._closed = False
        self.offered = 0
        self.dropped = 0
        self.forwarded = 0
        self.failed = 0
        self.last_error = ""

    def __len__(self) -> int:
        return len(self._queue)

    def offer(self, item: T) -> bool:
        """Queue ``item``; returns False when the oldest message was dropped for it (or the
        forwarder is closed: the item is dropped)."""
        with self._ready:
            self.offered += 1
            if self._closed:
                self.dropped += 1
                return False
            kept = True
            if len(self._queue) >= self.capacity:
                self._queue.popleft()
                self.dropped += 1
                kept = False
            self._queue.append(item)
            self._ready.notify()
            return kept

    def take(self, timeout_s: float) -> T | None:
        """The oldest waiting message, waiting at most ``timeout_s``; None if none came (or
        the forwarder was closed and is empty)."""
        with self._ready:
            if not self._queue and not self._closed:
                self._ready.wait(timeout_s)
            return self._queue.popleft() if self._queue else None

    def send_one(self, item: T, send: Callable[[T], None]) -> bool:
        """Send ``item`` with ``send``, counting the outcome; True if it did not raise."""
        try:
            send(item)
        except Exception as err:  # any failure is counted and kept, never fatal
            self.failed += 1
            self.last_error = f"{type(err).__name__}: {err}"
            return False
        self.forwarded += 1
        return True

    def run(self, send: Callable[[T], None], poll_s: float = 0.1) -> None:
        """Send every queued message in order until :meth:`close` (the bridge's thread);
        what is still queued at the close is sent first."""
        while True:
            item = self.take(poll_s)
            if item is None:
                if self._closed:
                    return
                continue
            self.send_one(item, send)

    def close(self) -> None:
        """Stop :meth:`run` once the queue is empty; later offers are dropped (counted)."""
        with self._ready:
            self._closed = True
            self._ready.notify_all()
