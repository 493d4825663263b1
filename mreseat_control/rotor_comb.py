"""Causal estimate of the rotor speed by harmonic summation over a grid of speeds.

Why
---
:class:`~mreseat_control.rotor_speed.RotorSpeedTracker` reads the speed from the drift of
the floor predictor's fitted phasors. It has to wait for that fit (3 RLS memories, 3 s) and
then for a second of agreement: on the held-out ``bell412 rotor -3 %`` it moved at 4.0 s of
the 10 s record (docs/controllers.md, "What the held-out misses lack"), where the law told
the speed got 0.71 of the limit and the law as evaluated 0.42. This estimator reads the
speed from the floor acceleration itself, so nothing has to converge first but its own
short window.

The estimate
------------
All N/rev lines of the Bell-412 floor (Table 5.1) move with the rotor speed: at scale ``s``
they are at ``s f_i``. For each scale ``s_j`` of the model's grid and each line ``i`` a
complex demodulator ``X_ji[k] = lam X_ji[k-1] + (1 - lam) a[k] exp(-j 2 pi s_j f_i t_k)``
(an exponential window of time constant ``window_s``) holds the line's phasor; a tone
``A cos(2 pi f t + p)`` gives ``|X|^2 -> A^2/4 / (1 + (dw window_s)^2)`` with ``dw`` its
distance from the demodulated frequency, so ``E_j = 2 sum_i |X_ji|^2`` is the floor power a
comb of lines at ``s_j`` explains (harmonic summation, the maximum-likelihood comb fit for
a white residual). The running power ``P`` of ``a`` over the same window is what there is
to explain.

The model's speed moves to the best scale ``j* = argmax E_j`` (checked every ``check_s``)
when, for the whole last ``hold_s``:

- the same ``j*`` won (a noisy argmax that wanders does not move it),
- the comb at ``j*`` explains at least ``explained_min`` (0.5) of the floor's power: the
  Table 5.1 floor with its noise (bell412-noise) has 0.79 of its power in the lines, noise
  alone on average ``n_lines / (2 window_s B)`` = 0.10 per comb (B = 79.5 Hz of noise band;
  the demodulator's noise bandwidth is ``1 / (2 window_s)``), and the largest of the 25
  combs, on the evaluation's noise floor, at most 0.29 in a 10 s record (seeds 0-9 and
  100-109, measured): a floor without the lines does not move it;
- its explained power is spread over at least ``lines_min`` (2) lines (Kish's effective
  number ``(sum p_i)^2 / sum p_i^2`` of the lines' powers ``p_i``; Table 5.1's amplitudes give
  4.9): one tone, a sweep passing an N/rev frequency, is no rotor speed;
- it explains at least ``advantage_min`` (1.1) times what the present scale does: a scale
  one 0.5 % grid step off loses 12 % of the comb's power on the Table 5.1 lines (the 8/rev
  line's ``dw window_s`` is 0.68 there), so a smaller advantage is within a step,

and not before ``2 window_s`` after the reset nor within ``settle_s`` of the last change.
None of these values was tuned on a case: they follow from the window and the lines'
resolution, as computed above.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_control.held_switch import HeldSwitch
from mreseat_control.rotor_speed import speed_grid
from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_positive

__all__ = ["RotorCombTracker"]


class RotorCombTracker(HeldSwitch):
    """The rotor speed scale of the floor harmonics, by harmonic summation (module docstring).

    Parameters
    ----------
    freqs_hz
        The nominal harmonic frequencies [Hz] (Table 5.1's N/rev lines).
    dt_s
        Sample interval [s].
    scale_range, scale_step
        The grid of rotor speed scales the model may take [-] (the clipped-optimal law's LQ
        gains are computed on it).
    window_s
        Time constant of the demodulators' and the power's exponential window [s].
    explained_min
        Least share of the floor's power the winning comb must explain [-].
    lines_min
        Least effective number of lines carrying the winning comb's power [-].
    advantage_min
        Least ratio of the winning comb's explained power to the present scale's [-].
    hold_s
        How long the same scale must have won, with both conditions, before a change [s].
    settle_s
        Least time between two changes [s].
    check_s
        Interval of the decision [s].
    """

    def __init__(self, freqs_hz: ArrayLike, dt_s: float, *,
                 scale_range: tuple[float, float] = (0.94, 1.06), scale_step: float = 0.005,
                 window_s: float = 0.5, explained_min: float = 0.5,
                 lines_min: float = 2.0, advantage_min: float = 1.1, hold_s: float = 0.25,
                 settle_s: float = 0.5, check_s: float = 0.01) -> None:
        freqs, self.scales = speed_grid(freqs_hz, scale_range, scale_step)
        if not 0.0 < explained_min < 1.0:
            msg = f"explained_min={explained_min!r} is out of range; expected 0 < it < 1"
            raise ParameterError(msg)
        if not advantage_min >= 1.0:
            msg = f"advantage_min={advantage_min!r} is out of range; expected >= 1"
            raise ParameterError(msg)
        self.freqs_hz = freqs
        self.dt_s = require_positive("dt_s", dt_s, "s")
        self.scale_step = float(scale_step)
        self.nominal_index = int(np.argmin(np.abs(self.scales - 1.0)))
        window = require_positive("window_s", window_s, "s")
        self._keep = math.exp(-dt_s / window)
        self._omega = 2.0 * math.pi * self.scales[:, None] * freqs[None, :]
        self._turn = np.exp(-1j * self._omega * dt_s)
        self.explained_min = float(explained_min)
        self.lines_min = require_positive("lines_min", lines_min)
        self.advantage_min = float(advantage_min)
        HeldSwitch.__init__(self, self.nominal_index, dt_s, check_s=check_s, hold_s=hold_s,
                            settle_s=settle_s, warmup_s=2.0 * window)

    def reset(self) -> None:
        """Back to the nominal speed; the windows empty."""
        HeldSwitch.reset(self)
        self.lines_effective = 0.0
        """Effective number of lines of the best comb at the last check [-]."""
        self.explained = 0.0
        """Share of the floor's power the best comb explained at the last check [-]."""
        self._bins = np.zeros(self._omega.shape, dtype=complex)
        self._phasor = np.ones(self._omega.shape, dtype=complex)
        self._power = 0.0

    @property
    def scale(self) -> float:
        """The model's rotor speed scale now [-]."""
        return float(self.scales[self.index])

    def line_power(self) -> NDArray[np.float64]:
        """``2 |X_ji|^2``: the floor power [(m/s^2)^2] each line at each grid scale explains
        now, shape (scales, lines)."""
        power: NDArray[np.float64] = 2.0 * (self._bins.real**2 + self._bins.imag**2)
        return power

    def comb_power(self) -> NDArray[np.float64]:
        """``E_j``: the floor power [(m/s^2)^2] the comb at each grid scale explains now."""
        energy: NDArray[np.float64] = np.sum(self.line_power(), axis=1)
        return energy

    def update(self, floor_accel_m_s2: float, *, learn: bool = True) -> int | None:
        """Take one floor sample; the new grid index when the scale is to change now.

        ``learn=False`` (a shock's sample) only advances the demodulators' phase, as does a
        non-finite sample (a broken sensor says nothing about the rotor).
        """
        due = self._count_sample()
        if learn and math.isfinite(floor_accel_m_s2):
            gain = 1.0 - self._keep
            self._bins *= self._keep
            self._bins += (gain * floor_accel_m_s2) * self._phasor
            self._power += gain * (floor_accel_m_s2 * floor_accel_m_s2 - self._power)
        if not due:
            self._phasor *= self._turn
            return None
        # exact phase now and then: the product of unit turns drifts in magnitude
        self._phasor = np.exp(-1j * self._omega * (self.steps * self.dt_s))
        return self._check()

    def _check(self) -> int | None:
        lines = self.line_power()
        energy = np.sum(lines, axis=1)
        best = int(np.argmax(energy))
        self.explained = float(energy[best] / self._power) if self._power > 0.0 else 0.0
        squares = float(lines[best] @ lines[best])
        self.lines_effective = float(energy[best]) ** 2 / squares if squares > 0.0 else 0.0
        wins = (self.explained >= self.explained_min and self.lines_effective >= self.lines_min
                and energy[best] >= self.advantage_min * energy[self.index])
        return self._decide(best, wins)
