"""The per-step plant: one call per simulated step (the ROS plant node wraps this object).

Protocol
--------
After :meth:`PlantStepper.reset`, call :meth:`PlantStepper.step` once per floor sample,
in time order, at the plant's fixed step::

    outputs_0 = stepper.step(floor[0], command)     # initial outputs; command not used
    outputs_k = stepper.step(floor[k], command)     # advances t[k-1] -> t[k]

Call ``k >= 1`` integrates the interval ``[t[k-1], t[k]]`` with the floor input
interpolated between the two samples (first-order hold, or held at ``floor[k-1]`` for
``"zoh"``/``"euler"``) and the coil driven by ``command``, which is therefore the command
the controller produced from ``outputs_{k-1}`` (the digital controller's own sample and
hold). With ``control_delay_steps = d`` the coil receives the command given ``d`` calls
earlier.

The recursion itself is :meth:`PlantStepper.advance` (command, delay line, coil, level
lookup, ``[z[k+1], a_head, a_seat] = step @ [z[k], u[k], u[k+1]]``, online frequency);
:meth:`PlantStepper.step` adds the sample-time check and the :class:`StepOutputs` record.
The offline step engine (:mod:`mreseat_plant.simulation.engine_step`) calls ``advance``
once per sample, so a lock-step run of the ROS graph reproduces
:func:`~mreseat_plant.simulation.run.simulate` with ``engine="step"``.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.interfaces import Measurement
from mreseat_core.records import positional_constructor
from mreseat_plant.excitation.profiles import FloorSample
from mreseat_plant.simulation.coil import make_coil_driver
from mreseat_plant.simulation.config import SimulationConfig, plant_for
from mreseat_plant.simulation.plant import DiscretePlant, LevelMatrices

__all__ = [
    "PlantStepper",
    "RiceFrequencyEstimator",
    "StepOutputs",
    "initial_state_vector",
    "measurement_from_outputs",
]


class RiceFrequencyEstimator:
    """Online dominant frequency of a signal from its mean-square and its rate's.

    ``f = sqrt(<r^2> / <d^2>) / (2 pi)`` (Rice's mean zero-crossing frequency), with
    ``<.>`` two cascaded first-order exponential averages of time constant
    ``time_constant_s`` each;
    exact for a sine once the averages have settled. Clamped to ``bounds_hz``; the
    start value is returned until the signal is non-zero.
    """

    def __init__(self, initial_hz: float, bounds_hz: tuple[float, float],
                 time_constant_s: float, dt_s: float) -> None:
        self.initial_hz = float(initial_hz)
        self.bounds_hz = (float(bounds_hz[0]), float(bounds_hz[1]))
        self.alpha = 1.0 - math.exp(-dt_s / time_constant_s)
        self.reset()

    def reset(self) -> None:
        """Forget the averages."""
        self._msd1 = self._msd = 0.0
        self._msr1 = self._msr = 0.0
        self.freq_hz = min(max(self.initial_hz, self.bounds_hz[0]), self.bounds_hz[1])

    def update(self, value: float, rate: float) -> float:
        """Add one sample of the signal and its rate; return the estimate [Hz]."""
        a = self.alpha
        # Two cascaded first-order averages: the 2f ripple of d^2 and r^2 of a sine is
        # attenuated twice (about 0.1 % at 4 Hz with 0.5 s, instead of 4 %).
        self._msd1 += a * (value * value - self._msd1)
        self._msr1 += a * (rate * rate - self._msr1)
        self._msd += a * (self._msd1 - self._msd)
        self._msr += a * (self._msr1 - self._msr)
        if self._msd > 0.0 and self._msr > 0.0:
            f = math.sqrt(self._msr / self._msd) / (2.0 * math.pi)
            self.freq_hz = min(max(f, self.bounds_hz[0]), self.bounds_hz[1])
        return self.freq_hz


@dataclass(frozen=True, slots=True)
class StepOutputs:
    """Everything the plant reports at one sample time (SI units, absolute, positive up).

    ``displacement_m``, ``velocity_m_per_s`` and ``accel_m_per_s2`` are per DOF in the
    order of ``dof_names`` (head, upper torso, viscera, lower torso, seat, connector).
    """

    time_s: float
    dof_names: tuple[str, ...]
    displacement_m: tuple[float, ...]
    velocity_m_per_s: tuple[float, ...]
    accel_m_per_s2: tuple[float, ...]
    head_accel_m_per_s2: float
    """Head acceleration [m/s^2] (the controllers' ``a_4``)."""
    seat_accel_m_per_s2: float
    floor: FloorSample
    relative_velocity_m_per_s: float
    """Seat minus floor velocity ``x_s' - x_0'`` [m/s]."""
    mre_deflection_m: float
    """Connector minus floor displacement ``x_c - x_0`` [m] (MRE shear deflection)."""
    mre_strain: float
    """``|x_c - x_0| / thickness`` [-]; the design limit is 0.30 (thesis section 4.4.2)."""
    mre_force_n: float
    """MRE force on the connector [N] (Eq. 5-19) with the coefficients of the last step."""
    command_current_a: float
    """The command passed with this step [A]."""
    coil_current_a: float
    """Coil current at this sample time [A] (the driver's output)."""
    mre_freq_hz: float
    """Frequency [Hz] at which ``G'``, ``G''`` were evaluated for the last step."""

    def measurement(self) -> Measurement:
        """The controller's view of this sample (:class:`mreseat_core.interfaces.Measurement`)."""
        return measurement_from_outputs(self)


def measurement_from_outputs(outputs: StepOutputs) -> Measurement:
    """A :class:`~mreseat_core.interfaces.Measurement` from one step's outputs."""
    seat = outputs.dof_names.index("seat")
    return Measurement(
        time_s=outputs.time_s,
        head_accel_m_per_s2=outputs.head_accel_m_per_s2,
        seat_accel_m_per_s2=outputs.seat_accel_m_per_s2,
        floor_accel_m_per_s2=outputs.floor.accel_m_per_s2,
        seat_velocity_m_per_s=outputs.velocity_m_per_s[seat],
        floor_velocity_m_per_s=outputs.floor.velocity_m_per_s,
        relative_velocity_m_per_s=outputs.relative_velocity_m_per_s,
        mre_deflection_m=outputs.mre_deflection_m,
        coil_current_a=outputs.coil_current_a,
    )


class PlantStepper:
    """The seat plant advanced one fixed step per call (see the module docstring).

    Parameters
    ----------
    plant : DiscretePlant, optional
        Default: the thesis seat of the packaged isolator at ``dt_s``.
    config : SimulationConfig, optional
        Delay, coil, MRE frequency, discretisation and initial-state switches.
    dt_s : float
        Step [s] when ``plant`` is not given (default 1 ms).
    """

    def __init__(self, plant: DiscretePlant | None = None,
                 config: SimulationConfig | None = None, *, dt_s: float = 1e-3) -> None:
        self.config = config or SimulationConfig()
        self.plant = plant_for(plant, self.config, dt_s)
        self.dt_s = self.plant.dt_s
        p = self.plant
        self._n = p.n_dof
        self._n2 = p.n_state
        self._j = p.connector_index
        self._s = p.seat_index
        self._coil = make_coil_driver(self.config.coil, p.max_current_a)
        self._ideal = self.config.coil is None
        self._max_current = p.max_current_a
        self._current_resolution = p.current_resolution_a
        self._freq_resolution = p.freq_resolution_hz
        if self.config.coil is not None and self.config.coil.max_current_a > p.max_current_a:
            msg = (f"coil.max_current_a={self.config.coil.max_current_a!r} exceeds the "
                   f"isolator's max_current_a={p.max_current_a!r} A")
            raise ParameterError(msg)
        self._estimator = (
            RiceFrequencyEstimator(self.config.mre_freq_hz, self.config.mre_freq_bounds_hz,
                                   self.config.mre_freq_time_constant_s, self.dt_s)
            if self.config.mre_frequency == "online" else None
        )
        # w = [z[k], u[k], u[k+1]] (the product's input); out = [z[k+1], a_head, a_seat].
        self._w = np.zeros(p.n_state + 4)
        self._out = np.zeros(p.n_state + 2)
        self._w_state = self._w[: p.n_state]
        self._w_outputs = self._w[: p.n_state + 2]
        self._out_state = self._out[: p.n_state]
        self._output_level: LevelMatrices | None = None
        self._output_matrix = np.zeros((0, 0))
        self.reset()

    # --------------------------------------------------------------- protocol
    def reset(self, initial_state: str | NDArray[np.float64] | None = None) -> None:
        """Start a new run.

        Parameters
        ----------
        initial_state : {"floor", "rest"} or array_like of shape (12,), optional
            ``"floor"``: all masses at the first floor sample's displacement and velocity;
            ``"rest"``: zeros; an array: ``z = [x, x']`` [m, m/s]. Default: the config's.
        """
        init = self.config.initial_state if initial_state is None else initial_state
        if isinstance(init, str):
            if init not in ("floor", "rest"):
                msg = f"initial_state={init!r} is unknown; expected 'floor', 'rest' or an array"
                raise ParameterError(msg)
            self._initial: str | NDArray[np.float64] = init
        else:
            z0 = np.asarray(init, dtype=float)
            if z0.shape != (self.plant.n_state,) or not np.all(np.isfinite(z0)):
                msg = (f"initial_state has shape {z0.shape}; expected {self.plant.n_state} "
                       "finite values [x (m), x' (m/s)]")
                raise ParameterError(msg)
            self._initial = z0.copy()
        self._k = 0
        self._time = 0.0
        self._coil.reset(self.config.initial_current_a)
        self._coil_current = self._coil.read()
        self._delay: deque[float] = deque([self._coil_current] * self.config.control_delay_steps)
        if self._estimator is not None:
            self._estimator.reset()
            self._freq = self._estimator.freq_hz
        else:
            self._freq = self.config.mre_freq_hz
        self._key = self.plant.level_key(self._coil_current, self._freq)
        self._freq_key = self._key[1]  # fixed frequency: the key's second half never changes
        self._level = self.plant.level(self._key)

    @property
    def steps_taken(self) -> int:
        """Number of :meth:`step` (or :meth:`advance`) calls since :meth:`reset`."""
        return self._k

    @property
    def state(self) -> NDArray[np.float64]:
        """Present ``z = [x, x']`` [m, m/s] (a copy)."""
        return self._w[: self.plant.n_state].copy()

    @property
    def level(self) -> LevelMatrices:
        """Discrete plant level used over the last step (after :meth:`reset`: the initial one)."""
        return self._level

    @property
    def level_key(self) -> tuple[int, int]:
        """Quantised ``(current, frequency)`` key of :attr:`level` (``DiscretePlant.level_key``)."""
        return self._key

    @property
    def coil_current_a(self) -> float:
        """Coil current [A] at the present sample (the driver's output)."""
        return self._coil_current

    def step(self, floor_sample: FloorSample, coil_current_a: float) -> StepOutputs:
        """Advance to ``floor_sample.time_s`` with coil command ``coil_current_a`` [A].

        Raises
        ------
        SimulationError
            A sample not one step after the previous one, a non-finite command, or a
            non-finite state (an unstable discretisation, e.g. Euler at a stiff level).
        """
        if not isinstance(floor_sample, FloorSample):
            msg = f"floor_sample={floor_sample!r} is not a FloorSample"
            raise ParameterError(msg)
        if self._k > 0:
            expected = self._time + self.dt_s
            if abs(floor_sample.time_s - expected) > 1e-6 * self.dt_s + 1e-12 * abs(expected):
                msg = (f"floor_sample.time_s={floor_sample.time_s!r} s is not one step "
                       f"(dt_s={self.dt_s!r} s) after the previous sample at {self._time!r} s")
                raise SimulationError(msg)
        command = float(coil_current_a)
        out = self.advance(floor_sample.displacement_m, floor_sample.velocity_m_per_s, command)
        values = out.tolist()  # [z, a_head, a_seat] as floats, checked and packaged
        if not all(map(math.isfinite, values)):
            msg = (f"the plant state became non-finite at t={floor_sample.time_s!r} s "
                   f"(discretisation {self.plant.discretisation!r}, spectral radius "
                   f"{self._level.spectral_radius:.6f}); use 'foh' or 'zoh'")
            raise SimulationError(msg)
        self._time = floor_sample.time_s
        return self._outputs(floor_sample, command, values)

    def advance(self, floor_displacement_m: float, floor_velocity_m_per_s: float,
                command_current_a: float) -> NDArray[np.float64]:
        """The plant recursion: :meth:`step` without its sample checks and output record.

        The first call after :meth:`reset` sets the initial state from the floor sample and
        returns the initial outputs (``command_current_a`` is not used); every later call
        integrates one step with the command, after the delay line and the coil driver,
        at the level of the step-mean current (thesis Eqs 5-1..5-11 discretised, see
        :mod:`~mreseat_plant.simulation.plant`).

        Parameters
        ----------
        floor_displacement_m, floor_velocity_m_per_s : float
            Floor sample ``u[k] = [x0, x0']`` at the new sample time [m, m/s].
        command_current_a : float
            Coil current command [A] (clamped to ``0..max_current_a`` by the coil).

        Returns
        -------
        ndarray, shape (14,)
            ``[z[k], a_head[k], a_seat[k]]`` [m, m/s, m/s^2]: the stepper's own buffer,
            overwritten by the next call (copy what you keep). Not checked for finiteness.

        Raises
        ------
        SimulationError
            A non-finite command.
        """
        x0 = floor_displacement_m
        v0 = floor_velocity_m_per_s
        if self._k == 0:
            return self._start(x0, v0)
        command = command_current_a
        if not math.isfinite(command):
            msg = f"coil current command {command!r} is not finite; expected a value in A"
            raise SimulationError(msg)
        if self._delay:
            self._delay.append(command)
            command = self._delay.popleft()
        if self._ideal:
            limit = self._max_current
            # min(max(command, 0.0), limit) without the builtin calls
            mean = end = 0.0 if command < 0.0 else (limit if command > limit else command)
        else:
            coil = self._coil.advance(command, self.dt_s)
            end, mean = coil.end_current_a, coil.mean_current_a
        self._coil_current = end
        estimator = self._estimator
        key = (round(mean / self._current_resolution),
               self._freq_key if estimator is None else round(self._freq / self._freq_resolution))
        if key != self._key:
            self._level = self.plant.level(key)
            self._key = key
        w, out, n2 = self._w, self._out, self._n2
        w[n2 + 2] = x0
        w[n2 + 3] = v0
        self._level.step.dot(w, out)  # ndarray.dot: the same BLAS product as np.matmul
        self._w_state[...] = self._out_state
        w[n2] = x0
        w[n2 + 1] = v0
        if estimator is not None:
            self._freq = estimator.update(out[self._j] - x0, out[self._n + self._j] - v0)
        self._k += 1
        return out

    # -------------------------------------------------------------- internals
    def _start(self, x0: float, v0: float) -> NDArray[np.float64]:
        """The first call: the initial state and outputs at the first floor sample."""
        w, out, n2 = self._w, self._out, self._n2
        w[:n2] = initial_state_vector(self._initial, x0, v0, self._n)
        w[n2] = x0
        w[n2 + 1] = v0
        out[:n2] = w[:n2]
        out[n2:] = (self.plant.measured_from_state @ w[:n2]
                    + self.plant.measured_from_input @ w[n2: n2 + 2])
        if self._estimator is not None:
            self._freq = self._estimator.update(w[self._j] - x0, w[self._n + self._j] - v0)
        self._k = 1
        return out

    def _outputs(self, floor: FloorSample, command: float, zl: list[float]) -> StepOutputs:
        """The step's outputs from ``zl`` = ``[z, a_head, a_seat]`` at the new sample."""
        p = self.plant
        n, n2 = self._n, p.n_state
        lv = self._level
        matrix = self._output_matrix
        if self._output_level is not lv:
            matrix = self._output_matrix = p.output_matrix(lv)
            self._output_level = lv
        # w[:n2 + 2] is [z, u] at the new sample: accelerations and MRE force in one product
        derived = (matrix @ self._w_outputs).tolist()
        deflection = zl[self._j] - floor.displacement_m
        # StepOutputs fields in order (a frozen record built through its slots)
        return _make_outputs(
            floor.time_s, p.dof_names, tuple(zl[:n]), tuple(zl[n:n2]), tuple(derived[:n]),
            zl[n2], zl[n2 + 1], floor, zl[n + self._s] - floor.velocity_m_per_s, deflection,
            abs(deflection) / p.thickness_m, derived[n], command, self._coil_current, lv.freq_hz,
        )


_make_outputs = positional_constructor(StepOutputs)


def initial_state_vector(initial: str | NDArray[np.float64], floor_displacement_m: float,
                         floor_velocity_m_per_s: float, n_dof: int) -> NDArray[np.float64]:
    """The state ``z = [x, x']`` at the first sample (:attr:`SimulationConfig.initial_state`).

    Parameters
    ----------
    initial : {"floor", "rest"} or ndarray, shape (2 n_dof,)
        ``"floor"``: every mass at the floor's displacement [m] and velocity [m/s];
        ``"rest"``: zeros; an array: that state.
    floor_displacement_m, floor_velocity_m_per_s : float
        The first floor sample [m, m/s].
    n_dof : int
        Number of degrees of freedom.
    """
    if isinstance(initial, str):
        z0 = np.zeros(2 * n_dof)
        if initial == "floor":
            z0[:n_dof] = floor_displacement_m
            z0[n_dof:] = floor_velocity_m_per_s
        return z0
    return np.array(initial, dtype=float)
