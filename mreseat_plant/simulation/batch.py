"""``simulate_batch``: ``P`` plants on the same floor, each with its own current, stepped together.

The recursion of :meth:`~mreseat_plant.simulation.stepper.PlantStepper.advance` for a fixed
MRE frequency, vectorised over the plants: the level matrices of every current level are
tabulated once (:meth:`DiscretePlant.level_table`) and gathered per plant each step. Used
by the PSO training (``mreseat_control.psofnn``) and the offline bound. Equal to single
runs (``tests/test_simulation_stepper.py``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.interfaces import BatchController, BatchMeasurement, Controller
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.checks import plant_for_run
from mreseat_plant.simulation.coil import make_coil_driver
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant
from mreseat_plant.simulation.results import BatchResult
from mreseat_plant.simulation.stepper import initial_state_vector

__all__ = ["simulate_batch"]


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
    p = plant_for_run(plant, cfg, excitation)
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
        scalar_ctrls = [c for c in controls if isinstance(c, Controller)]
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
    z0 = initial_state_vector(cfg.initial_state, float(excitation.displacement_m[0]),
                              float(excitation.velocity_m_per_s[0]), p.n_dof)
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
