"""The switching engine: a stateless few-level rule (on-off skyhook) on an ideal coil.

An exact reformulation of the stepper for a
:class:`~mreseat_core.interfaces.SwitchingController` with an ideal coil and a fixed MRE
frequency. The constant-level trajectories ``zeta_i`` of every level are precomputed
(:func:`~mreseat_plant.simulation.modal.constant_current_states`), and from any state the
next ``L`` samples at level ``i`` follow from ``z[k+j] = zeta_i[k+j] + phi_i^j (z[k] -
zeta_i[k])``; the rule is evaluated on all of them at once and the loop only stops where
the applied level changes (any control delay included). Agrees with the stepper to rounding
(tests: the same current sequence, states to 1e-9 relative); a decision could only differ
at an exact tie ``x_s'(x_s' - x_0') = 0`` perturbed by rounding.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import SimulationError
from mreseat_core.interfaces import BatchMeasurement, Controller, SwitchingController
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.modal import constant_current_states
from mreseat_plant.simulation.plant import DiscretePlant, LevelMatrices
from mreseat_plant.simulation.results import SimulationResult, build_result
from mreseat_plant.simulation.stepper import initial_state_vector

__all__ = ["SwitchingRule", "run_switching", "switching_applies", "switching_levels"]


class SwitchingRule(Controller, SwitchingController, Protocol):
    """What the switching engine runs: a controller that is also a switching rule."""


def _measurements(plant: DiscretePlant, states: NDArray[np.float64], u: NDArray[np.float64],
                  a0: NDArray[np.float64], t: NDArray[np.float64],
                  coil_a: float | NDArray[np.float64]) -> BatchMeasurement:
    """The rule's view of ``states`` with floor inputs ``u``, floor accelerations ``a0``."""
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


def switching_applies(config: SimulationConfig) -> bool:
    """True when a :class:`SwitchingController` may run on the switching engine: an ideal
    coil and a fixed MRE frequency (the caller checks the controller's type)."""
    return config.coil is None and config.mre_frequency == "fixed"


def switching_levels(controller: SwitchingController, config: SimulationConfig,
                     plant: DiscretePlant) -> list[LevelMatrices]:
    """The plant levels of the rule's currents, then of the initial current (all clamped)."""
    currents = (*controller.switching_levels_a, config.initial_current_a)
    return [plant.level_at(min(max(float(i), 0.0), plant.max_current_a), config.mre_freq_hz)
            for i in currents]


def run_switching(plant: DiscretePlant, excitation: FloorExcitation, controller: SwitchingRule,
                  config: SimulationConfig, *, min_horizon: int = 128,
                  max_horizon: int = 512, growth: float = 2.0) -> SimulationResult:
    """Run a switching rule event by event (see the module docstring).

    Parameters
    ----------
    plant, excitation, config
        Checked by the caller; ``config`` must satisfy :func:`switching_applies`.
    controller : SwitchingRule
        Reset here; only its ``select_level`` is called.
    min_horizon, max_horizon : int
        Bounds of the number of speculated samples per block [samples].
    growth : float
        Next block length = ``growth`` times the samples accepted in the last one.

    Returns
    -------
    SimulationResult
        With ``engine="switching"``.

    Raises
    ------
    SimulationError
        A level whose discretisation is unstable (spectral radius >= 1).
    """
    levels_a = [min(max(float(i), 0.0), plant.max_current_a)
                for i in controller.switching_levels_a]
    init = min(max(config.initial_current_a, 0.0), plant.max_current_a)
    level_currents = [*levels_a, init]
    init_index = len(levels_a)
    lvs = switching_levels(controller, config, plant)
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
    z0 = initial_state_vector(config.initial_state, float(excitation.displacement_m[0]),
                              float(excitation.velocity_m_per_s[0]), plant.n_dof)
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
    decisions[0] = int(controller.select_level(_measurements(plant, z0[None], u[:1], a0[:1], t[:1],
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
        spec_dec = np.asarray(controller.select_level(BatchMeasurement(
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
    return build_result(
        plant, excitation, config, engine="switching", controller_name=controller.name,
        states=states, command_current_a=command, coil_current_a=coil,
        stiffness_n_per_m=np.array([lv.stiffness_n_per_m for lv in lvs])[applied_index],
        damping_n_s_per_m=np.array([lv.damping_n_s_per_m for lv in lvs])[applied_index],
        mre_freq_hz=np.array([lv.freq_hz for lv in lvs])[applied_index],
    )
