"""Lost ``suspension/state`` messages, counted from the gaps in their step stamps (ROS-free).

The plant stamps the state of step ``k`` with ``k / rate_hz`` (lock-step and real time
alike), so a recorder or a bag reader that sees the stamps jump by more than one period
knows how many states it never got, without any sequence field in the message (issue 12:
110 ms of states missing from a real-time bag, and 17 % under a flood, went unnoticed).
"""

from __future__ import annotations

__all__ = ["StepGaps"]


class StepGaps:
    """Counts the steps missing between consecutive state stamps.

    Parameters
    ----------
    rate_hz : float
        The plant's step rate [Hz] (its ``rate_hz``).

    Attributes
    ----------
    lost : int
        Steps that never arrived (the sum of every gap's missing steps).
    gaps : int
        Gaps seen (a jump of more than one step).
    largest_gap_steps : int
        Most steps missing in one gap.
    out_of_order : int
        Stamps not after the previous one (a repeat or a reordering): not counted as lost.
    """

    __slots__ = ("_last_step", "_period_ns", "gaps", "largest_gap_steps", "lost",
                 "out_of_order")

    def __init__(self, rate_hz: float) -> None:
        self._period_ns = 1e9 / rate_hz
        self._last_step: int | None = None
        self.lost = 0
        self.gaps = 0
        self.largest_gap_steps = 0
        self.out_of_order = 0

    def feed(self, stamp_ns: int) -> int:
        """A state stamped ``stamp_ns`` [ns] arrived; returns the steps missing before it."""
        step = round(stamp_ns / self._period_ns)
        last, self._last_step = self._last_step, step
        if last is None:
            return 0
        if step <= last:
            self.out_of_order += 1
            self._last_step = last
            return 0
        missing = step - last - 1
        if missing:
            self.lost += missing
            self.gaps += 1
            self.largest_gap_steps = max(self.largest_gap_steps, missing)
        return missing
