"""Lost ``coil/current_cmd`` messages, counted against the states they answer (ROS-free).

A command is a bare ``std_msgs/Float64`` (a real driver's topic: no header, no index),
but the contract gives it one: the controller answers every ``suspension/state`` with one
command (``topics.py``). So the commands a recorder (or a bag) holds up to the plant's
end-of-run marker, against the steps the states cover (those received plus those lost,
:class:`~mreseat.recording.step_gaps.StepGaps`), tell how many commands were lost on the
way or never sent. One command may still be in flight when the count is taken
(:data:`IN_FLIGHT`); the fail-safe's 0 A commands after the marker are not counted.
"""

from __future__ import annotations

__all__ = ["IN_FLIGHT", "CommandTally"]

IN_FLIGHT = 1
"""Commands that may be on their way (the answer to the last state) when counted."""


class CommandTally:
    """Steps seen vs commands received, up to the end-of-run marker.

    Attributes
    ----------
    steps : int
        State steps covered: states received plus the steps lost before them.
    commands : int
        Commands received before the end-of-run marker.
    ended : bool
        The end-of-run marker was seen (later commands are the fail-safe's).
    """

    __slots__ = ("commands", "ended", "steps")

    def __init__(self) -> None:
        self.steps = 0
        self.commands = 0
        self.ended = False

    def state(self, lost_before: int = 0) -> None:
        """A state arrived, ``lost_before`` steps after the previous one went missing."""
        if not self.ended:
            self.steps += 1 + lost_before

    def command(self) -> None:
        """A command arrived."""
        if not self.ended:
            self.commands += 1

    def end(self) -> None:
        """The plant's end-of-run marker arrived."""
        self.ended = True

    @property
    def missing(self) -> int:
        """Commands fewer than the steps, beyond the one that may be in flight."""
        return max(0, self.steps - self.commands - IN_FLIGHT)
