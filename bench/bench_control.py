"""Speed targets of the ch. 5 controllers (issue 4, "Benchmarks"); exits 1 on a miss.

    .venv/bin/python bench/bench_control.py

* FNN evaluation: at most 10 us per control step (one ``MamdaniFnn.output`` call), beside
  the unrolled kernel of the offline fast path (``MamdaniFnn.fast_raw_learn``, with its
  learning step) and the grouped-by-consequent numpy Mamdani (``output_batch`` on one
  sample), all in the same run;
* PSO-FLC training: 50 particles, the thesis's 0.1 s window at 1 kHz, 30 iterations,
  vectorised across particles: at most 1 s (plant level table warm; the cold first call is
  printed too);
* PSO-FNN closed loop (learning on, bell412-noise, 10 s at 1 kHz, ``simulate`` default
  engine): at least 100x real time, beside the same controller on the per-step reference
  engine (``engine="step"``: a ``Measurement`` and a ``step()`` call per sample) and a
  do-nothing controller on both loops, in the same run; the largest current difference to
  the reference run is printed (it must be 0 to 1e-12, ``tests/test_fast_closed_loop.py``).

Small matrix products are timed with one BLAS thread (``OPENBLAS_NUM_THREADS=1``, set
below before numpy is imported). Times are the best of several repeats; the plant's level
cache is warm (the first run of a process also discretises every level it visits).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys
import time
from collections.abc import Callable

import numpy as np

FNN_TARGET_US = 10.0
TRAINING_TARGET_S = 1.0
PSOFNN_TARGET_RTF = 100.0


def best_of(fn: Callable[[], object], repeats: int = 5) -> float:
    """Best wall time [s] of ``repeats`` calls."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


class Noop:
    """Do-nothing controller (constant 0.3 A): the floor set by the simulation loop."""

    name = "noop"

    def reset(self) -> None:
        """Stateless."""

    def step(self, measurement: object, dt_s: float) -> float:
        """Always 0.3 A."""
        return 0.3


def main() -> int:
    """Run the benchmarks; 0 when every target is met."""
    from mreseat_control.fnn import MamdaniFnn, output_batch
    from mreseat_control.pso import PsoOptions
    from mreseat_control.psofnn import PsoFnnController, TrainingOptions, train_psofnn
    from mreseat_plant.excitation.profiles import make_excitation
    from mreseat_plant.mre.suspension import best_current_map
    from mreseat_plant.simulation.run import simulate

    # (name, measured, unit, comparison, target or None)
    rows: list[tuple[str, float, str, str, float | None]] = []

    # --- FNN step ---------------------------------------------------------------------
    rng = np.random.default_rng(0)
    n = 20000
    a4 = rng.normal(0.0, 1.0, n).tolist()
    vr = rng.normal(0.0, 0.05, n).tolist()
    fnn = MamdaniFnn()
    out = fnn.output

    def run_fnn() -> None:
        for a, v in zip(a4, vr, strict=True):
            out(a, v)

    us = best_of(run_fnn) / n * 1e6
    kernel = MamdaniFnn().fast_raw_learn(0.1)

    def run_kernel() -> None:
        for a, v in zip(a4, vr, strict=True):
            kernel(a, v, 0.5)

    us_kernel = best_of(run_kernel) / n * 1e6

    def run_numpy() -> None:
        for a, v in zip(a4[:2000], vr[:2000], strict=True):
            output_batch(a, v, 3.181, 0.1459)

    us_np = best_of(run_numpy, 3) / 2000 * 1e6
    rows += [
        ("FNN step (MamdaniFnn.output)", us, "us", "<=", FNN_TARGET_US),
        ("  unrolled kernel + learning (fast path)", us_kernel, "us", "", None),
        ("  grouped numpy Mamdani, one sample", us_np, "us", "", None),
        ("  ratio numpy / MamdaniFnn.output", us_np / us, "x", "", None),
    ]

    # --- PSO training -------------------------------------------------------------------
    opts = TrainingOptions(pso=PsoOptions(n_particles=50, n_iterations=30))
    t0 = time.perf_counter()
    train_psofnn(opts)
    cold = time.perf_counter() - t0
    warm = best_of(lambda: train_psofnn(opts), 3)
    rows += [
        ("PSO training 50 x 30 iter, 0.1 s window", warm, "s", "<=", TRAINING_TARGET_S),
        ("  cold first call (level table built)", cold, "s", "", None),
        ("  particle-steps per second", 50 * 31 * 100 / warm / 1e3, "k/s", "", None),
    ]

    # --- PSO-FNN closed loop ----------------------------------------------------------
    ex = make_excitation("bell412-noise", 10.0, 1000.0, 0)
    controller = PsoFnnController(best_current_map=best_current_map())
    fast_run = simulate(ex, controller)  # warm the level cache
    ref_run = simulate(ex, controller, engine="step")
    diff = float(np.max(np.abs(fast_run.command_current_a - ref_run.command_current_a)))
    t_fast = best_of(lambda: simulate(ex, controller), 7)
    t_ref = best_of(lambda: simulate(ex, controller, engine="step"), 3)
    t_noop_ref = best_of(lambda: simulate(ex, Noop(), engine="step"), 3)
    t_noop_lean = best_of(lambda: simulate(ex, Noop(), engine="lean"), 3)
    rtf = ex.duration_s / t_fast
    rows += [
        (f"PSO-FNN closed loop 10 s ({fast_run.engine} engine)", t_fast * 1e3, "ms", "", None),
        ("  real-time factor", rtf, "x", ">=", PSOFNN_TARGET_RTF),
        ("  same controller, engine='step' (reference)", t_ref * 1e3, "ms", "", None),
        ("  speed-up over engine='step'", t_ref / t_fast, "x", "", None),
        ("  max |current - reference current|", diff, "A", "<=", 1e-12),
        ("do-nothing controller, engine='step'", t_noop_ref * 1e3, "ms", "", None),
        ("do-nothing controller, engine='lean'", t_noop_lean * 1e3, "ms", "", None),
        ("  PSO-FNN / do-nothing (lean)", t_fast / t_noop_lean, "x", "", None),
    ]

    print(f"{'benchmark':48s} {'measured':>12s}  {'target':<12s} status")
    missed = 0
    for name, value, unit, cmp, target in rows:
        if target is None:
            print(f"{name:48s} {value:9.3g} {unit:3s}")
            continue
        ok = value <= target if cmp == "<=" else value >= target
        missed += not ok
        print(f"{name:48s} {value:9.3g} {unit:3s} {cmp} {target:g} {unit:<6s} "
              f"{'ok' if ok else 'MISSED'}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
