"""On-off skyhook control of the MRE seat (thesis section 5.3, Eq. 5-18).

::

    I = I_on   if  x_s' (x_s' - x_0') >= 0
    I = I_off  otherwise

with ``x_s'`` the absolute seat velocity and ``x_0'`` the floor velocity (Rakheja &
Sankar's on-off rule in the thesis's form; ``I_on = 2 A``, ``I_off = 0 A``). The rule
uses only the seat and floor velocities of the :class:`~mreseat_core.interfaces.Measurement`.

References
----------
.. [1] Y. Wang, thesis, Eq. 5-18.
.. [2] D. Karnopp, M. J. Crosby, R. A. Harwood, "Vibration control using semi-active force
   generators", J. Eng. Ind. 96 (1974) 619-626.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import BatchMeasurement, Measurement

__all__ = ["SkyhookBatch", "SkyhookController", "skyhook_on"]


def skyhook_on(seat_velocity_m_per_s: float, floor_velocity_m_per_s: float) -> bool:
    """Eq. 5-18's switching condition ``x_s' (x_s' - x_0') >= 0``."""
    return seat_velocity_m_per_s * (seat_velocity_m_per_s - floor_velocity_m_per_s) >= 0.0


class SkyhookController:
    """On-off skyhook (Eq. 5-18): ``on_current_a`` when ``x_s'(x_s' - x_0') >= 0``.

    Parameters
    ----------
    on_current_a : float
        Current when the condition holds [A] (default ``COIL_MAX_CURRENT_A``, 2 A).
    off_current_a : float
        Current otherwise [A] (default 0 A); 0 <= off <= on.
    """

    def __init__(self, on_current_a: float = COIL_MAX_CURRENT_A,
                 off_current_a: float = 0.0) -> None:
        on, off = float(on_current_a), float(off_current_a)
        if not (math.isfinite(on) and math.isfinite(off) and 0.0 <= off <= on):
            msg = (f"on_current_a={on_current_a!r}, off_current_a={off_current_a!r} are out of "
                   "range; expected 0 <= off_current_a <= on_current_a A")
            raise ParameterError(msg)
        self.on_current_a = on
        self.off_current_a = off
        self.switching_levels_a = (off, on)
        self.name = "skyhook"

    def reset(self) -> None:
        """Stateless: nothing to forget."""

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """``on_current_a`` if Eq. 5-18's condition holds, else ``off_current_a`` [A]."""
        vs = measurement.seat_velocity_m_per_s
        if vs * (vs - measurement.floor_velocity_m_per_s) >= 0.0:
            return self.on_current_a
        return self.off_current_a

    def select_level(self, measurement: BatchMeasurement) -> NDArray[np.intp]:
        """Vectorised rule: index 1 (on) or 0 (off) into ``switching_levels_a``."""
        vs = measurement.seat_velocity_m_per_s
        return (vs * (vs - measurement.floor_velocity_m_per_s) >= 0.0).astype(np.intp)

    def step_batch(self, measurement: BatchMeasurement, dt_s: float) -> NDArray[np.float64]:
        """Vectorised :meth:`step` over parallel plants [A]."""
        return np.asarray(self.switching_levels_a)[self.select_level(measurement)]

    def batch_controller(self, n_plants: int) -> SkyhookBatch:
        """The vectorised form (stateless: :meth:`step_batch` for any number of plants)."""
        return SkyhookBatch(self)


class SkyhookBatch:
    """:class:`SkyhookController` as a :class:`~mreseat_core.interfaces.BatchController`."""

    def __init__(self, rule: SkyhookController) -> None:
        self.rule = rule
        self.name = rule.name

    def reset(self) -> None:
        """Stateless: nothing to forget."""

    def step(self, measurement: BatchMeasurement, dt_s: float) -> NDArray[np.float64]:
        """Eq. 5-18 for every plant [A] (the same comparison as :meth:`SkyhookController.step`)."""
        return self.rule.step_batch(measurement, dt_s)
