"""On-off stiffness switching, the classic law of variable-stiffness isolation.

The MRE isolator changes its storage modulus (stiffness) much more than its loss modulus,
so a damping-style (skyhook) law may not suit it. Variable-stiffness isolation (Onoda et
al.'s switching stiffness; Liu, Matsuhisa & Utsuno's on-off stiffness control) instead
switches the stiffness by the sign of ``x_rel * v_rel``:

* ``mode="away-high"``: high stiffness (``high_current_a``) while the relative
  displacement grows in magnitude (``x_rel v_rel > 0``, storing energy), low stiffness
  while it returns (``x_rel v_rel <= 0``). Switching low at the displacement peak releases
  part of the stored energy, so the law dissipates energy with a spring.
* ``mode="away-low"``: the opposite polarity (high stiffness on the way back).

``x_rel`` is either the MRE shear deflection ``x_c - x_0`` (``signal="mre"``, measured) and its
backward difference, or the seat-floor displacement (``signal="seat"``) obtained by a
leaky integration of the measured ``v_r`` (first-order high-pass at ``leak_hz`` to stop drift).
Which mode and signal actually lowers the Wk-weighted head acceleration of this seat was
found by simulation (docs/controllers.md), not assumed: ``"away-low"`` pumps energy into the
seat (parametric excitation) and diverges; ``"away-high"`` with a moderate high level
(default ``signal="seat"``, 0.5 A) lowers the weighted head acceleration under the broadband
excitations by about 8-18 % against passive 0 A, and raises it under the bump.

References
----------
.. [1] J. Onoda, T. Endo, H. Tamaoki, N. Watanabe, "Vibration suppression by variable-stiffness
   members", AIAA J. 29(6), 1991.
.. [2] Y. Liu, H. Matsuhisa, H. Utsuno, "Semi-active vibration isolation system with
   variable stiffness and damping control", J. Sound Vib. 313, 2008.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import BatchMeasurement, Measurement
from mreseat_core.validation import require_non_negative, require_positive

__all__ = ["MODES", "SIGNALS", "StiffnessSwitchingBatch", "StiffnessSwitchingController"]

MODES = ("away-high", "away-low")
SIGNALS = ("mre", "seat")


class StiffnessSwitchingController:
    """On-off stiffness switching by the sign of ``x_rel * v_rel``.

    Parameters
    ----------
    mode
        ``"away-high"`` or ``"away-low"`` (see module docstring).
    signal
        ``"mre"`` (MRE deflection) or ``"seat"`` (seat-floor displacement from ``v_r``).
    high_current_a, low_current_a
        The two current levels [A] (default 0.5 A / 0 A: with 2 A the stiffness step is so
        large that the seat's transmissibility above resonance rises more than the switching
        dissipates; see docs/controllers.md for the simulated comparison).
    leak_hz
        Corner of the leaky integrator of ``signal="seat"`` [Hz].
    """

    name = "stiffness-switching"

    def __init__(self, mode: str = "away-high", signal: str = "seat",
                 high_current_a: float = 0.5, low_current_a: float = 0.0,
                 leak_hz: float = 0.5) -> None:
        if mode not in MODES:
            msg = f"mode={mode!r} is unknown; expected one of {MODES}"
            raise ParameterError(msg)
        if signal not in SIGNALS:
            msg = f"signal={signal!r} is unknown; expected one of {SIGNALS}"
            raise ParameterError(msg)
        self.mode = mode
        self.signal = signal
        self.high_current_a = require_non_negative("high_current_a", high_current_a, "A")
        self.low_current_a = require_non_negative("low_current_a", low_current_a, "A")
        self.leak_hz = require_positive("leak_hz", leak_hz, "Hz")
        self._away_high = mode == "away-high"
        self.reset()

    def reset(self) -> None:
        """Forget the previous deflection and the integrator state."""
        self._prev: float | None = None
        self._x_seat = 0.0

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """Return the high or low current by the sign of ``x_rel v_rel``."""
        if self.signal == "mre":
            x = measurement.mre_deflection_m
            v = 0.0 if self._prev is None else (x - self._prev) / dt_s
            self._prev = x
        else:
            v = measurement.relative_velocity_m_per_s
            decay = math.exp(-2.0 * math.pi * self.leak_hz * dt_s)
            self._x_seat = decay * self._x_seat + v * dt_s
            x = self._x_seat
        away = x * v > 0.0
        return self.high_current_a if away == self._away_high else self.low_current_a

    def batch_controller(self, n_plants: int) -> StiffnessSwitchingBatch:
        """The vectorised form over ``n_plants`` plants (its own state per plant)."""
        return StiffnessSwitchingBatch(self, n_plants)


class StiffnessSwitchingBatch:
    """:class:`StiffnessSwitchingController` over ``n_plants`` plants, one state each.

    The same float operations as :meth:`StiffnessSwitchingController.step`, elementwise
    (numpy's ``*``, ``+``, ``-``, ``/`` and comparisons are the IEEE operations of Python's
    floats), so every plant's command equals the scalar law's to the last bit.
    """

    def __init__(self, law: StiffnessSwitchingController, n_plants: int) -> None:
        self.law = law
        self.name = law.name
        self.n_plants = int(n_plants)
        high, low = law.high_current_a, law.low_current_a
        # away == (mode == "away-high"): the high current when away (away-high), else low
        self._away_a, self._back_a = (high, low) if law.mode == "away-high" else (low, high)
        self.reset()

    def reset(self) -> None:
        """Forget every plant's previous deflection and integrator state."""
        self._prev: NDArray[np.float64] | None = None
        self._x_seat = np.zeros(self.n_plants)

    def step(self, measurement: BatchMeasurement, dt_s: float) -> NDArray[np.float64]:
        """The high or low current of every plant [A]."""
        law = self.law
        if law.signal == "mre":
            x = np.array(measurement.mre_deflection_m, dtype=float)
            v = np.zeros_like(x) if self._prev is None else (x - self._prev) / dt_s
            self._prev = x
        else:
            v = measurement.relative_velocity_m_per_s
            decay = math.exp(-2.0 * math.pi * law.leak_hz * dt_s)
            self._x_seat = decay * self._x_seat + v * dt_s
            x = self._x_seat
        away = x * v > 0.0
        return np.where(away, self._away_a, self._back_a)
