"""The constant engine: a run whose applied current never changes (the passive seat).

The plant is then one LTI recursion over the whole horizon, solved in modal coordinates by
:func:`~mreseat_plant.simulation.modal.constant_current_states` (one first-order
``scipy.signal.lfilter`` per mode, no Python loop over samples). Equal to the stepper to
rounding (``tests/test_simulation_plant.py``, ``tests/test_simulation_engines.py``).
"""

from __future__ import annotations

import numpy as np

from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.checks import plant_for_run
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.modal import constant_current_states
from mreseat_plant.simulation.plant import DiscretePlant
from mreseat_plant.simulation.results import SimulationResult, build_result
from mreseat_plant.simulation.stepper import initial_state_vector

__all__ = ["constant_applies", "simulate_constant_current"]


def constant_applies(config: SimulationConfig, current_a: float, plant: DiscretePlant) -> bool:
    """True when a constant command ``current_a`` [A] gives one level for the whole run.

    That needs a fixed MRE frequency, and either an ideal coil without delay or an
    initial current equal to the (clamped) command.
    """
    clamped = min(max(current_a, 0.0), plant.max_current_a)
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

    Parameters
    ----------
    excitation : FloorExcitation
        Floor motion; its sample interval is the plant step.
    current_a : float
        The command [A], clamped to ``0..max_current_a``.
    config : SimulationConfig, optional
        Default: FOH, no delay, ideal coil, fixed 10 Hz MRE frequency.
    plant : DiscretePlant, optional
        Default: the thesis seat of the packaged isolator file.
    controller_name : str, optional
        Recorded in the result (default ``"passive-<current>A"``).

    Returns
    -------
    SimulationResult
        With ``engine="constant"``.

    Raises
    ------
    ParameterError
        A non-finite current, or a configuration in which the applied current changes.
    SimulationError
        ``phi`` of the level is (nearly) defective, or the run diverged.
    """
    cfg = config or SimulationConfig()
    p = plant_for_run(plant, cfg, excitation)
    current = float(current_a)
    if not np.isfinite(current):
        msg = f"current_a={current_a!r} is not finite; expected 0..{p.max_current_a} A"
        raise ParameterError(msg)
    if not constant_applies(cfg, current, p):
        msg = ("the constant-current path needs mre_frequency='fixed' and an applied current "
               "that never changes (ideal coil without delay, or initial_current_a equal to "
               "current_a); use simulate(..., engine='step')")
        raise ParameterError(msg)
    clamped = min(max(current, 0.0), p.max_current_a)
    level = p.level_at(clamped, cfg.mre_freq_hz)
    z0 = initial_state_vector(cfg.initial_state, float(excitation.displacement_m[0]),
                              float(excitation.velocity_m_per_s[0]), p.n_dof)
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
    return build_result(
        p, excitation, cfg, engine="constant",
        controller_name=controller_name or f"passive-{clamped:g}A", states=states,
        command_current_a=np.full(n, current), coil_current_a=coil, stiffness_n_per_m=k_lv,
        damping_n_s_per_m=c_lv, mre_freq_hz=np.full(n, level.freq_hz),
    )
