"""The step engine: the :class:`~mreseat_plant.simulation.stepper.PlantStepper` recursion
with one controller call per sample (the reference every other engine is tested against).

Each sample is one :meth:`PlantStepper.advance` call, the recursion the ROS plant node runs
through :meth:`PlantStepper.step`, and one ``controller.step`` call with the
:class:`~mreseat_core.interfaces.Measurement` of the new sample, whose command drives the
next call. Valid for every configuration (coil model, control delay, online MRE
frequency).
"""

from __future__ import annotations

import numpy as np

from mreseat_core.interfaces import Controller, measurement_factory
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant, LevelMatrices
from mreseat_plant.simulation.progress import CHUNK_STEPS, progress_bar
from mreseat_plant.simulation.results import SimulationResult, build_result
from mreseat_plant.simulation.stepper import PlantStepper

__all__ = ["run_step"]


def run_step(plant: DiscretePlant, excitation: FloorExcitation, controller: Controller,
             config: SimulationConfig, *, progress: bool = False) -> SimulationResult:
    """Run ``controller`` on the plant, one :meth:`PlantStepper.advance` per sample.

    Parameters
    ----------
    plant, excitation, config
        Checked by the caller (:func:`~mreseat_plant.simulation.run.simulate`).
    controller : mreseat_core.interfaces.Controller
        Reset here, then called once per sample.
    progress : bool
        Show a tqdm bar on stderr.

    Returns
    -------
    SimulationResult
        With ``engine="step"``.
    """
    stepper = PlantStepper(plant, config)
    advance = stepper.advance
    n = excitation.n_samples
    n2, nd = plant.n_state, plant.n_dof
    j, s = plant.connector_index, plant.seat_index
    t = excitation.time_s.tolist()
    x0s = excitation.displacement_m.tolist()
    v0s = excitation.velocity_m_per_s.tolist()
    a0s = excitation.accel_m_per_s2.tolist()
    dt = plant.dt_s
    outputs = np.empty((n, n2 + 2))  # [z, a_head, a_seat] per sample
    commands: list[float] = []
    coils: list[float] = []
    levels: list[LevelMatrices] = []
    level_ids: list[int] = []
    controller.reset()
    make_measurement = measurement_factory()
    control = controller.step
    bar = progress_bar(n, enabled=progress)
    cmd = 0.0  # the first call returns the initial outputs; its command is not used
    level: LevelMatrices | None = None
    for start in range(0, n, CHUNK_STEPS):
        stop = min(start + CHUNK_STEPS, n)
        for k, tk, x0, v0, a0 in zip(range(start, stop), t[start:stop], x0s[start:stop],
                                     v0s[start:stop], a0s[start:stop], strict=True):
            out = advance(x0, v0, cmd)
            outputs[k] = out
            if stepper.level is not level:
                level = stepper.level
                levels.append(level)
            level_ids.append(len(levels) - 1)
            coil_now = stepper.coil_current_a
            coils.append(coil_now)
            vals = out.tolist()
            vs = vals[nd + s]
            cmd = float(control(make_measurement(tk, vals[n2], vals[n2 + 1], a0, vs, v0,
                                                 vs - v0, vals[j] - x0, coil_now), dt))
            commands.append(cmd)
        if bar is not None:
            bar.update(stop - start)
    if bar is not None:
        bar.close()
    ids = np.asarray(level_ids, dtype=np.intp)
    return build_result(
        plant, excitation, config, engine="step", controller_name=controller.name,
        states=np.ascontiguousarray(outputs[:, :n2]),
        command_current_a=np.asarray(commands, dtype=float),
        coil_current_a=np.asarray(coils, dtype=float),
        stiffness_n_per_m=np.array([lv.stiffness_n_per_m for lv in levels])[ids],
        damping_n_s_per_m=np.array([lv.damping_n_s_per_m for lv in levels])[ids],
        mre_freq_hz=np.array([lv.freq_hz for lv in levels])[ids],
    )
