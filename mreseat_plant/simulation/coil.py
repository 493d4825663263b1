"""Coil driver models: the current the MRE actually sees for a commanded current.

The thesis applies the commanded current to the MRE instantly (Eq. 5-18, Figure 5.9).
A real coil is an inductance ``L`` in series with a resistance ``R`` driven by a
voltage-limited amplifier: the current follows the command with the ``tau = L / R``
lag, its rate is bounded by the amplifier voltage (``|dI/dt| <= V_max / L``, the slew
limit), and it stays within ``0..I_max`` (the coil's safe range, 2 A in the thesis).

Per step ``dt`` the lag model advances the current exactly for a held command,
``I_end = I_cmd + (I_start - I_cmd) exp(-dt / tau)``; if that change exceeds the slew
limit ``S dt`` the current ramps at the limit instead. The plant holds one current per
step, the step *mean* of the current (``I_cmd + (I_start - I_cmd) (tau/dt)(1 -
exp(-dt/tau))`` for the exponential, ``I_start +- S dt / 2`` for a ramp), which keeps
the model second-order accurate in ``dt`` and makes the ideal driver its ``tau -> 0``
limit. All currents are clamped to ``[0, max_current_a]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.validation import require_non_negative, require_positive

__all__ = [
    "CoilDriver",
    "CoilDriverParameters",
    "CoilStep",
    "IdealCoilDriver",
    "LagCoilDriver",
    "make_coil_driver",
]


@dataclass(frozen=True, slots=True)
class CoilDriverParameters:
    """A first-order L/R coil with a slew and a current limit.

    Parameters
    ----------
    time_constant_s : float
        ``tau = L / R`` [s], >= 0 (0 = no lag). Default 20 ms (e.g. 0.2 H over 10 ohm; the
        thesis gives no coil inductance, so this is an assumption to vary).
    slew_rate_a_per_s : float
        Largest ``|dI/dt|`` [A/s], > 0; ``inf`` = no slew limit. Default 200 A/s
        (e.g. 40 V over 0.2 H).
    max_current_a : float
        Upper current limit [A] (thesis: 2 A); the lower limit is 0 A.
    """

    time_constant_s: float = 0.02
    slew_rate_a_per_s: float = 200.0
    max_current_a: float = 2.0

    def __post_init__(self) -> None:
        require_non_negative("time_constant_s", self.time_constant_s, "s")
        if not (self.slew_rate_a_per_s > 0.0):
            msg = (f"slew_rate_a_per_s={self.slew_rate_a_per_s!r} is out of range; expected a "
                   "value > 0 A/s (inf for no limit)")
            raise ParameterError(msg)
        require_positive("max_current_a", self.max_current_a, "A")


@dataclass(frozen=True, slots=True)
class CoilStep:
    """Result of one driver step: current at the end of the step and its step mean [A]."""

    end_current_a: float
    mean_current_a: float


@runtime_checkable
class CoilDriver(Protocol):
    """A coil driver advanced once per simulation step."""

    max_current_a: float

    def reset(self, current_a: float = 0.0) -> None:
        """Set the coil current [A]."""
        ...

    def read(self) -> float:
        """The present coil current [A]."""
        ...

    def advance(self, command_a: float, dt_s: float) -> CoilStep:
        """Hold ``command_a`` [A] for ``dt_s`` [s]; return the end and mean current."""
        ...


def _check_command(command_a: float) -> None:
    if not math.isfinite(command_a):
        msg = f"coil current command {command_a!r} is not finite; expected a value in A"
        raise SimulationError(msg)


class _ClampedCoil:
    """The state every coil model shares: a present current kept within ``[0, max]`` A."""

    max_current_a: float
    _current: float = 0.0

    def reset(self, current_a: float = 0.0) -> None:
        """Set the coil current [A] (clamped)."""
        self._current = min(max(float(current_a), 0.0), self.max_current_a)

    def read(self) -> float:
        """The present coil current [A]."""
        return self._current


class IdealCoilDriver(_ClampedCoil):
    """The thesis's coil: the (clamped) command is the current, at once."""

    def __init__(self, max_current_a: float = 2.0) -> None:
        self.max_current_a = require_positive("max_current_a", max_current_a, "A")
        self._current = 0.0

    def advance(self, command_a: float, dt_s: float) -> CoilStep:
        """The clamped command, as both the end and the mean current."""
        _check_command(command_a)
        current = min(max(command_a, 0.0), self.max_current_a)
        self._current = current
        return CoilStep(current, current)

    def advance_batch(self, command_a: NDArray[np.float64], current_a: NDArray[np.float64],
                      dt_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Vectorised :meth:`advance` over parallel plants: ``(end, mean)`` currents."""
        if not np.all(np.isfinite(command_a)):
            msg = "coil current command contains a non-finite value; expected values in A"
            raise SimulationError(msg)
        current = np.clip(command_a, 0.0, self.max_current_a)
        return current, current


class LagCoilDriver(_ClampedCoil):
    """First-order L/R lag with slew and current limits (module docstring)."""

    def __init__(self, parameters: CoilDriverParameters | None = None) -> None:
        self.parameters = parameters or CoilDriverParameters()
        self.max_current_a = self.parameters.max_current_a
        self._current = 0.0

    def advance(self, command_a: float, dt_s: float) -> CoilStep:
        """Advance the lag for one step with the command held; see the module docstring."""
        _check_command(command_a)
        p = self.parameters
        start = self._current
        target = min(max(command_a, 0.0), self.max_current_a)
        if p.time_constant_s > 0.0:
            decay = math.exp(-dt_s / p.time_constant_s)
            end = target + (start - target) * decay
            mean = target + (start - target) * (p.time_constant_s / dt_s) * (1.0 - decay)
        else:
            end = mean = target
        max_step = p.slew_rate_a_per_s * dt_s
        if abs(end - start) > max_step:
            direction = 1.0 if end > start else -1.0
            end = start + direction * max_step
            mean = start + direction * 0.5 * max_step
        end = min(max(end, 0.0), self.max_current_a)
        mean = min(max(mean, 0.0), self.max_current_a)
        self._current = end
        return CoilStep(end, mean)

    def advance_batch(self, command_a: NDArray[np.float64], current_a: NDArray[np.float64],
                      dt_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Vectorised :meth:`advance` over parallel plants from currents ``current_a``."""
        if not np.all(np.isfinite(command_a)):
            msg = "coil current command contains a non-finite value; expected values in A"
            raise SimulationError(msg)
        p = self.parameters
        target = np.clip(command_a, 0.0, self.max_current_a)
        if p.time_constant_s > 0.0:
            decay = math.exp(-dt_s / p.time_constant_s)
            end = target + (current_a - target) * decay
            mean = target + (current_a - target) * (p.time_constant_s / dt_s) * (1.0 - decay)
        else:
            end = target.copy()
            mean = target.copy()
        max_step = p.slew_rate_a_per_s * dt_s
        limited = np.abs(end - current_a) > max_step
        direction = np.sign(end - current_a)
        end = np.where(limited, current_a + direction * max_step, end)
        mean = np.where(limited, current_a + direction * 0.5 * max_step, mean)
        return np.clip(end, 0.0, self.max_current_a), np.clip(mean, 0.0, self.max_current_a)


def make_coil_driver(parameters: CoilDriverParameters | None,
                     max_current_a: float = 2.0) -> IdealCoilDriver | LagCoilDriver:
    """An :class:`IdealCoilDriver` for ``None``, else a :class:`LagCoilDriver`."""
    if parameters is None:
        return IdealCoilDriver(max_current_a)
    return LagCoilDriver(parameters)
