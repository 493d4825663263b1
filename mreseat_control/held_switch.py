"""A model choice on a grid that changes only after its winner has held (the estimators'
common base).

The causal laws' estimators (:class:`~mreseat_control.rotor_comb.RotorCombTracker`, the rotor
speed; :class:`~mreseat_control.occupant_estimate.OccupantEstimator`, the occupant) pick a
grid point of the law's model from a running statistic checked every ``check_steps``
samples. A change costs the law a retuned model, so it is made only when the same winner,
satisfying the estimator's own conditions, held for ``hold_steps``; not before
``warmup_steps`` after the reset (the statistic's window is still filling) and at most once
per ``settle_steps``.
"""

from __future__ import annotations

__all__ = ["HeldSwitch"]


class HeldSwitch:
    """The present grid index and the rule that changes it (module docstring); an
    estimator subclasses it, counts each sample with :meth:`_count_sample` and, when a check
    is due, passes its winner to :meth:`_decide`.

    Parameters
    ----------
    nominal_index
        The index after a reset.
    check_steps, hold_steps, settle_steps, warmup_steps
        Samples between two checks, the winner's least hold, the least time between two
        changes and the least time after the reset [samples].
    """

    def __init__(self, nominal_index: int, *, check_steps: int, hold_steps: int,
                 settle_steps: int, warmup_steps: int) -> None:
        self.nominal_index = nominal_index
        self.check_steps = check_steps
        self.hold_steps = hold_steps
        self.settle_steps = settle_steps
        self.warmup_steps = warmup_steps
        self.reset()

    def reset(self) -> None:
        """Back to the nominal index; nothing held."""
        self.index = self.nominal_index
        self.switches = 0
        """Changes since the reset."""
        self.best_index = self.nominal_index
        """The winner of the last check."""
        self._steps = 0
        self._since = 0
        self._held_steps = 0

    def _count_sample(self) -> bool:
        """Count one sample; True when a check is due now (:meth:`_decide`)."""
        self._steps += 1
        self._since += 1
        return self._steps % self.check_steps == 0

    @property
    def steps(self) -> int:
        """Samples since the reset."""
        return self._steps

    def _decide(self, best: int, wins: bool) -> int | None:
        """The check of a due sample: ``best`` won, and ``wins`` says whether it met the
        estimator's conditions against the present index; the new index when it changes
        now, else None."""
        wins = wins and best != self.index
        if wins and best == self.best_index:
            self._held_steps += self.check_steps
        else:
            self._held_steps = self.check_steps if wins else 0
        self.best_index = best
        if (self._steps < self.warmup_steps or self._since < self.settle_steps
                or self._held_steps < self.hold_steps):
            return None
        self.index = best
        self.switches += 1
        self._since = 0
        self._held_steps = 0
        return best
