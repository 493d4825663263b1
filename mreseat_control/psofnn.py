"""PSO-FNN controller of the MRE seat (thesis sections 5.4-5.5, Figure 5.2).

Two stages, as in the thesis:

1. **PSO-FLC training** (offline, :func:`train_psofnn`): each particle is a pair
   ``(alpha, beta)`` of membership half ranges; its fitness is the rms head acceleration
   over the first ``training_window_s = 0.1`` s of a closed-loop run of the seat with the
   fuzzy controller of that particle (no learning), sampled at 1 kHz (section 5.4). The
   swarm of 50 particles is simulated at once by the batch path of the simulation core.
2. **FNN with online back-propagation** (:class:`PsoFnnController`): the memberships are
   fixed at the trained ``alpha``, ``beta``; at every step the layer-5 weights are moved
   toward the *desired current* ``d`` (Eqs 5-28..5-31, ``eta = 0.1``), ``d`` being the
   best-current map (thesis Figure 4.14) evaluated at the dominant floor frequency, which
   is estimated causally from the floor acceleration
   (:class:`~mreseat_control.scheduled.DominantFrequencyEstimator`).

Trained parameters are stored as a versioned JSON document (:func:`save_parameters`,
:func:`load_parameters`); the packaged default ``mreseat_control/data/psofnn_default.json``
is produced by ``mreseat train psofnn``.

References
----------
.. [1] Thesis ch. 5, sections 5.4-5.5, Eqs 5-21..5-34, Figures 5.2-5.5.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mreseat_control.fnn import (
    N_SETS,
    OUTPUT_CENTRES_A,
    FnnParameters,
    MamdaniFnn,
    _grouping,
    fwhm_sigma,
    output_batch,
)
from mreseat_control.pso import PsoOptions
from mreseat_control.pso import minimize as pso_minimize
from mreseat_control.scheduled import (
    DominantFrequencyEstimator,
    EstimatorParameters,
    default_best_current_map,
)
from mreseat_core.errors import ConfigError, ParameterError
from mreseat_core.interfaces import Measurement, StepValues
from mreseat_core.validation import require_non_negative, require_positive

__all__ = [
    "PSOFNN_SCHEMA",
    "PSOFNN_SCHEMA_VERSION",
    "FlcBatchController",
    "PsoFnnController",
    "PsoFnnParameters",
    "TrainingOptions",
    "default_parameters_path",
    "flc_fitness",
    "load_parameters",
    "make_psofnn_controller",
    "save_parameters",
    "train_psofnn",
]

PSOFNN_SCHEMA = "mreseat-psofnn"
PSOFNN_SCHEMA_VERSION = 1

THESIS_ALPHA_M_PER_S2 = 3.1810
"""PSO result of the thesis for alpha (section 5.5.2)."""
THESIS_BETA_M_PER_S = 0.1459
"""PSO result of the thesis for beta (section 5.5.2)."""


@dataclass(frozen=True, slots=True)
class PsoFnnParameters:
    """Trained PSO-FNN parameters, plus how they were obtained.

    ``training`` records the provenance (excitation, seed, swarm settings, fitness); it is
    informative only and does not change the controller.
    """

    fnn: FnnParameters = field(default_factory=FnnParameters)
    learning_rate: float = 0.1
    """``eta`` of Eq. 5-31 (thesis: 0.1)."""
    training: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        require_non_negative("learning_rate", self.learning_rate)
        if not isinstance(self.fnn, FnnParameters):
            msg = f"fnn={self.fnn!r} is not an FnnParameters"
            raise ParameterError(msg)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping with the schema name and version."""
        return {
            "schema": PSOFNN_SCHEMA,
            "schema_version": PSOFNN_SCHEMA_VERSION,
            "alpha_m_per_s2": self.fnn.alpha_m_per_s2,
            "beta_m_per_s": self.fnn.beta_m_per_s,
            "output_weights": list(self.fnn.output_weights),
            "learning_rate": self.learning_rate,
            "training": self.training,
        }

    @classmethod
    def from_dict(cls, data: Any, where: str = "<dict>") -> PsoFnnParameters:
        """Inverse of :meth:`to_dict`; raises ConfigError naming ``where`` on bad content."""
        if not isinstance(data, dict):
            msg = f"{where}: expected a JSON object, got {type(data).__name__}"
            raise ConfigError(msg)
        if data.get("schema") != PSOFNN_SCHEMA:
            msg = f"{where}: schema={data.get('schema')!r}; expected {PSOFNN_SCHEMA!r}"
            raise ConfigError(msg)
        version = data.get("schema_version")
        if version != PSOFNN_SCHEMA_VERSION:
            msg = (f"{where}: schema_version={version!r} is not supported; expected "
                   f"{PSOFNN_SCHEMA_VERSION}")
            raise ConfigError(msg)
        try:
            fnn = FnnParameters(
                alpha_m_per_s2=float(data["alpha_m_per_s2"]),
                beta_m_per_s=float(data["beta_m_per_s"]),
                output_weights=tuple(float(w) for w in data.get("output_weights",
                                                                [1.0] * N_SETS)),
            )
            return cls(fnn=fnn, learning_rate=float(data.get("learning_rate", 0.1)),
                       training=dict(data.get("training", {})))
        except KeyError as err:
            msg = f"{where}: missing key {err.args[0]!r}"
            raise ConfigError(msg) from err
        except (TypeError, ValueError) as err:
            msg = f"{where}: {err}"
            raise ConfigError(msg) from err


def default_parameters_path() -> Path:
    """Path of the packaged trained parameters ``mreseat_control/data/psofnn_default.json``."""
    return Path(__file__).resolve().parent / "data" / "psofnn_default.json"


def save_parameters(path: str | Path, params: PsoFnnParameters) -> Path:
    """Write ``params`` as a versioned JSON document; returns the path."""
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(params.to_dict(), indent=2) + "\n", encoding="utf-8")
    except OSError as err:
        msg = f"cannot write PSO-FNN parameters to {str(target)!r}: {err}"
        raise ConfigError(msg) from err
    return target


def load_parameters(path: str | Path | None = None) -> PsoFnnParameters:
    """Read parameters written by :func:`save_parameters` (default: the packaged file).

    Falls back to the thesis's ``alpha = 3.1810``, ``beta = 0.1459`` only when no path is
    given and the packaged file does not exist yet.
    """
    if path is None:
        source = default_parameters_path()
        if not source.exists():
            return PsoFnnParameters(training={"source": "thesis section 5.5.2"})
    else:
        source = Path(path)
    try:
        text = source.read_text(encoding="utf-8")
    except OSError as err:
        msg = f"cannot read PSO-FNN parameters from {str(source)!r}: {err}"
        raise ConfigError(msg) from err
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        msg = f"{source}: not valid JSON ({err})"
        raise ConfigError(msg) from err
    return PsoFnnParameters.from_dict(data, where=str(source))


class PsoFnnController:
    """The PSO-FNN controller: Mamdani FNN with online layer-5 back-propagation.

    Parameters
    ----------
    params
        Trained parameters (default: :func:`load_parameters`).
    best_current_map
        Object with ``current_a(freq_hz)``, the desired current of section 5.5.1 (default
        :func:`mreseat_control.scheduled.default_best_current_map`, taken at construction so
        that no control step pays for building it).
    learning
        Enable the back-propagation of Eqs 5-28..5-31 (False: the plain PSO-FLC).
    estimator
        Settings of the dominant-frequency estimator that feeds the desired current.

    Notes
    -----
    Inputs: ``a4`` = measured head acceleration [m/s^2] (section 5.4; section 5.5.1 calls it
    "frequency weighted", which a causal controller would need a filter for; we use the
    measured value, see docs/controllers.md), ``v_r`` = seat minus floor velocity [m/s].
    Learning starts once the estimator has a frequency; the update uses the unclamped
    ``O^5`` as in Eq. 5-28.
    """

    name = "psofnn"

    def __init__(self, params: PsoFnnParameters | None = None,
                 best_current_map: object | None = None, *, learning: bool = True,
                 estimator: EstimatorParameters | None = None) -> None:
        self.params = params or load_parameters()
        self.fnn = MamdaniFnn(self.params.fnn)
        self.learning = bool(learning)
        self.best_current_map = (best_current_map if best_current_map is not None
                                 else default_best_current_map())
        self.estimator = DominantFrequencyEstimator(estimator)
        self._freq_seen: float | None = None
        self._desired_a: float | None = None
        # MamdaniFnn.fast_raw_learn, bound to the weight list it updates (rebuilt when
        # reset_weights or a new FNN replaces that list).
        self._fast: Callable[[float, float, float | None], float] | None = None
        self._fast_weights: list[float] | None = None
        # MamdaniFnn.fast_raw for command(), bound likewise
        self._fast_raw: Callable[[float, float], float] | None = None
        self._fast_raw_weights: list[float] | None = None
        # command() -> finish_step(): (floor acceleration [m/s^2], dt_s [s], O^5 [A])
        self._pending: tuple[float, float, float] | None = None

    @property
    def desired_current_a(self) -> float | None:
        """Latest desired current ``d`` [A], None before the first frequency estimate."""
        return self._desired_a

    def reset(self) -> None:
        """Restore the trained layer-5 weights and forget the frequency history."""
        self.fnn.reset_weights()
        self.estimator.reset()
        self._freq_seen = None
        self._desired_a = None
        self._pending = None

    def command(self, measurement: Measurement, dt_s: float) -> float:
        """The command of :meth:`step` [A], before its learning (:meth:`finish_step`).

        ``O^5`` by :meth:`MamdaniFnn.fast_raw` (the unrolled kernels, keeping ``O^4`` for
        the later :meth:`MamdaniFnn.learn`); the frequency estimate and the weight
        update, which only the next command depends on, wait for :meth:`finish_step`.
        ``command`` + ``finish_step`` equal :meth:`step` to the last bit
        (``tests/test_psofnn.py``): the controller node publishes in between, keeping the
        estimator's periodic spectrum refresh (~50-250 us every 50 steps) off the
        sensor-to-command path.
        """
        self.finish_step()
        o5 = self._raw_kernel()(float(measurement.head_accel_m_per_s2),
                                float(measurement.relative_velocity_m_per_s))
        self._pending = (measurement.floor_accel_m_per_s2, dt_s, o5)
        return 0.0 if o5 < 0.0 else (2.0 if o5 > 2.0 else o5)

    def _raw_kernel(self) -> Callable[[float, float], float]:
        """:meth:`MamdaniFnn.fast_raw`, bound to the present weight list (rebuilt after a
        :meth:`reset` replaced it)."""
        raw = self._fast_raw
        if raw is None or self._fast_raw_weights is not self.fnn.weights:
            raw = self._fast_raw = self.fnn.fast_raw()
            self._fast_raw_weights = self.fnn.weights
        return raw

    def finish_step(self) -> None:
        """The online learning of the step :meth:`command` began (Eqs. 5-27/5-28)."""
        pending = self._pending
        if pending is None:
            return
        self._pending = None
        floor_accel, dt_s, o5 = pending
        desired = self._desired_after(floor_accel, dt_s)
        if desired is not None:
            self.fnn.learn(desired, o5, self.params.learning_rate)

    def _desired_after(self, floor_accel_m_per_s2: float, dt_s: float) -> float | None:
        """Desired current ``d`` [A] after the estimator took this floor sample (Eq. 5-27);
        None while it has no frequency, or without learning."""
        if not self.learning:
            return None
        f = self.estimator.update(floor_accel_m_per_s2, dt_s)
        if f is None:
            return None
        if f != self._freq_seen:
            self._freq_seen = f
            self._desired_a = float(self.best_current_map.current_a(f))  # type: ignore[attr-defined]
        return self._desired_a

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """FNN command [A] for this step, then one back-propagation update.

        Runs :meth:`MamdaniFnn.fast_raw_learn` (the unrolled kernels): the same ``O^5`` and
        layer-5 weights as ``raw_output`` followed by ``learn``, to the last bit
        (``tests/test_psofnn.py::test_step_equals_reference_raw_output_and_learn``), at
        about half the cost per step (the ROS controller node calls this every state).
        """
        self.finish_step()
        fast = self._fast
        if fast is None or self._fast_weights is not self.fnn.weights:
            fast = self._fast = self.fnn.fast_raw_learn(self.params.learning_rate)
            self._fast_weights = self.fnn.weights
        desired = self._desired_after(measurement.floor_accel_m_per_s2, dt_s)
        # float(): numpy scalars would make the arithmetic 5x slower (as in raw_output)
        o5 = fast(float(measurement.head_accel_m_per_s2),
                  float(measurement.relative_velocity_m_per_s), desired)
        return 0.0 if o5 < 0.0 else (2.0 if o5 > 2.0 else o5)

    def prewarm(self, dt_s: float) -> None:
        """Build, before the loop, what the first steps at ``dt_s`` [s] would build.

        The FNN kernels and the estimator's spectral tables of every history length it
        analyses while its window fills (:meth:`DominantFrequencyEstimator.prewarm`);
        without it, those steps take up to ~0.6 ms instead of ~20 us. Changes no result.
        """
        if self._fast is None or self._fast_weights is not self.fnn.weights:
            self._fast = self.fnn.fast_raw_learn(self.params.learning_rate)
            self._fast_weights = self.fnn.weights
        self._raw_kernel()
        if self.learning:
            self.estimator.prewarm(dt_s)

    def offline_step(self, floor_accel_m_per_s2: np.ndarray, dt_s: float) -> StepValues:
        """The offline fast path (:class:`mreseat_core.interfaces.OfflineStepController`).

        The same commands, weights and end state as calling :meth:`step` once per sample
        of the record, to the last bit (``tests/test_fast_closed_loop.py``). The
        desired-current sequence is computed before the run: the dominant-frequency
        estimate depends only on the floor acceleration, and
        :meth:`DominantFrequencyEstimator.run` gives, for the whole record at once, the
        causal estimate :meth:`step` would have after each sample. Each call then costs
        one unrolled FNN evaluation with its learning step
        (:meth:`MamdaniFnn.fast_raw_learn`, inlined).
        """
        size = int(np.asarray(floor_accel_m_per_s2).size)
        desired: list[float | None] = []
        if self.learning:
            before, changes = self.estimator.run_changes(floor_accel_m_per_s2, dt_s)
            seen = self._freq_seen
            current = self._desired_a
            current_a = self.best_current_map.current_a  # type: ignore[attr-defined]
            # What step() does with each estimate f: d = map(f), recomputed when f changes.
            value: float | None = None
            if before is not None:
                if before != seen:
                    seen, current = before, float(current_a(before))
                value = current
            last = 0
            for index, f in changes:
                desired.extend([value] * (index - last))
                last = index
                if f is None:
                    value = None
                    continue
                if f != seen:
                    seen, current = f, float(current_a(f))
                value = current
            desired.extend([value] * (size - last))
            self._freq_seen = seen
            self._desired_a = current
        else:
            desired = [None] * size
        kernels, weights, lr, dispatch = self.fnn.fast_kernels(self.params.learning_rate)
        cA0, inv_a, cB0, inv_b, top, upper = dispatch
        raw_output = self.fnn.raw_output
        learn = self.fnn.learn
        next_desired = iter(desired).__next__

        def step_values(time_s: float, head_accel_m_per_s2: float,
                        seat_accel_m_per_s2: float, floor_accel_m_per_s2: float,
                        seat_velocity_m_per_s: float, floor_velocity_m_per_s: float,
                        relative_velocity_m_per_s: float, mre_deflection_m: float,
                        coil_current_a: float) -> float:
            # MamdaniFnn.fast_raw_learn, inlined (one call less per step).
            x1 = head_accel_m_per_s2
            x2 = relative_velocity_m_per_s
            d = next_desired()
            pos = (x1 - cA0) * inv_a
            n_star = 0 if pos <= 0.5 else (top if pos >= upper else int(pos + 0.5))
            pos = (x2 - cB0) * inv_b
            m_star = 0 if pos <= 0.5 else (top if pos >= upper else int(pos + 0.5))
            o5 = kernels[7 * n_star + m_star](x1, x2, weights, d, lr)
            if o5 is None:  # memberships underflowed: the reference path
                o5 = raw_output(x1, x2)
                if d is not None:
                    learn(d, o5, lr)
            return 0.0 if o5 < 0.0 else (2.0 if o5 > 2.0 else o5)

        return step_values


# ================================================================= PSO-FLC training
@dataclass(frozen=True, slots=True)
class TrainingOptions:
    """Settings of :func:`train_psofnn` (thesis section 5.5, Figure 5.5)."""

    excitation: str = "bell412-noise"
    """Training excitation (a name of :func:`mreseat_plant.excitation.make_excitation`)."""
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
    :func:`~mreseat_plant.simulation.core.simulate_batch`: plant ``p`` uses
    ``alpha[p]``, ``beta[p]``.
    """

    name = "psofnn-flc-batch"

    def __init__(self, alpha_m_per_s2: np.ndarray, beta_m_per_s: np.ndarray) -> None:
        self.alpha = np.asarray(alpha_m_per_s2, dtype=float)
        self.beta = np.asarray(beta_m_per_s, dtype=float)
        self._inv_alpha = 1.0 / self.alpha
        self._inv_beta = 1.0 / self.beta
        self._unit = np.linspace(-1.0, 1.0, N_SETS)
        self._k = 1.0 / (2.0 * fwhm_sigma(1.0) ** 2)
        self._order, self._starts = _grouping()

    def reset(self) -> None:
        """Stateless."""

    def step(self, measurement: Any, dt_s: float) -> np.ndarray:
        """Clamped FLC commands [A], one per plant (same numbers as :func:`output_batch`)."""
        x1 = np.asarray(measurement.head_accel_m_per_s2, dtype=float)
        x2 = np.asarray(measurement.relative_velocity_m_per_s, dtype=float)
        da = (x1 * self._inv_alpha)[:, None] - self._unit
        db = (x2 * self._inv_beta)[:, None] - self._unit
        mu_a = np.exp(-self._k * da * da)
        mu_b = np.exp(-self._k * db * db)
        strengths = np.minimum(mu_b[:, :, None], mu_a[:, None, :]).reshape(x1.size, -1)
        o4 = np.maximum.reduceat(strengths[:, self._order], self._starts, axis=1)
        den = o4.sum(axis=1)
        if den.min() <= 1e-300:  # underflow somewhere: the general path handles it
            return output_batch(x1, x2, self.alpha, self.beta)
        o5 = (o4 @ OUTPUT_CENTRES_A) / den
        return np.minimum(np.maximum(o5, 0.0), 2.0)


def flc_fitness(positions: np.ndarray, excitation: Any, config: Any = None) -> np.ndarray:
    """Thesis fitness of each particle: rms head acceleration [m/s^2] over ``excitation``.

    ``positions`` has shape (N, 2) = ``[alpha, beta]``; all N closed loops run in one
    :func:`~mreseat_plant.simulation.core.simulate_batch` call.
    """
    from mreseat_plant.simulation.core import simulate_batch

    pos = np.asarray(positions, dtype=float)
    ctrl = FlcBatchController(pos[:, 0], pos[:, 1])
    result = simulate_batch(excitation, ctrl, config, n_plants=pos.shape[0])
    head = result.head_accel_m_per_s2
    return np.sqrt(np.mean(head * head, axis=1))


def train_psofnn(options: TrainingOptions | None = None, *, config: Any = None,
                 progress: Callable[[int, float], None] | None = None) -> PsoFnnParameters:
    """PSO-FLC training of alpha and beta (thesis section 5.5, Steps 1-6 of Figure 5.5).

    Parameters
    ----------
    options
        Excitation, seed, window, bounds and swarm settings.
    config
        :class:`~mreseat_plant.simulation.config.SimulationConfig` of the training runs
        (default: the simulation defaults).
    progress
        Called after each PSO iteration with ``(iteration, best_fitness)``.

    Returns
    -------
    PsoFnnParameters
        Trained ``alpha``, ``beta`` with unit layer-5 weights (Step 7, the online
        back-propagation, happens in :class:`PsoFnnController`), and the provenance.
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
    training = {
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
                            learning_rate=0.1, training=training)


def make_psofnn_controller(parameters_path: str | Path | None = None, *,
                           learning: bool = True) -> PsoFnnController:
    """Registry factory: a :class:`PsoFnnController` from a parameter file (default packaged)."""
    return PsoFnnController(load_parameters(parameters_path), learning=learning)
