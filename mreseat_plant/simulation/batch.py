"""Vectorised measurements and controllers for many parallel plants (PSO training).

:class:`BatchMeasurement` is :class:`mreseat_core.interfaces.Measurement` with every field an
array over plants (or over speculated samples, in the switching fast path). A
:class:`BatchController` maps one to an array of current commands.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from mreseat_core.interfaces import Measurement

__all__ = ["BatchController", "BatchMeasurement", "SwitchingController"]


@dataclass(frozen=True, slots=True)
class BatchMeasurement:
    """:class:`~mreseat_core.interfaces.Measurement` fields as arrays of equal shape."""

    time_s: NDArray[np.float64]
    head_accel_m_per_s2: NDArray[np.float64]
    seat_accel_m_per_s2: NDArray[np.float64]
    floor_accel_m_per_s2: NDArray[np.float64]
    seat_velocity_m_per_s: NDArray[np.float64]
    floor_velocity_m_per_s: NDArray[np.float64]
    relative_velocity_m_per_s: NDArray[np.float64]
    mre_deflection_m: NDArray[np.float64]
    coil_current_a: NDArray[np.float64]

    def __len__(self) -> int:
        return int(np.size(self.head_accel_m_per_s2))

    def item(self, index: int) -> Measurement:
        """The scalar :class:`~mreseat_core.interfaces.Measurement` of one entry."""
        return Measurement(*(float(np.broadcast_to(getattr(self, name),
                                                   self.head_accel_m_per_s2.shape)[index])
                             for name in self.__slots__))  # type: ignore[attr-defined]


@runtime_checkable
class BatchController(Protocol):
    """A controller for ``P`` parallel plants at once."""

    name: str

    def reset(self) -> None:
        """Forget all internal state."""
        ...

    def step(self, measurement: BatchMeasurement, dt_s: float) -> NDArray[np.float64]:
        """Current commands [A], shape (P,)."""
        ...


@runtime_checkable
class SwitchingController(Protocol):
    """A stateless controller choosing one of a few fixed currents from the measurement.

    Implementing it (besides :class:`mreseat_core.interfaces.Controller`) lets
    :func:`~mreseat_plant.simulation.core.simulate` use the event-driven fast path: it
    evaluates the rule on many speculated samples at once and only steps where the
    choice changes. ``select_level`` must give the same choice as ``step`` would.
    """

    switching_levels_a: tuple[float, ...]

    def select_level(self, measurement: BatchMeasurement) -> NDArray[np.intp]:
        """Index into ``switching_levels_a`` for every entry of ``measurement``."""
        ...
