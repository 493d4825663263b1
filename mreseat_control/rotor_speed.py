"""Causal estimate of the rotor speed from the drift of the fitted harmonics' phases.

Why
---
The floor model of ``clipped-optimal`` (and of ``predictive``) holds the Table 5.1 N/rev
harmonics at their nominal frequencies. A rotor that turns 3 % slower moves the 8/rev line
from 43.2 to 41.9 Hz; fitted at the nominal frequency by the RLS of
:class:`~mreseat_control.harmonic_predictor.HarmonicPredictor`, it is a phasor that rotates,
so the feedforward on it is wrong: in the evaluation ``clipped-optimal`` went from +10.4 %
(nominal rotor) to -0.4 % (rotor -3 %), while the same law given the true frequencies gets
+10.4 % again.

The estimate
------------
If the floor holds ``A_i cos((w_i + d_i) t + p_i)`` and the model fits ``c_i exp(j w_i t)``,
the fitted complex amplitude ``c_i = theta_cos - j theta_sin`` turns at ``d_i`` rad/s (the
exponentially weighted RLS is a first-order low-pass of the rotating phasor: its output
lags and shrinks, but turns at the same rate). All N/rev lines scale with the rotor, so
``d_i / w_i`` is the same for every line: the relative speed error ``s_true / s_model - 1``.
Every ``check_s`` (10 ms: ``M`` samples) ``z_i = c_i[k] conj(c_i[k-M])`` is averaged
exponentially (``drift_time_constant_s``) to ``Z_i``, whose angle over ``w_i M dt`` is line
``i``'s relative drift ``e_i`` (a 3 % error turns the 8/rev fit by 0.08 rad in 10 ms: far from
a wrap); the estimate
is their weighted mean ``e``, weights ``(w_i |c_i|)^2`` (the inverse variance of the rate
error a phase jitter of the fit gives). On a floor without the lines (noise only) the fitted
phasors wander at random: the lines' drifts disagree, and the rule below does not move.

The model's speed scale moves on a grid (``scale_step``, within ``scale_range``): not before
the fit has converged (3 ``memory_s`` after the reset: the RLS start transient turns the
phasors too, so the drift average starts again there), then at most once per ``settle_s``
(the fit and the drift average settle after a change), to the grid point nearest
``s_model (1 + e)`` when that is at least 3/4 of a step away (no chatter between two
neighbours), inside the range (an estimate beyond it is not a rotor speed), and when the
lines have agreed for the whole last ``settle_s``: ``|e|`` at least 3 standard errors of
the lines' weighted spread (standard error with Kish's effective number of lines
``(sum w)^2 / sum w^2``), with at least 2 lines' worth of weight (one dominant line agrees
with itself).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_positive

__all__ = ["RotorSpeedTracker", "speed_grid"]


def speed_grid(freqs_hz: ArrayLike, scale_range: tuple[float, float], scale_step: float
               ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(freqs_hz, scales)``: the nominal N/rev frequencies, checked, and the grid of rotor
    speed scales ``1 + n scale_step`` within ``scale_range`` (1 on it) a tracker may choose."""
    freqs = require_finite_array("freqs_hz", freqs_hz)
    if freqs.ndim != 1 or freqs.size == 0 or (freqs <= 0.0).any():
        msg = f"freqs_hz={freqs.tolist()!r} is out of range; expected frequencies > 0 Hz"
        raise ParameterError(msg)
    low, high = (float(scale_range[0]), float(scale_range[1]))
    if not 0.0 < low <= 1.0 <= high:
        msg = f"scale_range={scale_range!r} is out of range; expected 0 < low <= 1 <= high"
        raise ParameterError(msg)
    step = require_positive("scale_step", scale_step)
    steps = np.arange(math.ceil((low - 1.0) / step - 1e-9),
                      math.floor((high - 1.0) / step + 1e-9) + 1, dtype=float)
    scales: NDArray[np.float64] = 1.0 + step * steps
    return freqs, scales


class RotorSpeedTracker:
    """The rotor speed scale of the floor harmonics, from their fitted phasors' drift.

    Parameters
    ----------
    freqs_hz
        The nominal harmonic frequencies [Hz] (Table 5.1's N/rev lines).
    dt_s
        Sample interval [s].
    memory_s
        The RLS fit's forgetting time constant [s] (for the significance rule).
    scale_range
        Lowest and highest rotor speed scale the model may take [-].
    scale_step
        Grid step of the scale [-].
    drift_time_constant_s
        Time constant of the drift average [s].
    settle_s
        Least time between two changes of the scale [s].
    check_s
        Interval of the drift measurement and the decision [s] (the fit's phasors turn by
        far less than a radian in it; the control step pays for a check only every
        ``check_s``).
    """

    def __init__(self, freqs_hz: ArrayLike, dt_s: float, *, memory_s: float = 1.0,
                 scale_range: tuple[float, float] = (0.94, 1.06), scale_step: float = 0.005,
                 drift_time_constant_s: float = 0.5, settle_s: float = 1.0,
                 check_s: float = 0.01) -> None:
        self.freqs_hz, self.scales = speed_grid(freqs_hz, scale_range, scale_step)
        self.scale_step = float(scale_step)
        self.dt_s = require_positive("dt_s", dt_s, "s")
        self.nominal_index = int(np.argmin(np.abs(self.scales - 1.0)))
        self._check_steps = max(1, round(require_positive("check_s", check_s, "s") / dt_s))
        self._beta = min(1.0, self._check_steps * self.dt_s / require_positive(
            "drift_time_constant_s", drift_time_constant_s, "s"))
        self._settle_steps = max(1, round(require_positive("settle_s", settle_s, "s") / dt_s))
        self._warmup_steps = round(3.0 * require_positive("memory_s", memory_s, "s") / dt_s)
        self.reset()

    def reset(self) -> None:
        """Back to the nominal speed; no drift seen."""
        self.index = self.nominal_index
        self.switches = 0
        """Changes of the scale since the reset."""
        self.estimate = math.nan
        """The last relative speed error ``e`` (nan while no line stands out)."""
        self.agreement = 0.0
        """``|e|`` over its standard error across the lines (all N/rev lines drift by the
        same relative rate when the rotor speed changes; noise drifts them apart)."""
        self.lines_effective = 0.0
        """Kish's effective number of lines in the weighted estimate."""
        self._previous: NDArray[np.complex128] | None = None
        self._drift = np.zeros(self.freqs_hz.size, dtype=complex)
        self._since = 0
        self._steps = 0
        self._agreed_steps = 0

    @property
    def scale(self) -> float:
        """The model's rotor speed scale now [-]."""
        return float(self.scales[self.index])

    def rebase(self, amplitudes: NDArray[np.complex128]) -> None:
        """The model changed its frequencies and re-phased its fit to ``amplitudes``: drift
        is measured afresh from them."""
        self._previous = amplitudes.copy()
        self._drift[:] = 0.0
        self._since = 0
        self._agreed_steps = 0

    def step(self) -> bool:
        """Count one sample; True when a check is due now (:meth:`check` with this step's
        fitted amplitudes)."""
        self._steps += 1
        self._since += 1
        return self._steps % self._check_steps == 0

    def update(self, amplitudes: NDArray[np.complex128]) -> int | None:
        """:meth:`step` and, when due, :meth:`check` of this step's fitted ``c_i``."""
        return self.check(amplitudes) if self.step() else None

    def check(self, amplitudes: NDArray[np.complex128]) -> int | None:
        """Take the fitted ``c_i`` of a due step; the new grid index when the scale is to
        change now, else None."""
        previous = self._previous
        self._previous = amplitudes.copy()
        if previous is None:
            return None
        if self._steps - self._check_steps < self._warmup_steps <= self._steps:
            self._drift[:] = 0.0  # the fit's start transient turns them too
        self._drift += self._beta * (amplitudes * np.conj(previous) - self._drift)
        omega = 2.0 * math.pi * self.freqs_hz * self.scale
        rates = np.angle(self._drift) / (omega * self._check_steps * self.dt_s)
        # inverse-variance weights: a phase jitter turns into a rate error / w_i
        weight = (np.abs(amplitudes) * omega) ** 2
        total = float(weight.sum())
        if not total > 0.0:  # nothing fitted yet
            return None
        self.estimate = float(weight @ rates) / total
        spread = math.sqrt(float(weight @ (rates - self.estimate) ** 2) / total)
        self.lines_effective = total**2 / float(weight @ weight)
        self.agreement = (abs(self.estimate) / spread * math.sqrt(self.lines_effective)
                          if spread > 0.0 else math.inf)
        agreed = self.lines_effective >= 2.0 and self.agreement >= 3.0
        self._agreed_steps = self._agreed_steps + self._check_steps if agreed else 0
        if (self._steps < self._warmup_steps or self._since < self._settle_steps
                or self._agreed_steps < self._settle_steps):
            return None
        target = self.scale * (1.0 + self.estimate)
        if abs(target - self.scale) < 0.75 * self.scale_step:
            return None
        half = 0.5 * self.scale_step
        if not self.scales[0] - half <= target <= self.scales[-1] + half:
            return None  # a speed outside the range the rotor can hold: noise, not drift
        index = int(np.argmin(np.abs(self.scales - target)))
        if index == self.index:
            return None
        self.index = index
        self.switches += 1
        self._since = 0
        return index
