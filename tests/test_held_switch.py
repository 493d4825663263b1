"""The estimators' switching rule (mreseat_control.held_switch), against its statement."""

from __future__ import annotations

from mreseat_control.held_switch import HeldSwitch


def _run(switch: HeldSwitch, winners: list[tuple[int, bool]]) -> list[tuple[int, int]]:
    """Feed one (best, wins) per sample (checked every check_steps); the changes."""
    changes = []
    for k, (best, wins) in enumerate(winners):
        if switch._count_sample() and (new := switch._decide(best, wins)) is not None:
            changes.append((k, new))
    return changes


def test_a_winner_changes_it_after_its_hold_not_before_warmup_then_settles() -> None:
    switch = HeldSwitch(5, 1e-3, check_s=0.010, hold_s=0.050, settle_s=0.060, warmup_s=0.100)
    # 3 wins from the start: held from the first check (sample 9); 50 held at sample 49, but
    # the warm-up (100 samples) comes first
    assert _run(switch, [(3, True)] * 150) == [(99, 3)]
    assert switch.index == 3
    assert switch.switches == 1
    switch.reset()
    assert _run(switch, [(3, True)] * 100) == [(99, 3)]
    # 7 wins at once: held 50 samples after 50 more, but not within settle_steps (60) of
    # the change: at the 60th sample after it
    assert _run(switch, [(7, True)] * 300) == [(59, 7)]


def test_a_wandering_winner_or_a_lost_condition_restarts_the_hold() -> None:
    switch = HeldSwitch(0, 1e-3, check_s=0.010, hold_s=0.040, settle_s=0.010, warmup_s=0.0)
    wandering = [(1 + (k // 10) % 2, True) for k in range(400)]  # 1, 2, 1, 2 ... per check
    assert _run(switch, wandering) == []
    switch.reset()
    interrupted = ([(1, True)] * 30 + [(1, False)] * 10) * 10  # 3 checks held, then lost
    assert _run(switch, interrupted) == []
    assert _run(switch, [(0, True)] * 100) == []  # the present index never "wins"
    switch.reset()
    assert _run(switch, [(2, True)] * 40) == [(39, 2)]
    switch.reset()
    assert (switch.index, switch.switches, switch.steps) == (0, 0, 0)
    assert (switch.check_steps, switch.hold_steps, switch.warmup_steps) == (10, 40, 0)
