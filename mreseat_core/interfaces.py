"""The one controller interface, shared by the offline simulation and the controller nodes.

A controller is a small object with explicit state: ``reset()`` clears it and
``step(measurement, dt_s)`` returns the commanded coil current [A]. The caller
(the simulation core or a ROS node) clamps the command to the coil's safe range;
controllers should already stay within ``[0, max_current_a]``.

Optional offline hook (:class:`OfflineStepController`): ``offline_step(floor_accel, dt_s)``,
called after ``reset()`` by the offline simulation with the whole floor acceleration
record, returns a function of the nine :class:`Measurement` fields (in field order) that
the simulation then calls once per sample, in order, instead of building a
``Measurement`` and calling ``step``. It must return exactly what ``step`` would; ``step``
stays the interface (and the reference the fast path is tested against).

Optional real-time hook (:class:`SplitStepController`): ``command(measurement, dt_s)``
returns the command and ``finish_step()`` then does the bookkeeping that only the *next*
command depends on (PSO-FNN's online learning and frequency estimate). ``step`` equals the
two in sequence, to the last bit; the controller node publishes in between, so the
bookkeeping is off the sensor-to-command path.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from mreseat_core.records import positional_constructor

__all__ = ["BatchController", "BatchMeasurement", "Controller", "Measurement",
           "OfflineStepController", "SplitStepController", "StepValues", "SwitchingController",
           "VectorisedController", "measurement_factory"]

StepValues = Callable[[float, float, float, float, float, float, float, float, float], float]
"""``f(time_s, head_accel, seat_accel, floor_accel, seat_velocity, floor_velocity,
relative_velocity, mre_deflection, coil_current) -> command [A]`` (Measurement field order)."""


@dataclass(frozen=True, slots=True)
class Measurement:
    """What a controller may see at one control step: the sensors a real rig has.

    Accelerations are absolute vertical accelerations [m/s^2], velocities absolute
    vertical velocities [m/s], positive up.
    """

    time_s: float
    head_accel_m_per_s2: float
    seat_accel_m_per_s2: float
    floor_accel_m_per_s2: float
    seat_velocity_m_per_s: float
    floor_velocity_m_per_s: float
    relative_velocity_m_per_s: float
    """Seat minus floor velocity ``x_s' - x_0'`` [m/s] (the FNN's input 2, ``v_r``)."""
    mre_deflection_m: float
    """Connector minus floor displacement ``x_c - x_0`` [m]: the MRE shear deflection."""
    coil_current_a: float
    """Measured coil current [A] (the coil driver's output, not the command)."""


def measurement_factory() -> Callable[..., Measurement]:
    """The positional constructor of :class:`Measurement` (the nine fields in order).

    :func:`mreseat_core.records.positional_constructor`, for the callers that build one
    per simulated step (the offline engines and the controller node's state parser).
    """
    return positional_constructor(Measurement)


@runtime_checkable
class Controller(Protocol):
    """Measurements in, coil current command out."""

    name: str

    def reset(self) -> None:
        """Forget all internal state (called before every run)."""
        ...

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """Return the coil current command [A] for the next control interval ``dt_s`` [s]."""
        ...


@runtime_checkable
class SplitStepController(Protocol):
    """A controller whose step splits into the command and the work after it."""

    def command(self, measurement: Measurement, dt_s: float) -> float:
        """The coil current command [A] ``step`` would return (first half of ``step``).

        Runs a previous step's :meth:`finish_step` first if it has not run yet, so a caller
        may defer ``finish_step`` (the controller node does, in a busy-loop process)."""
        ...

    def finish_step(self) -> None:
        """The rest of ``step`` (after :meth:`command`; a no-op when called twice)."""
        ...


@runtime_checkable
class OfflineStepController(Protocol):
    """A controller with the offline fast path (see the module docstring)."""

    def offline_step(self, floor_accel_m_per_s2: NDArray[np.float64],
                     dt_s: float) -> StepValues:
        """A per-sample function equal to ``step`` for a run over this floor record.

        Called after :meth:`Controller.reset`; the returned function is called once per
        sample of ``floor_accel_m_per_s2`` [m/s^2], in order, with that sample's
        measurement fields, and returns the command [A] ``step`` would return.
        """
        ...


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
                             for name in self.__slots__))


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
    ``mreseat_plant.simulation.simulate`` use the event-driven fast path: it
    evaluates the rule on many speculated samples at once and only steps where the
    choice changes. ``select_level`` must give the same choice as ``step`` would.
    """

    switching_levels_a: tuple[float, ...]

    def select_level(self, measurement: BatchMeasurement) -> NDArray[np.intp]:
        """Index into ``switching_levels_a`` for every entry of ``measurement``."""
        ...


@runtime_checkable
class VectorisedController(Protocol):
    """A controller with an exact vectorised form, for cases run side by side.

    ``batch_controller(n_plants)`` returns a :class:`BatchController` whose entry ``i``
    returns exactly (the same float operations, to the last bit) what a reset copy of this
    controller returns for plant ``i``'s measurements. ``mreseat sweep`` runs the cases of
    such a controller together (``mreseat_plant.simulation.batch_cases``).
    """

    def batch_controller(self, n_plants: int) -> BatchController:
        """The vectorised form for ``n_plants`` plants (reset)."""
        ...
