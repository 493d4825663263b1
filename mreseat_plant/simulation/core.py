"""Offline runs of the seat plant: ``simulate`` (one plant) and ``simulate_batch`` (many).

Everything here is the :class:`~mreseat_plant.simulation.stepper.PlantStepper` loop or an
exact reformulation of it for a special case:

``engine="step"``
    The stepper loop itself, one controller call per sample. Always valid.
``engine="lean"``
    The same loop and arithmetic for an ideal coil and a fixed MRE frequency (any
    control delay), with the bookkeeping cut down, and the controller's
    ``offline_step`` hook (:class:`mreseat_core.interfaces.OfflineStepController`) used
    when it has one instead of a ``Measurement`` per step. Bit-for-bit equal to
    ``"step"`` (``tests/test_fast_closed_loop.py``).
``engine="constant"``
    The current never changes (a :class:`~mreseat_control.passive.PassiveController`
    with an ideal coil and fixed MRE frequency): the plant is one LTI recursion, solved
    in modal coordinates with one first-order ``scipy.signal.lfilter`` per mode (no
    Python loop over samples).
``engine="switching"``
    A stateless controller with a few current levels (on-off skyhook) and an ideal coil:
    the constant-level trajectories of every level are precomputed as above, and from
    any state the next ``L`` samples at a level follow from
    ``z[k+j] = zeta[k+j] + phi^j (z[k] - zeta[k])``; the rule is evaluated on all of them
    at once and the loop only stops where the chosen level changes.
``engine="auto"`` (default)
    The fastest valid one (constant, then switching, then lean, then step). The
    constant and switching paths agree with the step loop to rounding (tests: relative
    1e-9); a switching decision could only differ at an exact tie
    ``x_s'(x_s' - x_0') = 0`` perturbed by rounding. The lean path is bit-for-bit equal.
"""

from __future__ import annotations

import csv
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.interfaces import (
    BatchController,
    BatchMeasurement,
    Controller,
    SwitchingController,
    measurement_factory,
)
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.coil import make_coil_driver
from mreseat_plant.simulation.config import SimulationConfig, default_plant_for
from mreseat_plant.simulation.plant import DiscretePlant, LevelMatrices
from mreseat_plant.simulation.stepper import PlantStepper

__all__ = [
    "ENGINES",
    "BatchResult",
    "SimulationResult",
    "constant_current_states",
    "simulate",
    "simulate_batch",
    "simulate_constant_current",
]

ENGINES = ("auto", "step", "lean", "constant", "switching")

_SUBNORMAL_GUARD = 1e-150
"""Offset of the modal coordinates in :func:`constant_current_states` (see there)."""

DIVERGENCE_LIMIT_M = 10.0
"""A displacement beyond this [m] means the recursion diverged (an unstable discretisation)."""

MRE_STRAIN_LIMIT = 0.30
"""Design limit of the MRE shear strain (thesis section 4.4.2, Eq. 4-35)."""


# ======================================================================= results
@dataclass(frozen=True, slots=True)
class SimulationResult:
    """Time histories of one run (SI units; absolute motion, positive up).

    Arrays have ``n`` rows, one per floor sample; per-DOF arrays have one column per
    entry of ``dof_names``. ``coil_current_a[k]`` is the coil current at ``t[k]``;
    ``command_current_a[k]`` the command computed from the outputs at ``t[k]``.
    """

    excitation: str
    controller: str
    dt_s: float
    dof_names: tuple[str, ...]
    time_s: NDArray[np.float64]
    displacement_m: NDArray[np.float64]
    velocity_m_per_s: NDArray[np.float64]
    accel_m_per_s2: NDArray[np.float64]
    floor_displacement_m: NDArray[np.float64]
    floor_velocity_m_per_s: NDArray[np.float64]
    floor_accel_m_per_s2: NDArray[np.float64]
    mre_deflection_m: NDArray[np.float64]
    mre_strain: NDArray[np.float64]
    mre_force_n: NDArray[np.float64]
    command_current_a: NDArray[np.float64]
    coil_current_a: NDArray[np.float64]
    mre_freq_hz: NDArray[np.float64]
    engine: str
    config: SimulationConfig = field(default_factory=SimulationConfig)
    mre_strain_limit: float = MRE_STRAIN_LIMIT

    @property
    def fs_hz(self) -> float:
        """Sample rate [Hz]."""
        return 1.0 / self.dt_s

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.time_s.size)

    def _col(self, name: str) -> int:
        try:
            return self.dof_names.index(name)
        except ValueError:
            msg = f"unknown DOF {name!r}; expected one of {self.dof_names!r}"
            raise ParameterError(msg) from None

    def accel(self, dof: str) -> NDArray[np.float64]:
        """Absolute acceleration of one DOF [m/s^2]."""
        return self.accel_m_per_s2[:, self._col(dof)]

    def velocity(self, dof: str) -> NDArray[np.float64]:
        """Absolute velocity of one DOF [m/s]."""
        return self.velocity_m_per_s[:, self._col(dof)]

    def displacement(self, dof: str) -> NDArray[np.float64]:
        """Absolute displacement of one DOF [m]."""
        return self.displacement_m[:, self._col(dof)]

    @property
    def head_accel_m_per_s2(self) -> NDArray[np.float64]:
        """Head acceleration [m/s^2]."""
        return self.accel("head")

    @property
    def relative_velocity_m_per_s(self) -> NDArray[np.float64]:
        """Seat minus floor velocity [m/s]."""
        return self.velocity("seat") - self.floor_velocity_m_per_s

    @property
    def states(self) -> NDArray[np.float64]:
        """``z = [x, x']`` per sample, shape (n, 12)."""
        return np.hstack([self.displacement_m, self.velocity_m_per_s])

    def columns(self) -> dict[str, NDArray[np.float64]]:
        """Every time history by CSV column name (units in the names)."""
        cols: dict[str, NDArray[np.float64]] = {"time_s": self.time_s}
        for i, name in enumerate(self.dof_names):
            cols[f"{name}_displacement_m"] = self.displacement_m[:, i]
            cols[f"{name}_velocity_m_per_s"] = self.velocity_m_per_s[:, i]
            cols[f"{name}_accel_m_per_s2"] = self.accel_m_per_s2[:, i]
        cols.update(
            floor_displacement_m=self.floor_displacement_m,
            floor_velocity_m_per_s=self.floor_velocity_m_per_s,
            floor_accel_m_per_s2=self.floor_accel_m_per_s2,
            relative_velocity_m_per_s=self.relative_velocity_m_per_s,
            mre_deflection_m=self.mre_deflection_m,
            mre_strain=self.mre_strain,
            mre_force_n=self.mre_force_n,
            command_current_a=self.command_current_a,
            coil_current_a=self.coil_current_a,
            mre_freq_hz=self.mre_freq_hz,
        )
        return cols

    def to_csv(self, path: str | Path) -> Path:
        """Write :meth:`columns` as CSV (header row of column names)."""
        p = Path(path)
        cols = self.columns()
        try:
            p.parent.mkdir(parents=True, exist_ok=True)
            with p.open("w", newline="") as handle:
                writer = csv.writer(handle)
                writer.writerow(cols)
                writer.writerows(np.column_stack(list(cols.values())).tolist())
        except OSError as err:
            msg = f"cannot write CSV {p}: {err.strerror}"
            raise SimulationError(msg) from err
        return p


@dataclass(frozen=True, slots=True)
class BatchResult:
    """Time histories of ``P`` parallel runs (leading axis = plant)."""

    excitation: str
    dt_s: float
    dof_names: tuple[str, ...]
    time_s: NDArray[np.float64]
    states: NDArray[np.float64]
    """``z`` per plant and sample, shape (P, n, 12)."""
    accel_m_per_s2: NDArray[np.float64]
    """Absolute accelerations, shape (P, n, 6)."""
    mre_deflection_m: NDArray[np.float64]
    command_current_a: NDArray[np.float64]
    coil_current_a: NDArray[np.float64]
    mre_strain: NDArray[np.float64]

    @property
    def head_accel_m_per_s2(self) -> NDArray[np.float64]:
        """Head acceleration [m/s^2], shape (P, n)."""
        return self.accel_m_per_s2[..., self.dof_names.index("head")]

    @property
    def n_plants(self) -> int:
        """Number of parallel plants."""
        return int(self.states.shape[0])


# ===================================================================== helpers
def _check_excitation(excitation: FloorExcitation, plant: DiscretePlant) -> None:
    if not isinstance(excitation, FloorExcitation):
        msg = f"excitation={excitation!r} is not a FloorExcitation"
        raise ParameterError(msg)
    if abs(excitation.dt_s - plant.dt_s) > 1e-9 * plant.dt_s:
        msg = (f"excitation sample interval {excitation.dt_s!r} s differs from the plant step "
               f"dt_s={plant.dt_s!r} s")
        raise ParameterError(msg)


def _plant_for(plant: DiscretePlant | None, config: SimulationConfig,
               excitation: FloorExcitation) -> DiscretePlant:
    if plant is None:
        return default_plant_for(config, excitation.dt_s)
    if plant.discretisation != config.discretisation:
        msg = (f"plant discretisation {plant.discretisation!r} differs from config "
               f"discretisation {config.discretisation!r}")
        raise ParameterError(msg)
    return plant


def _initial_state(config: SimulationConfig, excitation: FloorExcitation,
                   n_dof: int) -> NDArray[np.float64]:
    z0 = np.zeros(2 * n_dof)
    if config.initial_state == "floor":
        z0[:n_dof] = excitation.displacement_m[0]
        z0[n_dof:] = excitation.velocity_m_per_s[0]
    return z0


def constant_current_states(level: LevelMatrices, inputs: NDArray[np.float64],
                            z0: NDArray[np.float64]) -> NDArray[np.float64]:
    """States of the LTI recursion at one level for the whole horizon, without a loop.

    ``z[k+1] = phi z[k] + gamma0 u[k] + gamma1 u[k+1]`` is diagonalised,
    ``phi = V diag(lam) V^-1``; each modal coordinate ``q[k+1] = lam q[k] + g[k]`` is one
    first-order ``scipy.signal.lfilter``, one per complex-conjugate pair (the partner is
    its conjugate) and per real mode.

    Parameters
    ----------
    level : LevelMatrices
        The discrete plant at the constant level.
    inputs : ndarray, shape (n, 2)
        ``u = [x0, x0']`` per sample.
    z0 : ndarray, shape (12,)
        State at sample 0.

    Returns
    -------
    ndarray, shape (n, 12)

    Raises
    ------
    SimulationError
        ``phi`` (nearly) defective: eigenvector matrix condition number above 1e9.
    """
    modal = level.modal()
    if not modal.usable:
        msg = (f"phi at {level.current_a:g} A is (nearly) defective (eigenvector condition "
               f"number {modal.condition:.3g}); use the step engine")
        raise SimulationError(msg)
    n = inputs.shape[0]
    states = np.empty((n, z0.size))
    states[0] = z0
    if n == 1:
        return states
    pair_inputs = np.empty((4, n - 1))
    pair_inputs[:2] = inputs[:-1].T
    pair_inputs[2:] = inputs[1:].T
    n_c = modal.lam_complex.size
    buffer = np.empty((n - 1, modal.output_matrix.shape[0]))
    # The modal coordinates are shifted by a negligible constant b so that fast decaying
    # modes never reach subnormal floats (100x slower arithmetic): q' = q + b solves the
    # same recursion with g + (1 - lam) b.
    if n_c:
        b = _SUBNORMAL_GUARD * (1.0 + 1.0j)
        g = modal.weights_complex @ pair_inputs
        g += ((1.0 - modal.lam_complex) * b)[:, None]
        q0 = modal.inv_complex @ z0 + b
        view = buffer[:, : 2 * n_c].view(np.complex128)
        for m, lam_m in enumerate(modal.lam_complex):
            view[:, m] = scipy.signal.lfilter([1.0], [1.0, -lam_m], g[m], zi=[lam_m * q0[m]])[0]
    if modal.lam_real.size:
        b_r = _SUBNORMAL_GUARD
        g_r = modal.weights_real @ pair_inputs
        g_r += ((1.0 - modal.lam_real) * b_r)[:, None]
        q0_r = modal.inv_real @ z0 + b_r
        for m, lam_m in enumerate(modal.lam_real):
            buffer[:, 2 * n_c + m] = scipy.signal.lfilter([1.0], [1.0, -lam_m], g_r[m],
                                                          zi=[lam_m * q0_r[m]])[0]
    # Remove the guard offset after the change of coordinates (one 12-vector).
    offset = np.empty(modal.output_matrix.shape[0])
    offset[0:2 * n_c:2] = _SUBNORMAL_GUARD
    offset[1:2 * n_c:2] = _SUBNORMAL_GUARD
    offset[2 * n_c:] = _SUBNORMAL_GUARD
    with np.errstate(over="ignore", invalid="ignore"):  # an unstable level is reported later
        np.matmul(buffer, modal.output_matrix, out=states[1:])
        states[1:] -= offset @ modal.output_matrix
    return states


def _finish(plant: DiscretePlant, excitation: FloorExcitation, controller_name: str,
            config: SimulationConfig, engine: str, states: NDArray[np.float64],
            command: NDArray[np.float64], coil: NDArray[np.float64],
            k_lv: NDArray[np.float64], c_lv: NDArray[np.float64],
            f_lv: NDArray[np.float64]) -> SimulationResult:
    """Assemble a result; ``k_lv``/``c_lv``/``f_lv`` are the MRE coefficients and frequency
    of the level of the step that ended at each sample (sample 0: the initial level)."""
    peak = float(np.max(np.abs(states[:, :plant.n_dof])))
    if not peak <= DIVERGENCE_LIMIT_M:  # also catches NaN
        if not np.all(np.isfinite(states)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(states), axis=1))[0])
            msg = (f"the plant state became non-finite at t={float(excitation.time_s[bad]):g} "
                   f"s (discretisation {plant.discretisation!r}); use 'foh' or 'zoh'")
            raise SimulationError(msg)
        bad = int(np.flatnonzero(np.max(np.abs(states[:, :plant.n_dof]), axis=1)
                                 > DIVERGENCE_LIMIT_M)[0])
        msg = (f"the simulation diverged: a displacement of {peak:.3g} m (> "
               f"{DIVERGENCE_LIMIT_M:g} m) from t={float(excitation.time_s[bad]):g} s "
               f"(discretisation {plant.discretisation!r}); use 'foh' or 'zoh'")
        raise SimulationError(msg)
    if not np.all(np.isfinite(states[-1])):
        msg = (f"the plant state became non-finite at the last sample "
               f"(discretisation {plant.discretisation!r}); use 'foh' or 'zoh'")
        raise SimulationError(msg)
    u = excitation.inputs()
    n = plant.n_dof
    acc = plant.accelerations(states, u, k_lv, c_lv)
    deflection = states[:, plant.connector_index] - excitation.displacement_m
    return SimulationResult(
        excitation=excitation.name, controller=controller_name, dt_s=plant.dt_s,
        dof_names=plant.dof_names, time_s=excitation.time_s,
        displacement_m=states[:, :n], velocity_m_per_s=states[:, n:], accel_m_per_s2=acc,
        floor_displacement_m=excitation.displacement_m,
        floor_velocity_m_per_s=excitation.velocity_m_per_s,
        floor_accel_m_per_s2=excitation.accel_m_per_s2,
        mre_deflection_m=deflection, mre_strain=np.abs(deflection) / plant.thickness_m,
        mre_force_n=plant.mre_force_n(states, u, k_lv, c_lv),
        command_current_a=command, coil_current_a=coil, mre_freq_hz=f_lv, engine=engine,
        config=config,
    )


# ================================================================== engines
def _run_step(plant: DiscretePlant, excitation: FloorExcitation, controller: Controller,
              config: SimulationConfig, progress: bool) -> SimulationResult:
    stepper = PlantStepper(plant, config)
    n = excitation.n_samples
    n2 = plant.n_state
    nd = plant.n_dof
    j, s = plant.connector_index, plant.seat_index
    states = np.empty((n, n2))
    command = np.empty(n)
    coil = np.empty(n)
    levels: list[LevelMatrices] = []
    level_ids = np.empty(n, dtype=np.intp)
    t = excitation.time_s.tolist()
    x0s = excitation.displacement_m.tolist()
    v0s = excitation.velocity_m_per_s.tolist()
    a0s = excitation.accel_m_per_s2.tolist()
    dt = plant.dt_s
    controller.reset()
    make_measurement = measurement_factory()
    control = controller.step
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, file=sys.stderr, desc="simulate", unit="step", mininterval=0.5)
    # Sample 0 (initial outputs) and, when the stepper needs its own bookkeeping (coil
    # model, delay line, online frequency), every sample, through the stepper itself.
    simple = stepper._ideal and not stepper._delay and stepper._estimator is None
    out = stepper._advance(x0s[0], v0s[0], 0.0)
    level = stepper._level
    # Simple path: the stepper's work vector [z[k], u[k], u[k+1]] for every k, with the
    # inputs filled in beforehand; row k+1's state is written by the step from row k.
    u_all = excitation.inputs()
    w_all = np.empty((n, n2 + 4))
    w_all[0, :n2] = stepper._w[:n2]
    w_all[:, n2:n2 + 2] = u_all
    w_all[:-1, n2 + 2:] = u_all[1:]
    w_all[-1, n2 + 2:] = u_all[-1]
    outs = np.empty((n, n2 + 2))
    outs[0] = out
    step_matrix = level.step
    last_key = stepper._key
    fkey = last_key[1]
    res = plant.current_resolution_a
    imax = plant.max_current_a
    isfinite = math.isfinite
    matmul = np.matmul
    # Sample 0: the initial outputs.
    levels.append(level)
    level_ids[0] = 0
    states[0] = out[:n2]
    coil_now = stepper._coil_current
    coil[0] = coil_now
    vals = out.tolist()
    vs = vals[nd + s]
    cmd = float(control(make_measurement(t[0], vals[n2], vals[n2 + 1], a0s[0], vs, v0s[0],
                                         vs - v0s[0], vals[j] - x0s[0], coil_now), dt))
    command[0] = cmd
    if simple:
        # Exactly PlantStepper._advance for the ideal coil without delay.
        commands = [cmd]
        ids = [0]
        for k in range(1, n):
            if not isfinite(cmd):
                msg = f"coil current command {cmd!r} is not finite; expected a value in A"
                raise SimulationError(msg)
            coil_now = min(max(cmd, 0.0), imax)
            key = (round(coil_now / res), fkey)
            if key != last_key:
                level = plant.level(key)
                step_matrix = level.step
                last_key = key
                levels.append(level)
            ids.append(len(levels) - 1)
            out = outs[k]
            matmul(step_matrix, w_all[k - 1], out=out)
            w_all[k, :n2] = out[:n2]
            x0 = x0s[k]
            v0 = v0s[k]
            vals = out.tolist()
            vs = vals[nd + s]
            cmd = float(control(make_measurement(t[k], vals[n2], vals[n2 + 1], a0s[k], vs,
                                                 v0, vs - v0, vals[j] - x0, coil_now), dt))
            commands.append(cmd)
            if bar is not None and k % 1000 == 999:
                bar.update(1000)
        states = w_all[:, :n2].copy()
        command = np.asarray(commands)
        coil[1:] = np.clip(command[:-1], 0.0, imax)
        level_ids = np.asarray(ids, dtype=np.intp)
    else:
        for k in range(1, n):
            x0 = x0s[k]
            v0 = v0s[k]
            out = stepper._advance(x0, v0, cmd)
            level = stepper._level
            coil_now = stepper._coil_current
            if levels[-1] is not level:
                levels.append(level)
            level_ids[k] = len(levels) - 1
            states[k] = out[:n2]
            coil[k] = coil_now
            vals = out.tolist()
            vs = vals[nd + s]
            cmd = float(control(make_measurement(t[k], vals[n2], vals[n2 + 1], a0s[k], vs,
                                                 v0, vs - v0, vals[j] - x0, coil_now), dt))
            command[k] = cmd
            if bar is not None and k % 1000 == 999:
                bar.update(1000)
    if bar is not None:
        bar.close()
    k_lv = np.array([lv.stiffness_n_per_m for lv in levels])[level_ids]
    c_lv = np.array([lv.damping_n_s_per_m for lv in levels])[level_ids]
    freq = np.array([lv.freq_hz for lv in levels])[level_ids]
    return _finish(plant, excitation, controller.name, config, "step", states, command, coil,
                   k_lv, c_lv, freq)


def _lean_ok(config: SimulationConfig) -> bool:
    return config.coil is None and config.mre_frequency == "fixed"


def _run_lean(plant: DiscretePlant, excitation: FloorExcitation, controller: Controller,
              config: SimulationConfig, progress: bool) -> SimulationResult:
    """The step loop for an ideal coil and a fixed MRE frequency (any control delay).

    Exactly the arithmetic of :func:`_run_step` (the same level matrices, the same
    ``step @ [z[k], u[k], u[k+1]]`` product per step), with less around it: the product
    writes ``[z[k+1], a_head, a_seat]`` straight into the next row of the work array
    (whose ``u[k+1]`` entries are then restored), the level is looked up in a per-run
    dict by its integer current key, and a controller with ``offline_step``
    (:class:`mreseat_core.interfaces.OfflineStepController`) is called with plain floats
    instead of a :class:`~mreseat_core.interfaces.Measurement`.
    """
    stepper = PlantStepper(plant, config)
    n = excitation.n_samples
    n2 = plant.n_state
    nd = plant.n_dof
    j, s = plant.connector_index, plant.seat_index
    t = excitation.time_s.tolist()
    x0s = excitation.displacement_m.tolist()
    v0s = excitation.velocity_m_per_s.tolist()
    a0s = excitation.accel_m_per_s2.tolist()
    dt = plant.dt_s
    delay = config.control_delay_steps
    controller.reset()
    hook = getattr(controller, "offline_step", None)
    fast = hook(excitation.accel_m_per_s2, dt) if callable(hook) else None
    make_measurement = measurement_factory()
    control = controller.step
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, file=sys.stderr, desc="simulate", unit="step", mininterval=0.5)
        bar.update(1)  # sample 0
    out = stepper._advance(x0s[0], v0s[0], 0.0)
    initial_key = stepper._key
    fkey = initial_key[1]
    levels: dict[int, LevelMatrices] = {initial_key[0]: stepper._level}
    # Row k: [z[k], u[k], u[k+1]]; the product of step k writes [z[k+1], a_head, a_seat]
    # over row k+1's [z, u[k+1]] and u[k+1] is put back after reading the outputs.
    work = np.empty((n, n2 + 4))
    u_all = excitation.inputs()
    work[:, n2:n2 + 2] = u_all
    work[:-1, n2 + 2:] = u_all[1:]
    work[-1, n2 + 2:] = u_all[-1]
    work[0, :n2] = out[:n2]
    res = plant.current_resolution_a
    imax = plant.max_current_a
    isfinite = math.isfinite
    init_coil = stepper._coil_current
    coil_now = init_coil
    vals = out.tolist()
    vs = vals[nd + s]
    if fast is not None:
        cmd = fast(t[0], vals[n2], vals[n2 + 1], a0s[0], vs, v0s[0], vs - v0s[0],
                   vals[j] - x0s[0], coil_now)
    else:
        cmd = float(control(make_measurement(t[0], vals[n2], vals[n2 + 1], a0s[0], vs,
                                             v0s[0], vs - v0s[0], vals[j] - x0s[0], coil_now),
                            dt))
    commands = [cmd]
    keys = [initial_key[0]]
    last_key = initial_key[0]
    dot = stepper._level.step.dot
    dots = {last_key: dot}
    rows_in = iter(work)
    rows_out = iter(work[1:, :n2 + 2])
    chunk = 1000
    for start in range(1, n, chunk):
        stop = min(start + chunk, n)
        # zip stops at the list slices before it draws from the row iterators.
        for tk, x0, v0, a0, w_in, row in zip(t[start:stop], x0s[start:stop], v0s[start:stop],
                                             a0s[start:stop], rows_in, rows_out, strict=False):
            if not isfinite(cmd):
                msg = f"coil current command {cmd!r} is not finite; expected a value in A"
                raise SimulationError(msg)
            if delay:
                applied = commands[-1 - delay] if len(commands) > delay else init_coil
            else:
                applied = cmd
            # min(max(applied, 0.0), imax), without the builtin calls
            coil_now = 0.0 if applied < 0.0 else (imax if applied > imax else applied)
            key = round(coil_now / res)
            if key != last_key:
                dot = dots.get(key)  # type: ignore[assignment]
                if dot is None:
                    level = plant.level((key, fkey))
                    levels[key] = level
                    dot = level.step.dot
                    dots[key] = dot
                last_key = key
            keys.append(key)
            dot(w_in, row)
            vals = row.tolist()
            row[n2] = x0
            row[n2 + 1] = v0
            vs = vals[nd + s]
            if fast is not None:
                cmd = fast(tk, vals[n2], vals[n2 + 1], a0, vs, v0, vs - v0, vals[j] - x0,
                           coil_now)
            else:
                cmd = float(control(make_measurement(tk, vals[n2], vals[n2 + 1], a0, vs, v0,
                                                     vs - v0, vals[j] - x0, coil_now), dt))
            commands.append(cmd)
        if bar is not None:
            bar.update(stop - start)
    if bar is not None:
        bar.close()
    states = work[:, :n2].copy()
    command = np.asarray(commands, dtype=float)
    applied_cmd = np.empty(n)
    applied_cmd[0] = init_coil
    head = min(delay, n - 1)
    applied_cmd[1:1 + head] = init_coil
    applied_cmd[1 + head:] = command[:n - 1 - head]
    coil = np.clip(applied_cmd, 0.0, imax)
    coil[0] = init_coil
    key_ids = np.asarray(keys, dtype=np.intp)
    unique = np.unique(key_ids)
    k_of = np.array([levels[int(i)].stiffness_n_per_m for i in unique])
    c_of = np.array([levels[int(i)].damping_n_s_per_m for i in unique])
    f_of = np.array([levels[int(i)].freq_hz for i in unique])
    where = np.searchsorted(unique, key_ids)
    return _finish(plant, excitation, controller.name, config, "lean", states, command, coil,
                   k_of[where], c_of[where], f_of[where])


def _constant_level_ok(config: SimulationConfig, current: float, plant: DiscretePlant) -> bool:
    clamped = min(max(current, 0.0), plant.max_current_a)
    init = min(max(config.initial_current_a, 0.0), plant.max_current_a)
    if config.mre_frequency != "fixed":
        return False
    if config.coil is None:
        return config.control_delay_steps == 0 or init == clamped
    return init == clamped


def simulate_constant_current(excitation: FloorExcitation, current_a: float,
                              config: SimulationConfig | None = None, *,
                              plant: DiscretePlant | None = None,
                              controller_name: str | None = None) -> SimulationResult:
    """A run at one constant coil current (the passive seat), vectorised over the horizon.

    Equal to ``simulate(excitation, PassiveController(current_a), config, engine="step")``
    to rounding. Needs a fixed MRE frequency, and an ideal coil without delay or an
    initial current equal to ``current_a``.
    """
    cfg = config or SimulationConfig()
    p = _plant_for(plant, cfg, excitation)
    _check_excitation(excitation, p)
    current = float(current_a)
    if not np.isfinite(current):
        msg = f"current_a={current_a!r} is not finite; expected 0..{p.max_current_a} A"
        raise ParameterError(msg)
    if not _constant_level_ok(cfg, current, p):
        msg = ("the constant-current path needs mre_frequency='fixed' and an applied current "
               "that never changes (ideal coil without delay, or initial_current_a equal to "
               "current_a); use simulate(..., engine='step')")
        raise ParameterError(msg)
    clamped = min(max(current, 0.0), p.max_current_a)
    level = p.level_at(clamped, cfg.mre_freq_hz)
    z0 = _initial_state(cfg, excitation, p.n_dof)
    states = constant_current_states(level, excitation.inputs(), z0)
    n = excitation.n_samples
    init = min(max(cfg.initial_current_a, 0.0), p.max_current_a)
    coil = np.full(n, clamped)
    coil[0] = init
    first = p.level_at(init, cfg.mre_freq_hz)
    k_lv = np.full(n, level.stiffness_n_per_m)
    c_lv = np.full(n, level.damping_n_s_per_m)
    k_lv[0] = first.stiffness_n_per_m
    c_lv[0] = first.damping_n_s_per_m
    freq = np.full(n, level.freq_hz)
    name = controller_name or f"passive-{clamped:g}A"
    return _finish(p, excitation, name, cfg, "constant", states, np.full(n, current), coil,
                   k_lv, c_lv, freq)


def _measurements(plant: DiscretePlant, states: NDArray[np.float64], u: NDArray[np.float64],
                  a0: NDArray[np.float64], t: NDArray[np.float64],
                  coil_a: float | NDArray[np.float64]) -> BatchMeasurement:
    nd, s, j = plant.n_dof, plant.seat_index, plant.connector_index
    meas = states @ plant.measured_from_state.T + u @ plant.measured_from_input.T
    vs = states[..., nd + s]
    v0 = u[..., 1]
    return BatchMeasurement(
        time_s=t, head_accel_m_per_s2=meas[..., 0], seat_accel_m_per_s2=meas[..., 1],
        floor_accel_m_per_s2=a0, seat_velocity_m_per_s=vs, floor_velocity_m_per_s=v0,
        relative_velocity_m_per_s=vs - v0, mre_deflection_m=states[..., j] - u[..., 0],
        coil_current_a=np.full(vs.shape, coil_a) if np.ndim(coil_a) == 0 else np.asarray(coil_a),
    )


def _switching_ok(controller: object, config: SimulationConfig, plant: DiscretePlant) -> bool:
    if not isinstance(controller, SwitchingController):
        return False
    return config.coil is None and config.mre_frequency == "fixed"


def _run_switching(plant: DiscretePlant, excitation: FloorExcitation, controller: Controller,
                   config: SimulationConfig, min_horizon: int = 128,
                   max_horizon: int = 512, growth: float = 2.0) -> SimulationResult:
    sw: SwitchingController = controller  # type: ignore[assignment]
    levels_a = [min(max(float(i), 0.0), plant.max_current_a) for i in sw.switching_levels_a]
    init = min(max(config.initial_current_a, 0.0), plant.max_current_a)
    level_currents = [*levels_a, init]
    init_index = len(levels_a)
    lvs = [plant.level_at(i, config.mre_freq_hz) for i in level_currents]
    for lv in lvs:
        if lv.spectral_radius >= 1.0:
            msg = (f"discretisation {plant.discretisation!r} is unstable at "
                   f"{lv.current_a:g} A (spectral radius {lv.spectral_radius:.6f}); "
                   "the switching path cannot be used")
            raise SimulationError(msg)
    u = excitation.inputs()
    a0 = excitation.accel_m_per_s2
    t = excitation.time_s
    n = excitation.n_samples
    z0 = _initial_state(config, excitation, plant.n_dof)
    d = config.control_delay_steps
    nz = plant.n_state
    nd, seat, conn = plant.n_dof, plant.seat_index, plant.connector_index
    # The rule sees [a_head, a_seat, x_s', x_c] (+ floor terms): 4 rows of the state.
    c_obs = np.zeros((4, nz))
    c_obs[:2] = plant.measured_from_state
    c_obs[2, nd + seat] = 1.0
    c_obs[3, conn] = 1.0
    d_obs = np.zeros((4, 2))
    d_obs[:2] = plant.measured_from_input
    trajectories: dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
    powers: dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}

    def trajectory(i: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Constant-level states and their observed rows over the whole horizon."""
        if i not in trajectories:
            zeta = constant_current_states(lvs[i], u, z0)
            trajectories[i] = (zeta, zeta @ c_obs.T + u @ d_obs.T)
        return trajectories[i]

    def power(i: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``phi^j`` stacked (for states) and ``c_obs phi^j`` stacked (for the rule)."""
        if i not in powers:
            full = lvs[i].powers(max_horizon)
            memo_key = ("observed", max_horizon)
            obs = lvs[i].power_cache.get(memo_key)
            if obs is None:
                obs = np.matmul(c_obs, full.reshape(max_horizon, nz, nz)).reshape(-1, nz)
                lvs[i].power_cache[memo_key] = obs
            powers[i] = (full, obs)
        return powers[i]

    controller.reset()
    states = np.empty((n, plant.n_state))
    states[0] = z0
    decisions = np.empty(n, dtype=np.intp)
    decisions[0] = int(sw.select_level(_measurements(plant, z0[None], u[:1], a0[:1], t[:1],
                                                     np.array([init])))[0])
    applied_index = np.empty(n, dtype=np.intp)
    applied_index[0] = init_index

    def applied_at(m: int) -> int:
        return int(decisions[m - d]) if m >= d else init_index

    x0, v0 = u[:, 0], u[:, 1]
    coil_rows = [np.full(max_horizon, c) for c in level_currents]
    k = 0
    horizon = min_horizon
    while k < n - 1:
        i = applied_at(k)
        length = min(horizon, n - 1 - k)
        zeta, obs_zeta = trajectory(i)
        p_full, p_obs = power(i)
        lo, hi = k + 1, k + 1 + length
        dz = states[k] - zeta[k]
        obs = (p_obs[: length * 4] @ dz).reshape(length, 4)
        obs += obs_zeta[lo:hi]
        vs = obs[:, 2]
        spec_dec = np.asarray(sw.select_level(BatchMeasurement(
            time_s=t[lo:hi], head_accel_m_per_s2=obs[:, 0], seat_accel_m_per_s2=obs[:, 1],
            floor_accel_m_per_s2=a0[lo:hi], seat_velocity_m_per_s=vs,
            floor_velocity_m_per_s=v0[lo:hi], relative_velocity_m_per_s=vs - v0[lo:hi],
            mre_deflection_m=obs[:, 3] - x0[lo:hi], coil_current_a=coil_rows[i][:length],
        )), dtype=np.intp)
        decisions[lo:hi] = spec_dec  # rows past the accepted ones are redone next time
        # Applied level of step m (m = k+1 .. k+length-1) is D[m - d].
        if d == 0:
            upcoming = spec_dec[: length - 1]
        else:
            past = [applied_at(m) for m in range(k + 1, min(k + 1 + d, k + length))]
            upcoming = np.concatenate([np.asarray(past, dtype=np.intp),
                                       spec_dec[: max(length - 1 - d, 0)]])[: length - 1]
        differs = upcoming != i
        first = int(differs.argmax()) if upcoming.size else 0
        accepted = first + 1 if upcoming.size and differs[first] else length
        block = states[lo:lo + accepted]
        np.matmul(p_full[: accepted * nz], dz, out=block.reshape(-1))
        block += zeta[lo:lo + accepted]
        applied_index[lo:lo + accepted] = i
        k += accepted
        horizon = min(max(int(growth * accepted), min_horizon), max_horizon)
    command = np.asarray(levels_a)[decisions]
    coil = np.asarray(level_currents)[applied_index]
    k_lv = np.array([lv.stiffness_n_per_m for lv in lvs])[applied_index]
    c_lv = np.array([lv.damping_n_s_per_m for lv in lvs])[applied_index]
    freq = np.array([lv.freq_hz for lv in lvs])[applied_index]
    return _finish(plant, excitation, controller.name, config, "switching", states, command,
                   coil, k_lv, c_lv, freq)


def simulate(excitation: FloorExcitation, controller: Controller,
             config: SimulationConfig | None = None, *, plant: DiscretePlant | None = None,
             engine: str = "auto", progress: bool = False) -> SimulationResult:
    """Run ``controller`` on the seat plant driven by ``excitation``.

    Parameters
    ----------
    excitation : FloorExcitation
        Floor motion; its sample interval is the plant step.
    controller : mreseat_core.interfaces.Controller
        Measurements in, current command out (reset before the run).
    config : SimulationConfig, optional
        Realism switches (default: FOH, no delay, ideal coil, fixed 10 Hz MRE frequency).
    plant : DiscretePlant, optional
        Default: the thesis seat of the packaged isolator file.
    engine : {"auto", "step", "lean", "constant", "switching"}
        See the module docstring.
    progress : bool
        Show a tqdm bar on stderr (step engine).

    Returns
    -------
    SimulationResult
    """
    cfg = config or SimulationConfig()
    if engine not in ENGINES:
        msg = f"engine={engine!r} is unknown; expected one of {ENGINES}"
        raise ParameterError(msg)
    if not isinstance(controller, Controller):
        msg = f"controller={controller!r} does not implement mreseat_core.interfaces.Controller"
        raise ParameterError(msg)
    p = _plant_for(plant, cfg, excitation)
    _check_excitation(excitation, p)
    constant = getattr(controller, "constant_current_a", None)
    if engine in ("auto", "constant") and constant is not None and _constant_level_ok(
            cfg, float(constant), p) and (engine == "constant" or p.level_at(
                min(max(float(constant), 0.0), p.max_current_a),
                cfg.mre_freq_hz).modal().usable):
        controller.reset()
        return simulate_constant_current(excitation, float(constant), cfg, plant=p,
                                         controller_name=controller.name)
    if engine == "constant":
        msg = ("engine='constant' needs a controller with constant_current_a, a fixed MRE "
               "frequency and an applied current that never changes")
        raise ParameterError(msg)
    if engine in ("auto", "switching") and _switching_ok(controller, cfg, p):
        lvs = [p.level_at(min(max(float(i), 0.0), p.max_current_a), cfg.mre_freq_hz)
               for i in (*controller.switching_levels_a, cfg.initial_current_a)]  # type: ignore[attr-defined]
        if engine == "switching" or all(lv.spectral_radius < 1.0 and lv.modal().usable
                                        for lv in lvs):
            return _run_switching(p, excitation, controller, cfg)
    if engine == "switching":
        msg = ("engine='switching' needs a SwitchingController, an ideal coil and a fixed MRE "
               "frequency")
        raise ParameterError(msg)
    if engine in ("auto", "lean") and _lean_ok(cfg):
        return _run_lean(p, excitation, controller, cfg, progress)
    if engine == "lean":
        msg = "engine='lean' needs an ideal coil (coil=None) and mre_frequency='fixed'"
        raise ParameterError(msg)
    return _run_step(p, excitation, controller, cfg, progress)


# ===================================================================== batch
def simulate_batch(excitation: FloorExcitation,
                   controls: ArrayLike | BatchController | Sequence[Controller],
                   config: SimulationConfig | None = None, *,
                   plant: DiscretePlant | None = None,
                   n_plants: int | None = None) -> BatchResult:
    """``P`` plants on the same floor, each with its own current, stepped together.

    Parameters
    ----------
    excitation : FloorExcitation
        Floor motion shared by all plants.
    controls : array_like (P, n) or BatchController or sequence of Controller
        Open-loop commands per plant and sample [A] (``controls[p, k]`` is what a
        controller would return at sample ``k``), or a vectorised controller (then give
        ``n_plants``), or one scalar controller per plant.
    config : SimulationConfig, optional
        Must use a fixed MRE frequency (the batch path tabulates every current level
        at that frequency).
    plant : DiscretePlant, optional
        Default: the thesis seat.
    n_plants : int, optional
        Number of plants for a :class:`BatchController`.

    Notes
    -----
    The same recursion as :class:`~mreseat_plant.simulation.stepper.PlantStepper`, with the
    level matrices of all current levels tabulated (:meth:`DiscretePlant.level_table`) and
    gathered per plant each step.
    """
    cfg = config or SimulationConfig()
    if cfg.mre_frequency != "fixed":
        msg = "simulate_batch needs mre_frequency='fixed'; use simulate() per plant for 'online'"
        raise ParameterError(msg)
    p = _plant_for(plant, cfg, excitation)
    _check_excitation(excitation, p)
    n = excitation.n_samples
    open_loop: NDArray[np.float64] | None = None
    batch_ctrl: BatchController | None = None
    scalar_ctrls: list[Controller] | None = None
    if isinstance(controls, BatchController):
        if n_plants is None or int(n_plants) < 1:
            msg = f"n_plants={n_plants!r} is out of range; expected an integer >= 1"
            raise ParameterError(msg)
        n_p = int(n_plants)
        batch_ctrl = controls
    elif isinstance(controls, Sequence) and controls and all(
            isinstance(c, Controller) for c in controls):
        scalar_ctrls = list(controls)  # type: ignore[arg-type]
        n_p = len(scalar_ctrls)
    else:
        open_loop = np.asarray(controls, dtype=float)
        if open_loop.ndim != 2 or open_loop.shape[1] != n:
            msg = (f"controls has shape {open_loop.shape}; expected (P, {n}) commands in A, a "
                   "BatchController or a sequence of Controllers")
            raise ParameterError(msg)
        if not np.all(np.isfinite(open_loop)):
            msg = "controls contains a non-finite command; expected values in A"
            raise ParameterError(msg)
        n_p = open_loop.shape[0]
    table, _, _ = p.level_table(cfg.mre_freq_hz)
    res = p.current_resolution_a
    n2 = p.n_state
    u = excitation.inputs()
    a0 = excitation.accel_m_per_s2
    t = excitation.time_s
    z0 = _initial_state(cfg, excitation, p.n_dof)
    driver = make_coil_driver(cfg.coil, p.max_current_a)
    init = min(max(cfg.initial_current_a, 0.0), p.max_current_a)
    coil_now = np.full(n_p, init)
    delay = [np.full(n_p, init) for _ in range(cfg.control_delay_steps)]
    states = np.empty((n_p, n, n2))
    command = np.empty((n_p, n))
    coil = np.empty((n_p, n))
    applied = np.empty((n_p, n))
    w = np.zeros((n_p, n2 + 4))
    w[:, :n2] = z0
    w[:, n2:n2 + 2] = u[0]
    states[:, 0] = z0
    coil[:, 0] = init
    applied[:, 0] = p.level_at(init, cfg.mre_freq_hz).current_a
    meas_vals = np.tile(p.measured_from_state @ z0 + p.measured_from_input @ u[0], (n_p, 1))
    if batch_ctrl is not None:
        batch_ctrl.reset()
    for c in scalar_ctrls or ():
        c.reset()
    dt = p.dt_s
    nd, s, j = p.n_dof, p.seat_index, p.connector_index
    for k in range(n):
        zk = w[:, :n2]
        if open_loop is not None:
            cmd = open_loop[:, k]
        else:
            bm = BatchMeasurement(
                time_s=np.full(n_p, t[k]), head_accel_m_per_s2=meas_vals[:, 0].copy(),
                seat_accel_m_per_s2=meas_vals[:, 1].copy(), floor_accel_m_per_s2=np.full(
                    n_p, a0[k]), seat_velocity_m_per_s=zk[:, nd + s].copy(),
                floor_velocity_m_per_s=np.full(n_p, u[k, 1]),
                relative_velocity_m_per_s=zk[:, nd + s] - u[k, 1],
                mre_deflection_m=zk[:, j] - u[k, 0], coil_current_a=coil_now.copy())
            if batch_ctrl is not None:
                cmd = np.asarray(batch_ctrl.step(bm, dt), dtype=float).reshape(n_p)
            else:
                cmd = np.array([float(c.step(bm.item(i), dt))
                                for i, c in enumerate(scalar_ctrls or ())])
        command[:, k] = cmd
        if k == n - 1:
            break
        if delay:
            delay.append(cmd)
            cmd = delay.pop(0)
        coil_now, mean = driver.advance_batch(cmd, coil_now, dt)
        idx = np.rint(mean / res).astype(np.intp)
        w[:, n2 + 2:] = u[k + 1]
        out = np.einsum("pij,pj->pi", table[idx], w)
        w[:, :n2] = out[:, :n2]
        w[:, n2:n2 + 2] = u[k + 1]
        meas_vals = out[:, n2:]
        states[:, k + 1] = out[:, :n2]
        coil[:, k + 1] = coil_now
        applied[:, k + 1] = idx * res
    if not np.all(np.isfinite(states)):
        msg = f"a plant state became non-finite (discretisation {p.discretisation!r})"
        raise SimulationError(msg)
    _, k_tab, c_tab = p.level_table(cfg.mre_freq_hz)
    idx_all = np.rint(applied / res).astype(np.intp)
    acc = p.accelerations(states, np.broadcast_to(u, (n_p, n, 2)), k_tab[idx_all],
                          c_tab[idx_all])
    deflection = states[..., j] - u[:, 0]
    return BatchResult(excitation=excitation.name, dt_s=dt, dof_names=p.dof_names, time_s=t,
                       states=states, accel_m_per_s2=acc, mre_deflection_m=deflection,
                       command_current_a=command, coil_current_a=coil,
                       mre_strain=np.abs(deflection) / p.thickness_m)
