"""Results of an offline run: :class:`SimulationResult` (one plant, CSV export) and
:class:`BatchResult` (many plants), and :func:`build_result`, which every engine of
:func:`~mreseat_plant.simulation.run.simulate` ends with."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.checks import MRE_STRAIN_LIMIT, check_states
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["BatchResult", "SimulationResult", "build_result"]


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
    """The engine that ran (an entry of :data:`~mreseat_plant.simulation.run.ENGINES`, never
    ``"auto"``)."""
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


def build_result(plant: DiscretePlant, excitation: FloorExcitation, config: SimulationConfig,
                 *, engine: str, controller_name: str, states: NDArray[np.float64],
                 command_current_a: NDArray[np.float64], coil_current_a: NDArray[np.float64],
                 stiffness_n_per_m: NDArray[np.float64], damping_n_s_per_m: NDArray[np.float64],
                 mre_freq_hz: NDArray[np.float64]) -> SimulationResult:
    """Check an engine's states (:func:`check_states`) and derive the rest of its result.

    Parameters
    ----------
    plant, excitation, config
        What the run used.
    engine : str
        Name of the engine that ran (recorded in the result).
    controller_name : str
        Recorded in the result.
    states : ndarray, shape (n, 12)
        ``z = [x, x']`` per sample [m, m/s].
    command_current_a, coil_current_a : ndarray, shape (n,)
        Command computed at each sample and coil current at each sample [A].
    stiffness_n_per_m, damping_n_s_per_m, mre_freq_hz : ndarray, shape (n,)
        MRE stiffness [N/m], damping [N s/m] and evaluation frequency [Hz] of the level of
        the step that ended at each sample (sample 0: the initial level); the
        accelerations and the MRE force (Eq. 5-19) are evaluated with them.
    """
    check_states(states, plant, excitation.time_s)
    u = excitation.inputs()
    n = plant.n_dof
    acc = plant.accelerations(states, u, stiffness_n_per_m, damping_n_s_per_m)
    deflection = states[:, plant.connector_index] - excitation.displacement_m
    return SimulationResult(
        excitation=excitation.name, controller=controller_name, dt_s=plant.dt_s,
        dof_names=plant.dof_names, time_s=excitation.time_s,
        displacement_m=states[:, :n], velocity_m_per_s=states[:, n:], accel_m_per_s2=acc,
        floor_displacement_m=excitation.displacement_m,
        floor_velocity_m_per_s=excitation.velocity_m_per_s,
        floor_accel_m_per_s2=excitation.accel_m_per_s2,
        mre_deflection_m=deflection, mre_strain=np.abs(deflection) / plant.thickness_m,
        mre_force_n=plant.mre_force_n(states, u, stiffness_n_per_m, damping_n_s_per_m),
        command_current_a=command_current_a, coil_current_a=coil_current_a,
        mre_freq_hz=mre_freq_hz, engine=engine, config=config,
    )
