"""Passive seat: one constant coil current for the whole run (thesis section 5.6, "Passive")."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import BatchMeasurement, Measurement

__all__ = ["ConstantBatch", "PassiveController"]


class PassiveController:
    """Always commands ``current_a`` [A] (0 A: the off-state seat; 2 A: fully energised).

    Parameters
    ----------
    current_a : float
        Constant coil current [A], 0 <= value <= ``max_current_a``.
    max_current_a : float
        Coil limit [A] (default ``COIL_MAX_CURRENT_A``, the thesis's 2 A).

    Notes
    -----
    ``constant_current_a`` lets :func:`mreseat_plant.simulation.simulate` use its
    vectorised constant-current path.
    """

    def __init__(self, current_a: float = 0.0, *,
                 max_current_a: float = COIL_MAX_CURRENT_A) -> None:
        current = float(current_a)
        if not math.isfinite(current) or not 0.0 <= current <= max_current_a:
            msg = (f"current_a={current_a!r} is out of range; expected 0 <= value <= "
                   f"{max_current_a:g} A")
            raise ParameterError(msg)
        self.constant_current_a = current
        self.name = f"passive-{current:g}A"

    def reset(self) -> None:
        """Nothing to forget."""

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """The constant current [A]."""
        return self.constant_current_a

    def batch_controller(self, n_plants: int) -> ConstantBatch:
        """The vectorised form: ``current_a`` for each of ``n_plants`` plants."""
        return ConstantBatch(self.constant_current_a, n_plants, self.name)


class ConstantBatch:
    """:class:`PassiveController` vectorised over ``n_plants`` plants."""

    def __init__(self, current_a: float, n_plants: int, name: str) -> None:
        self.name = name
        self._command = np.full(int(n_plants), float(current_a))

    def reset(self) -> None:
        """Nothing to forget."""

    def step(self, measurement: BatchMeasurement, dt_s: float) -> NDArray[np.float64]:
        """The constant current of every plant [A]."""
        return self._command.copy()
