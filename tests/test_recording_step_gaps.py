"""mreseat.recording.step_gaps: lost states from the gaps in their step stamps (no ROS)."""

from __future__ import annotations

from mreseat.recording.step_gaps import StepGaps

STEP_NS = 1_000_000  # 1 kHz


def test_a_contiguous_stream_loses_nothing() -> None:
    gaps = StepGaps(1000.0)
    assert [gaps.feed(k * STEP_NS) for k in range(100)] == [0] * 100
    assert (gaps.lost, gaps.gaps, gaps.largest_gap_steps, gaps.out_of_order) == (0, 0, 0, 0)


def test_gaps_are_counted_by_the_steps_they_miss() -> None:
    gaps = StepGaps(1000.0)
    steps = [0, 1, 2, 113, 114, 116, 117]  # 110 states missing (3..112), then one (115)
    assert [gaps.feed(k * STEP_NS) for k in steps] == [0, 0, 0, 110, 0, 1, 0]
    assert (gaps.lost, gaps.gaps, gaps.largest_gap_steps) == (111, 2, 110)


def test_repeats_and_reordering_are_not_losses() -> None:
    gaps = StepGaps(1000.0)
    for k in (0, 1, 1, 0, 2):
        gaps.feed(k * STEP_NS)
    assert (gaps.lost, gaps.out_of_order) == (0, 2)


def test_stamps_round_to_the_step() -> None:
    gaps = StepGaps(1024.0)  # a period of 976562.5 ns: stamps rounded to the ns
    assert [gaps.feed(round(k * 1e9 / 1024)) for k in (0, 1, 2, 4)] == [0, 0, 0, 1]


def test_missing_commands_are_counted_against_the_states_they_answer() -> None:
    """One command per state (the contract): 300 steps (50 of them lost) answered by 280
    commands is 19 missing beyond the one in flight; the fail-safe's commands after the
    end-of-run marker do not hide a loss."""
    from mreseat.recording.command_tally import IN_FLIGHT, CommandTally

    tally = CommandTally()
    for k in range(300):
        if 100 <= k < 150:
            continue
        tally.state(lost_before=50 if k == 150 else 0)
    for _ in range(280):
        tally.command()
    tally.end()
    for _ in range(3):
        tally.command()
    assert (tally.steps, tally.commands) == (300, 280)
    assert tally.missing == 300 - 280 - IN_FLIGHT == 19
    healthy = CommandTally()
    for _ in range(10):
        healthy.state()
        healthy.command()
    healthy.state()  # its answer still in flight
    assert healthy.missing == 0
