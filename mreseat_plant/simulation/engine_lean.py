"""The lean engine: the step engine's loop cut down for an ideal coil and a fixed MRE frequency.

An exact reformulation of :meth:`~mreseat_plant.simulation.stepper.PlantStepper.advance`
for that case (any control delay): the same level matrices and the same
``step @ [z[k], u[k], u[k+1]]`` product per sample, with less around it. The product
writes ``[z[k+1], a_head, a_seat]`` straight into the next row of a run-long work array
(whose ``u[k+1]`` entries are then restored), the level is looked up in a per-run dict by
its integer current key, and a controller with ``offline_step``
(:class:`mreseat_core.interfaces.OfflineStepController`) is called with plain floats
instead of a :class:`~mreseat_core.interfaces.Measurement`. Bit-for-bit equal to the
stepper (``tests/test_fast_closed_loop.py``, ``tests/test_simulation_engines.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import SimulationError
from mreseat_core.interfaces import Controller, StepValues, measurement_factory
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant, LevelMatrices
from mreseat_plant.simulation.progress import CHUNK_STEPS, progress_bar
from mreseat_plant.simulation.results import SimulationResult, build_result
from mreseat_plant.simulation.stepper import PlantStepper

__all__ = ["lean_applies", "run_lean"]

_Product = Callable[[NDArray[np.float64], NDArray[np.float64]], object]
"""``level.step.dot(w_in, out)``: the step product written into ``out``."""


def lean_applies(config: SimulationConfig) -> bool:
    """True when the lean engine reproduces the stepper: ideal coil, fixed MRE frequency."""
    return config.coil is None and config.mre_frequency == "fixed"


def run_lean(plant: DiscretePlant, excitation: FloorExcitation, controller: Controller,
             config: SimulationConfig, *, progress: bool = False) -> SimulationResult:
    """Run ``controller`` on the lean loop (see the module docstring).

    Parameters
    ----------
    plant, excitation, config
        Checked by the caller; ``config`` must satisfy :func:`lean_applies`.
    controller : mreseat_core.interfaces.Controller
        Reset here; its ``offline_step`` hook is used when it has one.
    progress : bool
        Show a tqdm bar on stderr.

    Returns
    -------
    SimulationResult
        With ``engine="lean"``.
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
    # The OfflineStepController hook, looked up directly (an isinstance test of a runtime
    # protocol costs more than the lookup)
    hook = getattr(controller, "offline_step", None)
    fast: StepValues | None = hook(excitation.accel_m_per_s2, dt) if callable(hook) else None
    make_measurement = measurement_factory()
    control = controller.step
    bar = progress_bar(n, enabled=progress)
    if bar is not None:
        bar.update(1)  # sample 0
    # Sample 0 through the stepper: the initial state, outputs, level and coil current.
    out = stepper.advance(x0s[0], v0s[0], 0.0)
    initial_key = stepper.level_key
    fkey = initial_key[1]
    levels: dict[int, LevelMatrices] = {initial_key[0]: stepper.level}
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
    init_coil = stepper.coil_current_a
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
    dot: _Product = stepper.level.step.dot
    dots: dict[int, _Product] = {last_key: dot}
    rows_in = iter(work)
    rows_out = iter(work[1:, :n2 + 2])
    for start in range(1, n, CHUNK_STEPS):
        stop = min(start + CHUNK_STEPS, n)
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
                known = dots.get(key)
                if known is None:
                    level = plant.level((key, fkey))
                    levels[key] = level
                    known = dots[key] = level.step.dot
                dot = known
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
    where = np.searchsorted(unique, key_ids)
    return build_result(
        plant, excitation, config, engine="lean", controller_name=controller.name,
        states=work[:, :n2].copy(), command_current_a=command, coil_current_a=coil,
        stiffness_n_per_m=np.array([levels[int(i)].stiffness_n_per_m for i in unique])[where],
        damping_n_s_per_m=np.array([levels[int(i)].damping_n_s_per_m for i in unique])[where],
        mre_freq_hz=np.array([levels[int(i)].freq_hz for i in unique])[where],
    )
