"""The semi-active limit: the best per-step open-loop current trajectory for one record.

What is optimised
-----------------
One coil current per control step (``N = n - 1`` steps of an ``n``-sample record; the box
``[0, max_current_a]``), knowing the whole floor motion in advance, to minimise an
:class:`~mreseat_control.optimal.objective.Objective` (default the Wk-weighted rms head
acceleration) of the plant exactly as :func:`~mreseat_plant.simulation.run.simulate` runs it
(the same level matrices, control delay and coil model). The solver is scipy's L-BFGS-B
with the exact gradient of a continuous-current surrogate (the level table interpolated
linearly between neighbouring 1 mA levels, :mod:`.tables`) from the adjoint (:mod:`.adjoint`).

Starts
------
Every start of ``starts`` (default 0 A, the best constant current, the stiffness-switching
trajectory, the 50-segment optimum; :data:`~mreseat_control.optimal.starts.START_NAMES`)
gets ``screen_iter`` iterations; the best of them then continues to ``max_iter`` iterations
in all (L-BFGS-B's relative-reduction test is off, ``ftol=0``: a fresh L-BFGS-B's first step
is tiny and would otherwise stop a continuation at once; the iteration budget, the
projected-gradient test and a failed line search stop it). The outcome is at least as good
as the best start (a step that does not lower the objective is never accepted by
L-BFGS-B's line search, and the start point is kept if the result were worse).

Windows
-------
A record longer than ``window_s + overlap_s`` is solved in windows of ``window_s`` plus an
overlap of ``overlap_s``: each window optimises its steps and the overlap from the plant
state, coil current and Wk-filter state the committed past left, and commits only its first
``window_s`` (the overlap keeps the end of the window from being optimised as if the record
stopped there; the plant's slowest mode, 1.6 Hz with ~30 % damping, has decayed by more than
e^-6 over the default 2 s). The default window (20 s) holds every record of ``mreseat
compare-thesis --controllers`` whole.

Result
------
The achieved value is that of the optimised trajectory **re-simulated by the ordinary
engine** (a :class:`~mreseat_control.bound.TrajectoryController` replaying the commands; the
engine quantises each step-mean current to its nearest 1 mA level), beside the surrogate's
value; their difference is the quantisation error. Results are cached on disk
(:mod:`.cache`).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_control.optimal.adjoint import adjoint
from mreseat_control.optimal.cache import KeyBuilder, load_entry, save_entry
from mreseat_control.optimal.forward import Segment, forward
from mreseat_control.optimal.gradcheck import gradient_check
from mreseat_control.optimal.objective import Objective, PastSums
from mreseat_control.optimal.problem import (
    RecordProblem,
    applied_from_commands,
    commands_from_applied,
)
from mreseat_control.optimal.starts import START_NAMES, StartSpec, start_commands
from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["SemiActiveLimit", "StartOutcome", "semi_active_limit"]


@dataclass(frozen=True, slots=True)
class StartOutcome:
    """One start of the solver (summed over windows; values of the record's first window)."""

    name: str
    start_value: float
    """Surrogate objective at the start trajectory."""
    value: float
    """Surrogate objective after the start's iterations (screening, and the continuation
    for the chosen start)."""
    iterations: int
    evaluations: int


@dataclass(frozen=True, slots=True)
class SemiActiveLimit:
    """Outcome of :func:`semi_active_limit`."""

    currents_a: NDArray[np.float64]
    """Per-sample commands [A], shape (n,) (what the replay returns; the last
    ``delay + 1`` never act)."""
    applied_current_a: NDArray[np.float64]
    """Current applied over each step [A], shape (n - 1,)."""
    objective: str
    value: float
    """The objective re-simulated by the engine (quantised to 1 mA): the achieved limit."""
    head_aw_m_s2: float
    """Wk-weighted rms head acceleration of the re-simulation [m/s^2]."""
    surrogate_value: float
    """The objective of the continuous-current surrogate at the optimum."""
    iterations: int
    evaluations: int
    """Forward + adjoint passes."""
    starts: tuple[StartOutcome, ...]
    best_start: str
    gradient_check_rel_error: float
    windows: int
    wall_time_s: float
    """Solver time [s] (including the starts' own computation, excluding a cache hit)."""
    cache_key: str
    from_cache: bool

    @property
    def quantisation_gap(self) -> float:
        """``value - surrogate_value`` (the 1 mA quantisation of the engine)."""
        return self.value - self.surrogate_value


def _key(excitation: FloorExcitation, problem: RecordProblem, objective: Objective,
         starts: dict[str, NDArray[np.float64]] | Sequence[StartSpec],
         options: dict[str, object]) -> str:
    kb = KeyBuilder()
    kb.array("x0", excitation.displacement_m)
    kb.array("v0", excitation.velocity_m_per_s)
    kb.array("a0", excitation.accel_m_per_s2)
    kb.value("fs", float(excitation.fs_hz))
    kb.value("config", problem.config)
    kb.array("table", problem.table.step)
    kb.array("meas_x", problem.plant.measured_from_state)
    kb.array("meas_u", problem.plant.measured_from_input)
    kb.value("plant", (problem.plant.dt_s, problem.plant.discretisation,
                       problem.plant.current_resolution_a, problem.plant.max_current_a))
    kb.value("objective", (objective.name, objective.energy_weight))
    for spec in starts:
        if isinstance(spec, tuple):
            kb.value("start", spec[0])
            kb.array("start_values", np.asarray(spec[1], dtype=float))
        else:
            kb.value("start", spec)
    kb.value("options", sorted(options.items()))
    return kb.hexdigest()


def _windows(n_steps: int, window: int, overlap: int) -> list[tuple[int, int, int]]:
    """``(start, stop_optimised, stop_committed)`` per window."""
    if n_steps <= window + overlap:
        return [(0, n_steps, n_steps)]
    out = []
    start = 0
    while start < n_steps:
        stop = min(start + window + overlap, n_steps)
        commit = n_steps if stop == n_steps else start + window
        out.append((start, stop, commit))
        start = commit
    return out


def semi_active_limit(excitation: FloorExcitation, config: SimulationConfig | None = None, *,
                      objective: str = "aw", energy_weight: float = 0.0,
                      starts: Sequence[StartSpec] = START_NAMES, max_iter: int = 300,
                      screen_iter: int = 25, window_s: float = 20.0, overlap_s: float = 2.0,
                      max_current_a: float = COIL_MAX_CURRENT_A,
                      plant: DiscretePlant | None = None, cache: bool = True,
                      progress: bool = False) -> SemiActiveLimit:
    """The per-step semi-active limit of ``excitation`` (see the module docstring).

    Parameters
    ----------
    excitation : FloorExcitation
        The whole record, known in advance.
    config : SimulationConfig, optional
        Delay, coil (ideal, or a lag whose slew limit cannot bind), discretisation, fixed MRE
        frequency, initial state and current.
    objective : {"aw", "vdv", "aw+energy"}
        See :mod:`.objective`; ``energy_weight`` [(m/s^2)/A^2] for ``"aw+energy"``.
    starts : sequence
        Names of :data:`~mreseat_control.optimal.starts.START_NAMES` or ``(label, commands)``.
    max_iter, screen_iter : int
        L-BFGS-B iterations in all per window (chosen start) and per screened start.
    window_s, overlap_s : float
        Window and overlap [s] for long records.
    max_current_a : float
        Upper end of the box [A] (default the coil's 2 A).
    plant : DiscretePlant, optional
        Default: the thesis seat as ``config`` discretises it.
    cache : bool
        Read and write the disk cache (:mod:`.cache`).
    progress : bool
        A tqdm bar on stderr (per start and window; silent when stderr is not a terminal).

    Raises
    ------
    ParameterError
        Bad options, an online MRE frequency, or a coil the solver cannot treat as linear.
    """
    t0 = time.perf_counter()
    if int(max_iter) != max_iter or max_iter < 1 or int(screen_iter) != screen_iter \
            or screen_iter < 1:
        msg = (f"max_iter={max_iter!r}, screen_iter={screen_iter!r} are out of range; "
               "expected integers >= 1")
        raise ParameterError(msg)
    if not (math.isfinite(window_s) and window_s > 0.0 and math.isfinite(overlap_s)
            and overlap_s >= 0.0):
        msg = (f"window_s={window_s!r}, overlap_s={overlap_s!r} are out of range; expected "
               "window_s > 0 s and overlap_s >= 0 s")
        raise ParameterError(msg)
    cfg = config or SimulationConfig()
    problem = RecordProblem.build(excitation, cfg, plant, float(max_current_a))
    obj = Objective(objective, excitation.fs_hz, float(energy_weight))
    options: dict[str, object] = {"max_iter": int(max_iter), "screen_iter": int(screen_iter),
                                  "window_s": float(window_s), "overlap_s": float(overlap_s),
                                  "max_current_a": float(max_current_a)}
    key = _key(excitation, problem, obj, starts, options)
    if cache:
        hit = load_entry(key)
        if hit is not None:
            try:
                return _from_entry(hit, key)
            except (KeyError, TypeError, ValueError, AssertionError):
                pass  # a damaged entry: recompute and rewrite it
    start_trajectories = start_commands(starts, excitation, cfg, float(max_current_a))
    applied_starts = {k: applied_from_commands(problem, v) for k, v in
                      start_trajectories.items()}
    fs = excitation.fs_hz
    plan = _windows(problem.n_steps, max(1, round(window_s * fs)), round(overlap_s * fs))
    multi = len(applied_starts) > 1
    remaining = int(max_iter) - int(screen_iter) if multi else 0
    budget = len(applied_starts) * int(screen_iter) + max(remaining, 0) if multi else int(
        max_iter)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(plan) * budget, desc="limit", file=sys.stderr, unit="iter",
                   disable=None)  # silent when stderr is not a terminal
    d = problem.delay_steps
    best_applied = np.empty(problem.n_steps)
    z, coil_now = problem.z0, problem.initial_current_a
    past = obj.start(problem.head0_m_s2)
    outcomes: dict[str, list[float]] = {k: [math.nan, math.nan, 0, 0] for k in applied_starts}
    total_iter = total_eval = 0
    chosen = ""
    grad_error = math.nan

    def tick(intermediate_result: scipy.optimize.OptimizeResult) -> None:
        if bar is not None:
            bar.update(1)

    for w_index, (start, stop, commit) in enumerate(plan):
        segment = problem.segment(start, stop, z, coil_now)
        lo = max(start, d) - start  # the first `lo` steps apply the initial current
        prefix = np.full(lo, problem.initial_current_a)
        window_past = past

        def fun(x: NDArray[np.float64], seg: Segment = segment,
                prefix: NDArray[np.float64] = prefix, lo: int = lo,
                window_past: PastSums = window_past) -> tuple[float, NDArray[np.float64]]:
            applied = np.concatenate([prefix, np.clip(x, 0.0, problem.max_current_a)])
            tape = forward(seg, applied)
            value, gh, gm = obj.value_and_grad(window_past, tape.head_m_s2,
                                               tape.mean_current_a)
            return value, adjoint(seg, tape, gh, gm)[lo:]

        bounds = [(0.0, problem.max_current_a)] * (stop - start - lo)
        results: dict[str, tuple[NDArray[np.float64], float]] = {}
        for name, applied in applied_starts.items():
            x0 = applied[start + lo:stop]
            f0 = fun(x0)[0]
            iters = int(screen_iter) if multi else int(max_iter)
            res = scipy.optimize.minimize(fun, x0, jac=True, method="L-BFGS-B", bounds=bounds,
                                          options={"maxiter": iters, "maxfun": 3 * iters,
                                                   "ftol": 0.0, "gtol": 1e-12},
                                          callback=tick)
            x, f = (res.x, float(res.fun)) if float(res.fun) <= f0 else (x0, f0)
            results[name] = (x, f)
            rec = outcomes[name]
            if w_index == 0:
                rec[0], rec[1] = f0, f
            rec[2] += int(res.nit)
            rec[3] += int(res.nfev) + 1
            total_iter += int(res.nit)
            total_eval += int(res.nfev) + 1
        name = min(results, key=lambda k: results[k][1])
        x_best, f_best = results[name]
        if multi and remaining > 0:
            res = scipy.optimize.minimize(fun, x_best, jac=True, method="L-BFGS-B",
                                          bounds=bounds,
                                          options={"maxiter": remaining, "maxfun": 3 * remaining,
                                                   "ftol": 0.0, "gtol": 1e-12},
                                          callback=tick)
            if float(res.fun) <= f_best:
                x_best, f_best = res.x, float(res.fun)
            outcomes[name][2] += int(res.nit)
            outcomes[name][3] += int(res.nfev)
            if w_index == 0:
                outcomes[name][1] = f_best
            total_iter += int(res.nit)
            total_eval += int(res.nfev)
        if bar is not None:  # a start that stopped early leaves part of the budget unused
            bar.n = (w_index + 1) * budget
            bar.refresh()
        chosen = name if w_index == 0 else chosen
        window_applied = np.concatenate([prefix, np.clip(x_best, 0.0, problem.max_current_a)])
        if w_index == 0:
            tape = forward(segment, window_applied)
            grad_error = gradient_check(segment, obj, window_past, tape.mean_current_a)
        best_applied[start:commit] = window_applied[:commit - start]
        committed = forward(problem.segment(start, commit, z, coil_now),
                            best_applied[start:commit])
        past = obj.advance(past, committed.head_m_s2, committed.mean_current_a)
        z, coil_now = committed.states[-1], committed.coil_end_a
    if bar is not None:
        bar.close()
    surrogate = obj.total(past)
    commands = commands_from_applied(problem, best_applied)
    value, aw = _resimulate(excitation, problem, obj, commands, best_applied)
    result = SemiActiveLimit(
        currents_a=commands, applied_current_a=best_applied, objective=obj.name, value=value,
        head_aw_m_s2=aw, surrogate_value=surrogate, iterations=total_iter,
        evaluations=total_eval,
        starts=tuple(StartOutcome(k, float(v[0]), float(v[1]), int(v[2]), int(v[3]))
                     for k, v in outcomes.items()),
        best_start=chosen, gradient_check_rel_error=float(grad_error), windows=len(plan),
        wall_time_s=time.perf_counter() - t0, cache_key=key, from_cache=False)
    if cache:
        _save(result)
    return result


def _resimulate(excitation: FloorExcitation, problem: RecordProblem, obj: Objective,
                commands: NDArray[np.float64], applied: NDArray[np.float64]
                ) -> tuple[float, float]:
    """``(objective, head aw)`` of the commands re-simulated by the ordinary engine."""
    from mreseat_control.bound import TrajectoryController
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.run import simulate

    run = simulate(excitation, TrajectoryController(commands, name="limit"), problem.config,
                   plant=problem.plant)
    metrics = compute_metrics(run)
    if obj.name == "vdv":
        return metrics.head_vdv_m_s175, metrics.head_aw_m_s2
    value = metrics.head_aw_m_s2
    if obj.name == "aw+energy":
        mean, _ = problem.coil.mean_current(applied, problem.initial_current_a)
        res = problem.table.current_resolution_a
        levels = np.rint(mean / res) * res  # the level currents the engine used
        value += obj.energy_weight * float(np.mean(levels ** 2))
    return value, metrics.head_aw_m_s2


_SCALARS = ("value", "head_aw_m_s2", "surrogate_value", "gradient_check_rel_error",
            "wall_time_s")
_INTS = ("iterations", "evaluations", "windows")


def _save(result: SemiActiveLimit) -> None:
    meta: dict[str, object] = {k: getattr(result, k) for k in _SCALARS + _INTS}
    meta.update(objective=result.objective, best_start=result.best_start,
                starts=[[s.name, s.start_value, s.value, s.iterations, s.evaluations]
                        for s in result.starts])
    save_entry(result.cache_key, {"currents_a": result.currents_a,
                                  "applied_current_a": result.applied_current_a}, meta)


def _from_entry(entry: tuple[dict[str, NDArray[np.float64]], dict[str, object]],
                key: str) -> SemiActiveLimit:
    arrays, meta = entry
    raw_starts = meta["starts"]
    assert isinstance(raw_starts, list)
    starts = tuple(StartOutcome(str(s[0]), float(s[1]), float(s[2]), int(s[3]), int(s[4]))
                   for s in raw_starts)
    scalars = {k: float(meta[k]) for k in _SCALARS}  # type: ignore[arg-type]
    ints = {k: int(meta[k]) for k in _INTS}  # type: ignore[call-overload]
    return SemiActiveLimit(currents_a=arrays["currents_a"],
                           applied_current_a=arrays["applied_current_a"],
                           objective=str(meta["objective"]), starts=starts,
                           best_start=str(meta["best_start"]), cache_key=key, from_cache=True,
                           value=scalars["value"], head_aw_m_s2=scalars["head_aw_m_s2"],
                           surrogate_value=scalars["surrogate_value"],
                           gradient_check_rel_error=scalars["gradient_check_rel_error"],
                           wall_time_s=scalars["wall_time_s"], iterations=ints["iterations"],
                           evaluations=ints["evaluations"], windows=ints["windows"])
