"""One record as the limit solver sees it: the plant table, the coil, the floor, the delay.

The decision variables are the *applied* currents ``a[k]`` of the ``N = n - 1`` steps of an
``n``-sample record (what the coil receives over step ``k``). With a control delay of ``d``
steps the command of sample ``j`` is applied over step ``j + d``, so the first ``d`` steps
apply the initial current (fixed) and the replayed command trajectory is
``command[j] = a[j + d]``; the last ``d + 1`` commands of a record never act (they are set
to 0 A).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mreseat_control.optimal.coil_map import CoilMap, coil_map_for
from mreseat_control.optimal.forward import Segment
from mreseat_control.optimal.tables import LevelTable, level_table
from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.checks import plant_for_run
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant
from mreseat_plant.simulation.stepper import initial_state_vector

__all__ = ["RecordProblem", "applied_from_commands", "commands_from_applied"]


@dataclass(frozen=True, slots=True)
class RecordProblem:
    """The fixed data of one limit computation (see the module docstring)."""

    plant: DiscretePlant
    config: SimulationConfig
    table: LevelTable
    coil: CoilMap
    inputs: NDArray[np.float64]
    """``[u[k], u[k+1]]`` per step, shape (N, 4)."""
    z0: NDArray[np.float64]
    head0_m_s2: float
    """Head acceleration at sample 0 (independent of the current)."""
    delay_steps: int
    initial_current_a: float
    max_current_a: float

    @classmethod
    def build(cls, excitation: FloorExcitation, config: SimulationConfig | None,
              plant: DiscretePlant | None, max_current_a: float) -> RecordProblem:
        """Check the inputs and tabulate the plant.

        Raises
        ------
        ParameterError
            An online MRE frequency (the level depends on the state then), a box above the
            isolator's current, a delay as long as the record, or a nonlinear coil.
        """
        cfg = config or SimulationConfig()
        if cfg.mre_frequency != "fixed":
            msg = (f"mre_frequency={cfg.mre_frequency!r} is not supported by the limit solver; "
                   "expected 'fixed' (the level table is tabulated at one frequency)")
            raise ParameterError(msg)
        p = plant_for_run(plant, cfg, excitation)
        if not (0.0 < max_current_a <= p.max_current_a):
            msg = (f"max_current_a={max_current_a!r} is out of range; expected 0 < value <= "
                   f"{p.max_current_a} A (the isolator's)")
            raise ParameterError(msg)
        n_steps = excitation.n_samples - 1
        if cfg.control_delay_steps >= n_steps:
            msg = (f"control_delay_steps={cfg.control_delay_steps} is out of range; expected "
                   f"fewer than the record's {n_steps} steps")
            raise ParameterError(msg)
        u = excitation.inputs()
        z0 = initial_state_vector(cfg.initial_state, float(u[0, 0]), float(u[0, 1]), p.n_dof)
        head0 = float(p.measured_from_state[0] @ z0 + p.measured_from_input[0] @ u[0])
        init = min(max(cfg.initial_current_a, 0.0), p.max_current_a)
        return cls(plant=p, config=cfg, table=level_table(p, cfg.mre_freq_hz),
                   coil=coil_map_for(cfg.coil, float(max_current_a), p.dt_s),
                   inputs=np.hstack([u[:-1], u[1:]]), z0=z0, head0_m_s2=head0,
                   delay_steps=cfg.control_delay_steps, initial_current_a=init,
                   max_current_a=float(max_current_a))

    @property
    def n_steps(self) -> int:
        """``N``, the number of steps (samples - 1)."""
        return int(self.inputs.shape[0])

    def segment(self, start: int, stop: int, z_start: NDArray[np.float64],
                coil_start_a: float) -> Segment:
        """Steps ``start..stop-1`` from state ``z_start`` and coil current ``coil_start_a``."""
        return Segment(table=self.table, inputs=self.inputs[start:stop], z0=z_start,
                       coil=self.coil, coil_start_a=coil_start_a)


def applied_from_commands(problem: RecordProblem, commands_a: NDArray[np.float64]
                          ) -> NDArray[np.float64]:
    """Applied currents (N,) of a per-sample command trajectory (n,), clipped to the box."""
    c = np.asarray(commands_a, dtype=float).ravel()
    n_steps, d = problem.n_steps, problem.delay_steps
    if c.size < n_steps - d:
        msg = f"commands_a has {c.size} samples; expected at least {n_steps - d}"
        raise ParameterError(msg)
    out = np.empty(n_steps)
    out[:d] = problem.initial_current_a
    out[d:] = c[:n_steps - d]
    return np.clip(out, 0.0, problem.max_current_a)


def commands_from_applied(problem: RecordProblem, applied_a: NDArray[np.float64]
                          ) -> NDArray[np.float64]:
    """The per-sample command trajectory (n,) that applies ``applied_a`` (N,)."""
    n_steps, d = problem.n_steps, problem.delay_steps
    out = np.zeros(n_steps + 1)
    out[:n_steps - d] = applied_a[d:]
    return out
