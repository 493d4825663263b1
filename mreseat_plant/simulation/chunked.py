"""A long run in chunks at memory flat in its length: the stepper's recursion, chunk by chunk.

:func:`simulate_chunked` runs the recursion of the step engine
(:mod:`~mreseat_plant.simulation.engine_step`: :meth:`PlantStepper.advance` and one
``controller.step`` per sample) over a sequence of floor chunks, carrying the plant state,
the coil, the delay line and the controller from one chunk to the next, and hands each chunk's
head acceleration, MRE strain and coil current to ``on_chunk`` instead of keeping them. With
:class:`~mreseat_plant.simulation.stream_metrics.StreamingRunMetrics` the run's metrics are
those of ``compute_metrics(simulate(..., engine="step"))`` (tests: 1e-12 relative; the chunk
products differ from the record-long ones by rounding only) while memory holds one chunk.

The floor chunks come from :mod:`mreseat_plant.excitation.chunks` (the Bell-412 harmonics in
closed form, chunk by chunk, or slices of a record in memory).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Controller, measurement_factory
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.checks import check_states, plant_for_run
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant, LevelMatrices
from mreseat_plant.simulation.progress import progress_bar
from mreseat_plant.simulation.stepper import PlantStepper

__all__ = ["RunChunk", "simulate_chunked"]


@dataclass(frozen=True, slots=True)
class RunChunk:
    """The outputs of one chunk of a chunked run (arrays of the chunk's samples)."""

    start: int
    """Index of the chunk's first sample in the run."""
    time_s: NDArray[np.float64]
    head_accel_m_per_s2: NDArray[np.float64]
    mre_strain: NDArray[np.float64]
    coil_current_a: NDArray[np.float64]
    """Coil current at each sample [A] (sample 0 of the run: the initial current)."""
    command_current_a: NDArray[np.float64]


def simulate_chunked(chunks: Iterable[FloorExcitation], controller: Controller,
                     config: SimulationConfig | None = None, *,
                     plant: DiscretePlant | None = None,
                     on_chunk: Callable[[RunChunk], None],
                     total_samples: int | None = None, progress: bool = False) -> int:
    """Run ``controller`` over the floor ``chunks`` (consecutive pieces of one record).

    Parameters
    ----------
    chunks : iterable of FloorExcitation
        Consecutive chunks of one floor record at the plant step (each at least 2 samples;
        its ``time_s`` continues the previous chunk's).
    controller : Controller
        Reset once, before the first chunk.
    config, plant
        As for :func:`~mreseat_plant.simulation.run.simulate`.
    on_chunk : callable
        Called with each chunk's :class:`RunChunk` as soon as it is done.
    total_samples : int, optional
        For the progress bar.
    progress : bool
        tqdm bar on stderr.

    Returns
    -------
    int
        Samples run.
    """
    cfg = config or SimulationConfig()
    if not isinstance(controller, Controller):
        msg = f"controller={controller!r} does not implement mreseat_core.interfaces.Controller"
        raise ParameterError(msg)
    stepper: PlantStepper | None = None
    p: DiscretePlant | None = None
    make_measurement = measurement_factory()
    control = controller.step
    bar = progress_bar(total_samples or 0, enabled=progress)
    cmd = 0.0
    done = 0
    controller.reset()
    for chunk in chunks:
        if stepper is None or p is None:
            p = plant_for_run(plant, cfg, chunk)
            stepper = PlantStepper(p, cfg)
        elif abs(chunk.dt_s - p.dt_s) > 1e-9 * p.dt_s:
            msg = f"chunk sample interval {chunk.dt_s!r} s differs from the plant step {p.dt_s!r} s"
            raise ParameterError(msg)
        advance = stepper.advance
        n2, nd = p.n_state, p.n_dof
        j, s = p.connector_index, p.seat_index
        dt = p.dt_s
        n = chunk.n_samples
        outputs = np.empty((n, n2 + 2))
        commands = np.empty(n)
        coils = np.empty(n)
        stiffness = np.empty(n)
        damping = np.empty(n)
        level: LevelMatrices | None = None
        for k, tk, x0, v0, a0 in zip(range(n), chunk.time_s.tolist(),
                                     chunk.displacement_m.tolist(),
                                     chunk.velocity_m_per_s.tolist(),
                                     chunk.accel_m_per_s2.tolist(), strict=True):
            out = advance(x0, v0, cmd)
            outputs[k] = out
            if stepper.level is not level:
                level = stepper.level
            stiffness[k] = level.stiffness_n_per_m
            damping[k] = level.damping_n_s_per_m
            coil_now = stepper.coil_current_a
            coils[k] = coil_now
            vals = out.tolist()
            vs = vals[nd + s]
            cmd = float(control(make_measurement(tk, vals[n2], vals[n2 + 1], a0, vs, v0,
                                                 vs - v0, vals[j] - x0, coil_now), dt))
            commands[k] = cmd
        states = outputs[:, :n2]
        check_states(states, p, chunk.time_s)
        acc = p.accelerations(states, chunk.inputs(), stiffness, damping)
        deflection = states[:, j] - chunk.displacement_m
        on_chunk(RunChunk(start=done, time_s=chunk.time_s,
                          head_accel_m_per_s2=acc[:, p.head_index],
                          mre_strain=np.abs(deflection) / p.thickness_m,
                          coil_current_a=coils, command_current_a=commands))
        done += n
        if bar is not None:
            bar.update(n)
    if bar is not None:
        bar.close()
    if done == 0:
        msg = "simulate_chunked got no floor chunk; expected at least one"
        raise ParameterError(msg)
    return done
