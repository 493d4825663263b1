"""Which published state a reply answers, and how long it took (the plant's latencies)."""

from __future__ import annotations

from collections import deque

__all__ = ["ReplyPairing"]


class ReplyPairing:
    """Pairs the replies on one topic with the states the plant published, oldest first.

    The controller answers every state once, in order, on reliable topics, so in real time
    a reply (a ``coil/current_cmd`` or ``coil/current`` message, which carry no sequence
    number) is paired with the oldest state still awaiting one (:meth:`answer`): a reply
    later than the next step is still measured, not dropped. A state left unanswered for
    longer than ``horizon_s`` (one the controller never got, e.g. after a stall longer than
    the topic's history) is dropped from the pairing and counted in :attr:`expired`;
    otherwise every later reply would be paired with a state that many steps older. A reply
    with no state awaiting it is *late* (:attr:`late`: discarded, the reply to a state that
    timed out) when a state expired less than ``horizon_s`` before it, else it counts in
    :attr:`unmatched`; either way it is never paired with a later state.

    In lock-step the plant itself knows which state a reply answers (the newest, the only
    one it waits for) and records it with :meth:`record` / :meth:`record_unmatched`.

    Parameters
    ----------
    horizon_s : float
        Age [s] beyond which an unanswered state is no longer paired.
    pending_capacity : int
        Most unanswered states kept (the oldest is forgotten beyond it, not counted).
    sample_capacity : int
        Most latency samples kept (the newest).
    """

    def __init__(self, horizon_s: float, *, pending_capacity: int = 10_000,
                 sample_capacity: int = 200_000) -> None:
        self.horizon_s = horizon_s
        self.pending: deque[float] = deque(maxlen=pending_capacity)
        """Publish times [s] of the states awaiting a reply, oldest first."""
        self.latencies_s: deque[float] = deque(maxlen=sample_capacity)
        """Publish-to-reply times [s] of the paired replies, in arrival order."""
        self.matched = 0
        self.unmatched = 0
        self.expired = 0
        self.late = 0
        self._expired_at_s = -float("inf")
        """Wall time [s] at which the newest expired state timed out (publish + horizon)."""

    def sent(self, sent_s: float) -> None:
        """A state was published at ``sent_s`` [s] and awaits its reply."""
        self.pending.append(sent_s)

    def answer(self, now_s: float) -> None:
        """A reply arrived at ``now_s`` [s]: pair it with the oldest state within the horizon."""
        pending = self.pending
        before_s = now_s - self.horizon_s
        while pending and pending[0] < before_s:
            self._expired_at_s = pending.popleft() + self.horizon_s
            self.expired += 1
        if pending:
            self.latencies_s.append(now_s - pending.popleft())
            self.matched += 1
        elif now_s - self._expired_at_s <= self.horizon_s:
            self.late += 1
        else:
            self.unmatched += 1

    def record(self, latency_s: float) -> None:
        """A reply the caller paired with its state, ``latency_s`` [s] after the publish."""
        self.latencies_s.append(latency_s)
        self.matched += 1

    def record_unmatched(self) -> None:
        """A reply the caller found no state for (e.g. a second reply to one state)."""
        self.unmatched += 1

    def record_late(self) -> None:
        """A reply the caller discarded: its state had timed out."""
        self.late += 1
