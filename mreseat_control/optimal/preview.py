"""How much of the limit needs the future: a receding-horizon optimum with a limited preview.

The per-step limit (:mod:`.limit`) knows the whole floor record. A causal law knows the
plant's past and present only. Between them sits the **receding-horizon optimum with
preview** ``P`` computed here (issue 13, "show why" the causal targets are out of reach):

1. every ``replan_s`` (``R``) along the record, from the **true** plant state, coil current
   and Wk-filter state at that instant (the committed past; the state is known exactly: the
   most a state estimator could give a causal law),
2. the per-step currents over the next ``horizon_s`` (``H``) are optimised by the limit's
   own machinery (L-BFGS-B with the adjoint gradient of :mod:`.adjoint`, the same window
   objective :class:`~mreseat_control.optimal.objective.Objective` with the committed past
   as constants, the same 1 mA level table and coil map), on a floor that is **true over the
   first** ``P`` **ms** of the window and a **forecast from the known samples** beyond it;
3. the first ``R`` of the plan are applied to the true floor and committed; the next plan
   starts from the state they leave (warm-started with the rest of the previous plan).

The committed currents are finally re-simulated by the ordinary engine
(:func:`~mreseat_plant.simulation.run.simulate`, a replay), so the reported figure is a real
trajectory's Wk aw, as the limit's is.

Forecast beyond the preview (our reading)
-----------------------------------------
The floor enters the plant as ``u = [x0, x0']``. The forecast is made on the floor
**acceleration** and integrated (trapezoid rule) from the last known sample, so the
forecast displacement and velocity are continuous with the true ones:

* ``"zero"``: the acceleration beyond the preview is 0, the conditional mean of the
  zero-mean band-limited noise floor's acceleration (its innovations are unpredictable);
  the floor then coasts at its last known velocity, which a seat spring/damper does not
  feel in steady state (only the relative motion loads it). Forecasting ``x0 = x0' = 0``
  instead would put a step of the whole floor displacement into every plan, a transient
  the true floor never has.
* ``"harmonic"``: the acceleration beyond the preview is the causal
  :class:`~mreseat_control.harmonic_predictor.HarmonicPredictor` continuation of the rotor
  harmonics (Table 5.1's frequencies, RLS over every known sample, the ``memory_s`` of the
  model-predictive controller), the noise part taken as 0. For the Bell-412 records only.

``P = 0`` knows the present floor sample only (what a causal law measures); ``P >= H``
knows the whole window (the full-preview check: it approaches the limit, which knows the
whole record).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_control.optimal.forward import Segment
from mreseat_control.optimal.objective import Objective
from mreseat_control.optimal.problem import RecordProblem, commands_from_applied
from mreseat_control.optimal.window import commit, solve_window
from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import BELL412_FREQS_HZ, FloorExcitation
from mreseat_plant.simulation.config import SimulationConfig

__all__ = ["FORECASTS", "PreviewResult", "forecast_inputs", "receding_horizon"]

FORECASTS = ("zero", "harmonic")
"""Names of the floor forecasts beyond the preview (module docstring)."""


@dataclass(frozen=True, slots=True)
class PreviewResult:
    """Outcome of :func:`receding_horizon`."""

    preview_s: float
    replan_s: float
    horizon_s: float
    forecast: str
    currents_a: NDArray[np.float64]
    """Per-sample commands [A] (n,) that replay the committed currents."""
    applied_current_a: NDArray[np.float64]
    """Current applied over each step [A] (n - 1,)."""
    head_aw_m_s2: float
    """Wk-weighted rms head acceleration, re-simulated by the ordinary engine [m/s^2]."""
    surrogate_aw_m_s2: float
    """The same figure from the solver's continuous-current surrogate."""
    plans: int
    iterations: int
    wall_time_s: float


class _Forecaster:
    """The floor acceleration beyond the last known sample (module docstring)."""

    def __init__(self, excitation: FloorExcitation, forecast: str, horizon: int) -> None:
        self.excitation = excitation
        self.forecast = forecast
        self.predictor = None
        self.fed = 0  # samples given to the predictor so far
        if forecast == "harmonic":
            from mreseat_control.harmonic_predictor import HarmonicPredictor

            self.predictor = HarmonicPredictor(BELL412_FREQS_HZ, excitation.dt_s, horizon,
                                               memory_s=1.0)

    def ahead(self, last_known: int, count: int) -> NDArray[np.float64]:
        """Forecast acceleration at samples ``last_known + 1 ..`` (``count`` of them)."""
        if count <= 0:
            return np.empty(0)
        if self.predictor is None:
            return np.zeros(count)
        ex = self.excitation
        while self.fed <= last_known:
            self.predictor.update(float(ex.time_s[self.fed]), float(ex.accel_m_per_s2[self.fed]))
            self.fed += 1
        out: NDArray[np.float64] = self.predictor.predict()[:count]
        return out


def forecast_inputs(excitation: FloorExcitation, start: int, stop: int, preview: int,
                    accel_ahead: NDArray[np.float64]) -> NDArray[np.float64]:
    """Segment inputs ``[u[k], u[k+1]]`` (shape (stop - start, 4)) for steps start..stop-1.

    Samples ``start .. start + preview`` are the true floor; beyond, the displacement and
    velocity are the trapezoid integrals of ``accel_ahead`` (the forecast acceleration at
    samples ``start + preview + 1 ..``) from the last known sample.
    """
    known = min(start + preview, stop)  # last known sample index
    x = excitation.displacement_m[start:stop + 1].copy()
    v = excitation.velocity_m_per_s[start:stop + 1].copy()
    n_fore = stop - known
    if n_fore > 0:
        if accel_ahead.size < n_fore:
            msg = (f"accel_ahead has {accel_ahead.size} samples; expected at least {n_fore}")
            raise ParameterError(msg)
        dt = excitation.dt_s
        a = np.concatenate([[excitation.accel_m_per_s2[known]], accel_ahead[:n_fore]])
        v_f = v[known - start] + np.cumsum(0.5 * dt * (a[1:] + a[:-1]))
        v_all = np.concatenate([[v[known - start]], v_f])
        x_f = x[known - start] + np.cumsum(0.5 * dt * (v_all[1:] + v_all[:-1]))
        v[known - start + 1:] = v_f
        x[known - start + 1:] = x_f
    u = np.column_stack([x, v])
    return np.hstack([u[:-1], u[1:]])


def receding_horizon(excitation: FloorExcitation, config: SimulationConfig | None = None, *,
                     preview_s: float, replan_s: float = 0.05, horizon_s: float = 1.0,
                     forecast: str = "zero", max_iter: int = 40,
                     max_current_a: float = COIL_MAX_CURRENT_A) -> PreviewResult:
    """The receding-horizon optimum with ``preview_s`` of the true floor (module docstring).

    Parameters
    ----------
    excitation : FloorExcitation
        The true floor record (the planner sees ``preview_s`` of it ahead of each re-plan).
    config : SimulationConfig, optional
        The run's switches; a control delay is not supported (as the DAgger re-solve).
    preview_s, replan_s, horizon_s : float
        ``P``, ``R`` and ``H`` [s]: ``0 <= P``, ``0 < R <= H``.
    forecast : {"zero", "harmonic"}
        The floor beyond the preview (module docstring).
    max_iter : int
        L-BFGS-B iterations per plan.

    Raises
    ------
    ParameterError
        Out-of-range ``P``, ``R``, ``H``, ``max_iter``, an unknown forecast, or a delay.
    """
    t0 = time.perf_counter()
    if not (math.isfinite(preview_s) and preview_s >= 0.0):
        msg = f"preview_s={preview_s!r} is out of range; expected a finite value >= 0 s"
        raise ParameterError(msg)
    if not (math.isfinite(replan_s) and math.isfinite(horizon_s) and 0.0 < replan_s
            <= horizon_s):
        msg = (f"replan_s={replan_s!r}, horizon_s={horizon_s!r} are out of range; expected "
               "0 < replan_s <= horizon_s")
        raise ParameterError(msg)
    if forecast not in FORECASTS:
        msg = f"forecast={forecast!r} is not known; expected one of {FORECASTS}"
        raise ParameterError(msg)
    if int(max_iter) != max_iter or max_iter < 1:
        msg = f"max_iter={max_iter!r} is out of range; expected an integer >= 1"
        raise ParameterError(msg)
    cfg = config or SimulationConfig()
    if cfg.control_delay_steps != 0:
        msg = (f"control_delay_steps={cfg.control_delay_steps}; the receding-horizon "
               "optimum expects 0")
        raise ParameterError(msg)
    problem = RecordProblem.build(excitation, cfg, None, float(max_current_a))
    fs = excitation.fs_hz
    every = max(1, round(replan_s * fs))
    horizon = max(every, round(horizon_s * fs))
    preview = round(preview_s * fs)
    n_steps = problem.n_steps
    obj = Objective("aw", fs)
    past = obj.start(problem.head0_m_s2)
    z, coil_now = problem.z0, problem.initial_current_a
    top = problem.max_current_a
    applied = np.empty(n_steps)
    forecaster = _Forecaster(excitation, forecast, horizon)
    plan = np.zeros(horizon)  # warm start: 0 A, then the rest of the previous plan
    plans = iterations = 0
    for start in range(0, n_steps, every):
        stop = min(start + horizon, n_steps)
        known = min(start + preview, stop)
        inputs = forecast_inputs(excitation, start, stop, preview,
                                 forecaster.ahead(known, stop - known))
        segment = Segment(table=problem.table, inputs=inputs, z0=z, coil=problem.coil,
                          coil_start_a=coil_now)

        best, nit = solve_window(segment, obj, past, plan[:stop - start], top, max_iter)
        plans += 1
        iterations += nit
        end = min(start + every, n_steps)
        applied[start:end] = best[:end - start]
        rest = best[end - start:]
        plan = np.concatenate([rest, np.full(horizon - rest.size,
                                             rest[-1] if rest.size else 0.0)])
        past, z, coil_now = commit(problem, obj, past, start, end, z, coil_now,
                                   applied[start:end])
    commands = commands_from_applied(problem, applied)
    aw = _resimulated_aw(excitation, problem, commands)
    return PreviewResult(preview_s=float(preview_s), replan_s=every / fs, horizon_s=horizon / fs,
                         forecast=forecast, currents_a=commands, applied_current_a=applied,
                         head_aw_m_s2=aw, surrogate_aw_m_s2=obj.total(past), plans=plans,
                         iterations=iterations, wall_time_s=time.perf_counter() - t0)


def _resimulated_aw(excitation: FloorExcitation, problem: RecordProblem,
                    commands: NDArray[np.float64]) -> float:
    """Head Wk aw of ``commands`` replayed by the ordinary engine [m/s^2]."""
    from mreseat_control.bound import TrajectoryController
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.run import simulate

    run = simulate(excitation, TrajectoryController(commands, name="preview"), problem.config,
                   plant=problem.plant)
    return float(compute_metrics(run).head_aw_m_s2)
