"""``simulate_cases``: the lean engine vectorised over cases, each with its own floor and plant.

:func:`~mreseat_plant.simulation.batch.simulate_batch` steps ``P`` plants on **one** floor
through a table of every current level (the PSO training, the offline bound). A study's cases
differ by their floor (seed, rotor speed) and their occupant (the plant matrices), so this is
the same recursion with per-case floors and per-case plants, written to be **bit-for-bit** the
lean engine (:mod:`~mreseat_plant.simulation.engine_lean`) of each case:

- the step product of every case is ``level.step @ [z[k], u[k], u[k+1]]`` through
  ``np.matmul`` on the stacked level matrices, which is one BLAS ``gemv`` per case, the same
  call as the lean engine's ``level.step.dot`` (``einsum``, which ``simulate_batch`` uses,
  sums in another order and differs by ~1e-15);
- the levels are the plant's own cached :meth:`DiscretePlant.level` matrices, looked up only
  for the current keys a run visits (a full level table of a new plant, 2001 levels, costs
  seconds; a switching law visits two);
- the applied current, its quantised key, the delay line and the measurement fields are
  computed with the lean engine's operations, and every case's result is derived by
  :func:`~mreseat_plant.simulation.results.build_result` from its own arrays.

Needs an ideal coil and a fixed MRE frequency (where the lean engine applies), equal record
lengths and a plant step equal to every floor's sample interval. Tested against the lean
engine to the last bit (``tests/test_sweep_batched.py``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.interfaces import BatchController, BatchMeasurement
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.checks import plant_for_run
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.engine_lean import lean_applies
from mreseat_plant.simulation.plant import DiscretePlant, LevelMatrices
from mreseat_plant.simulation.results import SimulationResult, build_result
from mreseat_plant.simulation.stepper import initial_state_vector

__all__ = ["plant_signature", "simulate_cases"]


def plant_signature(plant: DiscretePlant) -> tuple[object, ...]:
    """What plants stepped together must share (shapes, indices, quantisation, step)."""
    return (plant.n_state, plant.n_dof, plant.seat_index, plant.connector_index,
            plant.head_index, plant.current_resolution_a, plant.freq_resolution_hz,
            plant.max_current_a, plant.dt_s)


def _check(excitations: Sequence[FloorExcitation], plants: Sequence[DiscretePlant],
           config: SimulationConfig) -> list[DiscretePlant]:
    if not excitations or len(excitations) != len(plants):
        msg = (f"got {len(excitations)} excitations and {len(plants)} plants; expected one "
               "plant per excitation, at least one")
        raise ParameterError(msg)
    if not lean_applies(config):
        msg = ("simulate_cases needs an ideal coil (coil=None) and mre_frequency='fixed' "
               "(where the lean engine applies)")
        raise ParameterError(msg)
    checked = [plant_for_run(p, config, e) for p, e in zip(plants, excitations, strict=True)]
    n = excitations[0].n_samples
    sig = plant_signature(checked[0])
    for i, (p, e) in enumerate(zip(checked, excitations, strict=True)):
        if e.n_samples != n:
            msg = f"excitation {i} has {e.n_samples} samples; expected {n} like excitation 0"
            raise ParameterError(msg)
        if plant_signature(p) != sig:
            msg = (f"plant {i} differs from plant 0 in {plant_signature(p)!r}; expected "
                   f"{sig!r} (n_state, n_dof, indices, resolutions, max current, step)")
            raise ParameterError(msg)
    if n < 2:
        msg = f"excitations have {n} samples; expected at least 2"
        raise ParameterError(msg)
    return checked


class _Levels:
    """The step matrices of every plant for the current keys visited so far, stacked."""

    def __init__(self, plants: Sequence[DiscretePlant], freq_key: int, n_keys: int) -> None:
        self.plants = plants
        self.freq_key = freq_key
        self.slot_of_key = np.full(n_keys, -1, dtype=np.intp)
        self.per_key: dict[int, list[LevelMatrices]] = {}
        self.steps = np.empty((len(plants), 0, plants[0].n_state + 2, plants[0].n_state + 4))

    def slots(self, keys: NDArray[np.intp]) -> NDArray[np.intp]:
        slots = self.slot_of_key[keys]
        if slots.min() < 0:
            for key in np.unique(keys[slots < 0]).tolist():
                levels = [p.level((int(key), self.freq_key)) for p in self.plants]
                self.per_key[int(key)] = levels
                self.slot_of_key[key] = self.steps.shape[1]
                new = np.stack([lv.step for lv in levels])[:, None]
                self.steps = np.concatenate([self.steps, new], axis=1)
            slots = self.slot_of_key[keys]
        return slots


def simulate_cases(excitations: Sequence[FloorExcitation], plants: Sequence[DiscretePlant],
                   controller: BatchController, config: SimulationConfig, *,
                   controller_names: Sequence[str]) -> list[SimulationResult]:
    """Run case ``i`` (floor ``excitations[i]``, plant ``plants[i]``) for every ``i`` at once.

    Parameters
    ----------
    excitations : sequence of FloorExcitation
        One floor per case, all of one length.
    plants : sequence of DiscretePlant
        One plant per case (the same object may repeat), all of one
        :func:`plant_signature`.
    controller : BatchController
        Vectorised over the cases (entry ``i`` of its measurement is case ``i``); reset here.
    config : SimulationConfig
        Ideal coil, fixed MRE frequency (any control delay).
    controller_names : sequence of str
        Recorded in each result.

    Returns
    -------
    list of SimulationResult
        Case ``i``'s result, bit-for-bit that of ``simulate(..., engine="lean")`` with the
        scalar controller ``controller`` vectorises; so it records ``engine="lean"`` (a
        study's table is then the same whichever cases ran together).

    Raises
    ------
    ParameterError
        Mismatched inputs (see :func:`plant_signature`).
    SimulationError
        A non-finite command or state (in any case: the caller runs the cases one by one).
    """
    checked = _check(excitations, plants, config)
    n_p = len(checked)
    if len(controller_names) != n_p:
        msg = f"got {len(controller_names)} controller names; expected {n_p}"
        raise ParameterError(msg)
    p0 = checked[0]
    n = excitations[0].n_samples
    n2, nd = p0.n_state, p0.n_dof
    j, s = p0.connector_index, p0.seat_index
    res, imax, dt = p0.current_resolution_a, p0.max_current_a, p0.dt_s
    delay = config.control_delay_steps
    u = np.stack([e.inputs() for e in excitations])  # (P, n, 2)
    x0s, v0s = u[:, :, 0].T.copy(), u[:, :, 1].T.copy()  # (n, P): one row per sample
    a0s = np.stack([e.accel_m_per_s2 for e in excitations]).T.copy()
    ts = np.stack([e.time_s for e in excitations]).T.copy()
    # the stepper's reset: the ideal coil holds the clamped initial current
    init = min(max(config.initial_current_a, 0.0), imax)
    init_key, freq_key = p0.level_key(init, config.mre_freq_hz)
    levels = _Levels(checked, freq_key, round(imax / res) + 1)
    w = np.empty((n_p, n2 + 4))
    out = np.empty((n_p, n2 + 2))
    for i, (p, e) in enumerate(zip(checked, excitations, strict=True)):
        z0 = initial_state_vector(config.initial_state, float(e.displacement_m[0]),
                                  float(e.velocity_m_per_s[0]), nd)
        w[i, :n2] = z0
        w[i, n2:n2 + 2] = u[i, 0]
        out[i, :n2] = z0
        out[i, n2:] = p.measured_from_state @ w[i, :n2] + p.measured_from_input @ w[i, n2:n2 + 2]
    states = np.empty((n_p, n, n2))
    states[:, 0] = out[:, :n2]
    keys = np.empty((n, n_p), dtype=np.intp)
    keys[0] = init_key
    levels.slots(keys[0])
    commands = np.empty((n, n_p))  # a command of another shape than (P,) fails here
    coil_now = np.full(n_p, init)
    rows = np.arange(n_p)
    slot_of_key = levels.slot_of_key
    smallest = np.minimum.reduce  # the ufunc itself: ndarray.min's wrappers cost more than it
    no_delay = np.full(n_p, init)
    controller.reset()
    step = controller.step
    for k in range(n):
        vs = out[:, nd + s]
        v0 = v0s[k]
        cmd = step(BatchMeasurement(ts[k], out[:, n2], out[:, n2 + 1], a0s[k], vs, v0, vs - v0,
                                    out[:, j] - x0s[k], coil_now), dt)
        commands[k] = cmd
        if k == n - 1:
            break
        applied = (commands[k - delay] if k >= delay else no_delay) if delay else cmd
        # np.clip keeps -0.0 and NaN like the lean engine's
        # 0.0 if applied < 0.0 else (imax if applied > imax else applied)
        coil_now = np.clip(applied, 0.0, imax)
        key = np.rint(coil_now / res).astype(np.intp)
        keys[k + 1] = key
        try:
            slots = slot_of_key[key]
        except IndexError:  # a NaN command's key (the lean engine raises on it too)
            msg = f"a coil current command at sample {k} is not finite; expected values in A"
            raise SimulationError(msg) from None
        if smallest(slots) < 0:
            slots = levels.slots(key)  # new levels (reallocates levels.steps)
        w[:, n2 + 2] = x0s[k + 1]
        w[:, n2 + 3] = v0s[k + 1]
        out = np.matmul(levels.steps[rows, slots], w[:, :, None])[:, :, 0]
        w[:, :n2] = out[:, :n2]
        w[:, n2:n2 + 2] = w[:, n2 + 2:]
        states[:, k + 1] = out[:, :n2]
    if not np.all(np.isfinite(commands[:-1])):
        msg = "a coil current command is not finite; expected values in A"
        raise SimulationError(msg)
    return [_result(checked[i], excitations[i], config, controller_names[i], states[i],
                    commands[:, i].copy(), keys[:, i], levels, i, init)
            for i in range(n_p)]


def _result(plant: DiscretePlant, excitation: FloorExcitation, config: SimulationConfig,
            name: str, states: NDArray[np.float64], command: NDArray[np.float64],
            keys: NDArray[np.intp], levels: _Levels, index: int,
            init: float) -> SimulationResult:
    """One case's result, with the lean engine's bookkeeping."""
    n = command.size
    delay = config.control_delay_steps
    imax = plant.max_current_a
    applied_cmd = np.empty(n)
    applied_cmd[0] = init
    head = min(delay, n - 1)
    applied_cmd[1:1 + head] = init
    applied_cmd[1 + head:] = command[:n - 1 - head]
    coil = np.clip(applied_cmd, 0.0, imax)
    coil[0] = init
    unique = np.unique(keys)
    where = np.searchsorted(unique, keys)
    lvs = [levels.per_key[int(key)][index] for key in unique]
    return build_result(
        plant, excitation, config, engine="lean", controller_name=name,
        states=states, command_current_a=command, coil_current_a=coil,
        stiffness_n_per_m=np.array([lv.stiffness_n_per_m for lv in lvs])[where],
        damping_n_s_per_m=np.array([lv.damping_n_s_per_m for lv in lvs])[where],
        mre_freq_hz=np.array([lv.freq_hz for lv in lvs])[where],
    )
