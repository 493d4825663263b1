"""The plant's ``/diagnostics`` level: OK for a healthy run, WARN degraded, ERROR a fault.

The thresholds are named constants, each with the healthy values that justify it; a
healthy run on the development VM (a loaded 2-vCPU VM, docs/node_graph.md's benchmark
rounds) stays OK.

``error``
    The run ended on a fault (a silent node, a failed step, no graph, no floor), or a
    real-time input is silent now (:class:`~mreseat.plant_loop.silence.SilenceWatch`).
``warn``
    Degraded: a silence that has ended (the node came back), bad messages, replies that came
    after their state timed out (``late_replies``), or more deadline misses than
    :data:`DEADLINE_MISSES_WARN_PER_10000` once :data:`DEADLINE_MISSES_MIN_STEPS` steps were
    taken.
``ok``
    Otherwise.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["DEADLINE_MISSES_MIN_STEPS", "DEADLINE_MISSES_WARN_PER_10000", "plant_status"]

DEADLINE_MISSES_WARN_PER_10000 = 1500.0
"""Real time: WARN above this many deadline misses per 10 000 steps (15 % of the steps more
than a period late). Healthy runs on the development VM (docs/node_graph.md's benchmark
rounds): 2.7-227 per 10 000 in most configurations, 618 in this tree's worst (separate
processes at 13 % steal time), 1012 in the previous tree's worst; 1500 is above all of them.
"""

DEADLINE_MISSES_MIN_STEPS = 1000
"""The deadline-miss rate is judged only after this many steps (1 s at 1 kHz): the first
steps after the start are late while the processes warm up."""


def plant_status(*, fault: str, silent: Sequence[str], silences: int, bad_messages: int,
                 late_replies: int, deadline_misses: int, steps: int) -> tuple[str, str]:
    """``(level, message)`` of the plant's status (see the module docstring).

    ``fault``: why the run ended (``""`` while it runs or after a clean end); ``silent``:
    the descriptions of the inputs silent now; ``silences``: silences detected so far.
    """
    if fault:
        return "error", fault
    if silent:
        return "error", "; ".join(silent)
    problems: list[str] = []
    if silences:
        problems.append(f"{silences} silence(s) of an input, resumed")
    if bad_messages:
        problems.append(f"{bad_messages} bad message(s)")
    if late_replies:
        problems.append(f"{late_replies} late reply(ies) discarded")
    if steps >= DEADLINE_MISSES_MIN_STEPS:
        rate = 1e4 * deadline_misses / steps
        if rate > DEADLINE_MISSES_WARN_PER_10000:
            problems.append(f"{rate:.0f} deadline misses per 10000 steps "
                            f"(> {DEADLINE_MISSES_WARN_PER_10000:.0f})")
    if problems:
        return "warn", "; ".join(problems)
    return "ok", ""
