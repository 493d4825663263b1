"""A model choice on a grid that changes only after its winner has held (the estimators'
common base).

The causal laws' estimators (:class:`~mreseat_control.rotor_comb.RotorCombTracker`, the rotor
speed; :class:`~mreseat_control.occupant_estimate.OccupantEstimator`, the occupant) pick a
grid point of the law's model from a running statistic checked every ``check_s``. A change
costs the law a retuned model, so it is made only when the same winner, satisfying the
estimator's own conditions, held for ``hold_s``; not before ``warmup_s`` after the reset
(the statistic's window is still filling) and at most once per ``settle_s``.
"""

from __future__ import annotations

from mreseat_core.validation import require_non_negative, require_positive

__all__ = ["HeldSwitch"]


class HeldSwitch:
    """The present grid index and the rule that changes it (module docstring); an
    estimator subclasses it, counts each sample with :meth:`_count_sample` and, when a check
    is due, passes its winner to :meth:`_decide`.

    Parameters
    ----------
    nominal_index
        The index after a reset.
    dt_s
        Sample interval [s].
    check_s, hold_s, settle_s, warmup_s
        Time between two checks, the winner's least hold, the least time between two
        changes and the least time after the reset [s] (held as whole samples: the first
        three at least one).
    """

    def __init__(self, nominal_index: int, dt_s: float, *, check_s: float, hold_s: float,
                 settle_s: float, warmup_s: float) -> None:
        def samples(name: str, value: float) -> int:
            return max(1, round(require_positive(name, value, "s") / dt_s))

        require_positive("dt_s", dt_s, "s")
        self.nominal_index = nominal_index
        self.check_steps = samples("check_s", check_s)
        self.hold_steps = samples("hold_s", hold_s)
        self.settle_steps = samples("settle_s", settle_s)
        self.warmup_steps = round(require_non_negative("warmup_s", warmup_s, "s") / dt_s)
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
