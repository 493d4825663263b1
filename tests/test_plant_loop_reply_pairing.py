"""ReplyPairing: which published state a command or measured current answers (no ROS).

Times are multiples of 1/1024 s or 1/4 s (exact in binary), so the expected latencies are
exact.
"""

from __future__ import annotations

import pytest

from mreseat.plant_loop.reply_pairing import ReplyPairing

DT = 1 / 1024


def test_replies_pair_with_the_oldest_state_in_order() -> None:
    pairing = ReplyPairing(0.1)
    for k in range(3):
        pairing.sent(k * DT)
    pairing.answer(1.5 * DT)  # a late reply (after state 1 went out) still answers state 0
    pairing.answer(2.5 * DT)
    assert list(pairing.latencies_s) == [1.5 * DT, 1.5 * DT]
    assert list(pairing.pending) == [2 * DT]
    pairing.answer(2.75 * DT)
    assert list(pairing.latencies_s) == [1.5 * DT, 1.5 * DT, 0.75 * DT]
    assert (pairing.matched, pairing.unmatched, pairing.expired) == (3, 0, 0)


def test_a_reply_with_no_state_awaiting_it_is_unmatched() -> None:
    pairing = ReplyPairing(0.1)
    pairing.answer(1.0)
    pairing.sent(2.0)
    pairing.answer(2.0 + DT)
    pairing.answer(2.0 + 2 * DT)  # a second reply to the one state
    assert (pairing.matched, pairing.unmatched) == (1, 2)
    assert list(pairing.latencies_s) == [DT]


def test_states_unanswered_beyond_the_horizon_expire() -> None:
    pairing = ReplyPairing(0.25)
    for t in (0.0, 0.25, 0.5, 0.5 + DT):  # the first two were never answered (lost)
        pairing.sent(t)
    # at 0.75 the horizon starts at 0.5: 0.0 and 0.25 are older and expire; the state sent
    # exactly at 0.5 is as old as the horizon, still paired
    pairing.answer(0.75)
    assert pairing.expired == 2
    assert list(pairing.latencies_s) == [0.25]
    assert list(pairing.pending) == [0.5 + DT]
    # a reply after the remaining state's horizon: it expires, the reply is unmatched
    pairing.answer(2.0)
    assert pairing.expired == 3
    assert (pairing.matched, pairing.unmatched) == (1, 1)
    assert not pairing.pending


def test_a_reply_after_its_state_timed_out_is_late_never_paired_later() -> None:
    """A reply that finds no state within the horizon, less than a horizon after one timed
    out, is the timed-out state's own: discarded and counted late; the next reply pairs with
    the next state, its own (no shift)."""
    pairing = ReplyPairing(0.25)
    pairing.sent(0.0)  # times out at 0.25
    pairing.answer(0.5)  # 0.25 after the time-out: still its (late) reply
    assert (pairing.expired, pairing.late, pairing.unmatched, pairing.matched) == (1, 1, 0, 0)
    pairing.sent(0.75)
    pairing.answer(0.75 + DT)
    assert list(pairing.latencies_s) == [DT]
    pairing.answer(0.75 + 2 * DT)  # nothing timed out lately: an extra reply, unmatched
    assert (pairing.late, pairing.unmatched) == (1, 1)
    pairing.record_late()
    assert pairing.late == 2


def test_recorded_pairs_and_capacities() -> None:
    pairing = ReplyPairing(0.1, pending_capacity=3, sample_capacity=2)
    pairing.record(0.5)
    pairing.record(0.25)
    pairing.record(0.125)
    pairing.record_unmatched()
    assert list(pairing.latencies_s) == [0.25, 0.125]  # the newest two kept
    assert (pairing.matched, pairing.unmatched) == (3, 1)
    for k in range(5):
        pairing.sent(k * DT)
    assert list(pairing.pending) == [2 * DT, 3 * DT, 4 * DT]  # the oldest forgotten


@pytest.mark.parametrize("horizon_s", [0.001, 1.0])
def test_no_state_no_expiry(horizon_s: float) -> None:
    pairing = ReplyPairing(horizon_s)
    pairing.answer(100.0)
    assert (pairing.matched, pairing.unmatched, pairing.expired) == (0, 1, 0)
