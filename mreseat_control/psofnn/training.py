"""PSO-FLC training of the FNN's membership half ranges (thesis section 5.5, Figure 5.5).

Each particle is a pair ``(alpha, beta)`` of membership half ranges; its fitness is the rms
head acceleration over the first ``window_s = 0.1`` s of a closed-loop run of the seat with
the fuzzy controller of that particle (no learning), sampled at 1 kHz (section 5.4). The
swarm of 50 particles is simulated at once by the batch path of the simulation
(:func:`~mreseat_plant.simulation.batch.simulate_batch`), every particle's FLC evaluated by
one vectorised call (:func:`mreseat_control.fnn.batch.normalised_command`).

References
----------
.. [1] Thesis ch. 5, sections 5.4-5.5, Eqs 5-32..5-34, Figure 5.5.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_control.fnn.batch import normalised_command
from mreseat_control.fnn.learning import THESIS_LEARNING_RATE
from mreseat_control.fnn.parameters import FnnParameters
from mreseat_control.pso import PsoOptions
from mreseat_control.pso import minimize as pso_minimize
from mreseat_control.psofnn.parameters import JsonValue, PsoFnnParameters
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import BatchMeasurement
from mreseat_core.validation import require_positive

if TYPE_CHECKING:
    from mreseat_plant.excitation.profiles import FloorExcitation
    from mreseat_plant.simulation.config import SimulationConfig

__all__ = ["FlcBatchController", "TrainingOptions", "flc_fitness", "train_psofnn"]


@dataclass(frozen=True, slots=True)
class TrainingOptions:
    """Settings of :func:`train_psofnn` (thesis section 5.5, Figure 5.5)."""

    excitation: str = "bell412-noise"
    """Training excitation (a name of :func:`mreseat_plant.excitation.profiles.make_excitation`)."""
    seed: int = 0
    """Seed of the swarm's generator and of the excitation noise."""
    window_s: float = 0.1
    """Fitness window from t = 0 [s] (thesis section 5.4: the first 0.1 s)."""
    fs_hz: float = 1000.0
    """Sample rate [Hz] (thesis section 5.4: 1000 Hz)."""
    alpha_bounds_m_per_s2: tuple[float, float] = (0.05, 10.0)
    """Search range of alpha [m/s^2] ("a reasonable range", not stated; contains 3.1810)."""
    beta_bounds_m_per_s: tuple[float, float] = (0.005, 0.5)
    """Search range of beta [m/s] (not stated; contains 0.1459)."""
    record_duration_s: float = 10.0
    """Length of the record whose first ``window_s`` is the training set [s] (the
    evaluation length of ``mreseat compare-thesis``, so the noise realisation is shared)."""
    pso: PsoOptions = field(default_factory=PsoOptions)

    def __post_init__(self) -> None:
        require_positive("record_duration_s", self.record_duration_s, "s")
        if int(self.seed) != self.seed or self.seed < 0:
            msg = f"seed={self.seed!r} is out of range; expected an integer >= 0"
            raise ParameterError(msg)
        require_positive("window_s", self.window_s, "s")
        require_positive("fs_hz", self.fs_hz, "Hz")
        for name, (lo, hi), unit in (("alpha_bounds_m_per_s2", self.alpha_bounds_m_per_s2,
                                      "m/s^2"),
                                     ("beta_bounds_m_per_s", self.beta_bounds_m_per_s, "m/s")):
            if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
                msg = (f"{name}=({lo!r}, {hi!r}) is out of range; expected 0 < low < high "
                       f"{unit}")
                raise ParameterError(msg)


class FlcBatchController:
    """The fuzzy controller (no learning) of every PSO particle, stepped together.

    A :class:`~mreseat_core.interfaces.BatchController` for
    :func:`~mreseat_plant.simulation.batch.simulate_batch`: plant ``p`` uses ``alpha[p]``,
    ``beta[p]`` and unit layer-5 weights.
    """

    name = "psofnn-flc-batch"

    def __init__(self, alpha_m_per_s2: ArrayLike, beta_m_per_s: ArrayLike) -> None:
        self.alpha = np.asarray(alpha_m_per_s2, dtype=float)
        self.beta = np.asarray(beta_m_per_s, dtype=float)
        self._inv_alpha = 1.0 / self.alpha
        self._inv_beta = 1.0 / self.beta

    def reset(self) -> None:
        """Stateless."""

    def step(self, measurement: BatchMeasurement, dt_s: float) -> NDArray[np.float64]:
        """Clamped FLC commands [A], one per plant."""
        x1 = np.asarray(measurement.head_accel_m_per_s2, dtype=float)
        x2 = np.asarray(measurement.relative_velocity_m_per_s, dtype=float)
        return normalised_command(x1 * self._inv_alpha, x2 * self._inv_beta)


def flc_fitness(positions: ArrayLike, excitation: FloorExcitation,
                config: SimulationConfig | None = None) -> NDArray[np.float64]:
    """Thesis fitness of each particle: rms head acceleration [m/s^2] over ``excitation``.

    ``positions`` has shape (N, 2) = ``[alpha, beta]``; all N closed loops run in one
    :func:`~mreseat_plant.simulation.batch.simulate_batch` call.
    """
    from mreseat_plant.simulation.batch import simulate_batch

    pos = np.asarray(positions, dtype=float)
    ctrl = FlcBatchController(pos[:, 0], pos[:, 1])
    result = simulate_batch(excitation, ctrl, config, n_plants=pos.shape[0])
    head = result.head_accel_m_per_s2
    rms: NDArray[np.float64] = np.sqrt(np.mean(head * head, axis=1))
    return rms


def train_psofnn(options: TrainingOptions | None = None, *,
                 config: SimulationConfig | None = None,
                 progress: Callable[[int, float], None] | None = None) -> PsoFnnParameters:
    """PSO-FLC training of alpha and beta (thesis section 5.5, Steps 1-6 of Figure 5.5).

    Parameters
    ----------
    options
        Excitation, seed, window, bounds and swarm settings.
    config
        Simulation settings of the training runs (default: the simulation defaults).
    progress
        Called after each PSO iteration with ``(iteration, best_fitness)``.

    Returns
    -------
    PsoFnnParameters
        Trained ``alpha``, ``beta`` with unit layer-5 weights (Step 7, the online
        back-propagation, happens in :class:`~mreseat_control.psofnn.controller.
        PsoFnnController`), and the provenance.
    """
    from mreseat_plant.excitation.profiles import make_excitation

    opts = options or TrainingOptions()
    # The first window_s of the same record the controller is evaluated on (section 5.4).
    n_window = max(2, round(opts.window_s * opts.fs_hz))
    record = make_excitation(opts.excitation, max(opts.record_duration_s, opts.window_s),
                             opts.fs_hz, opts.seed)
    excitation = record.head(min(n_window, record.n_samples))
    rng = np.random.default_rng(opts.seed)
    lower = [opts.alpha_bounds_m_per_s2[0], opts.beta_bounds_m_per_s[0]]
    upper = [opts.alpha_bounds_m_per_s2[1], opts.beta_bounds_m_per_s[1]]
    result = pso_minimize(lambda x: flc_fitness(x, excitation, config), lower, upper, rng,
                          opts.pso, progress=progress)
    alpha, beta = (float(v) for v in result.best_position)
    training: dict[str, JsonValue] = {
        "method": "PSO-FLC, thesis section 5.5 (fitness = rms head acceleration)",
        "excitation": opts.excitation,
        "seed": int(opts.seed),
        "window_s": opts.window_s,
        "record_duration_s": opts.record_duration_s,
        "fs_hz": opts.fs_hz,
        "alpha_bounds_m_per_s2": list(opts.alpha_bounds_m_per_s2),
        "beta_bounds_m_per_s": list(opts.beta_bounds_m_per_s),
        "n_particles": int(opts.pso.n_particles),
        "n_iterations": int(opts.pso.n_iterations),
        "inertia_max": opts.pso.inertia_max,
        "inertia_min": opts.pso.inertia_min,
        "c1": opts.pso.c1,
        "c2": opts.pso.c2,
        "best_fitness_head_rms_m_s2": result.best_fitness,
        "fitness_history_m_s2": [float(v) for v in result.history],
    }
    return PsoFnnParameters(fnn=FnnParameters(alpha_m_per_s2=alpha, beta_m_per_s=beta),
                            learning_rate=THESIS_LEARNING_RATE, training=training)
