"""Speed targets of the ch. 5 controllers (issue 4, "Benchmarks"); exits 1 on a miss.

    .venv/bin/python bench/bench_control.py

* FNN evaluation: at most 10 us per control step (one call of the fast kernel,
  ``MamdaniFnn.fast_raw``, and the clamp), beside the same kernel with its learning step
  (``MamdaniFnn.fast_raw_learn``), the same pruned rule tables walked by a loop instead of
  the generated straight-line code (what the kernel would be without code generation), the
  layer-by-layer reference (``MamdaniFnn.raw_output``) and the numpy batch path on one
  sample (``batch_command``), all in the same run;
* PSO-FNN controller per step on a 10 s stream of measurements (learning on, estimator
  prewarmed): ``command`` + ``finish_step`` (the controller node's split step) and ``step``;
* PSO-FLC training: 50 particles, the thesis's 0.1 s window at 1 kHz, 30 iterations,
  vectorised across particles: at most 1 s (plant level table warm; the cold first call is
  printed too);
* PSO-FNN closed loop (learning on, bell412-noise, 10 s at 1 kHz, ``simulate`` default
  engine): at least 100x real time, beside the same controller on the per-step reference
  engine (``engine="step"``: a ``Measurement`` and a ``step()`` call per sample) and a
  do-nothing controller on both loops, in the same run; the largest current difference to
  the reference run is printed (it must be 0 to 1e-12, ``tests/test_fast_closed_loop.py``).

Small matrix products are timed with one BLAS thread (``OPENBLAS_NUM_THREADS=1``, set
below before numpy is imported). Times are the best of several repeats of wall time; with
``--cpu`` the thread's CPU time instead (steadier on a loaded machine). The plant's level
cache is warm (the first run of a process also discretises every level it visits).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import math
import sys
import time
from collections.abc import Callable

import numpy as np

FNN_TARGET_US = 10.0
TRAINING_TARGET_S = 1.0
PSOFNN_TARGET_RTF = 100.0

CLOCK: Callable[[], float] = time.perf_counter


def best_of(fn: Callable[[], object], repeats: int = 5) -> float:
    """Best time [s] of ``repeats`` calls (wall time, or CPU time with ``--cpu``)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = CLOCK()
        fn()
        best = min(best, CLOCK() - t0)
    return best


class Noop:
    """Do-nothing controller (constant 0.3 A): the floor set by the simulation loop."""

    name = "noop"

    def reset(self) -> None:
        """Stateless."""

    def step(self, measurement: object, dt_s: float) -> float:
        """Always 0.3 A."""
        return 0.3


def loop_kernel(fnn: object) -> Callable[[float, float], float]:
    """The fast kernel's algorithm without code generation: the same nearest sets and pruned
    rule tables, walked by loops (for the comparison row; ``O^5`` only)."""
    from mreseat_control.fnn.network import MamdaniFnn
    from mreseat_control.fnn.parameters import N_SETS, OUTPUT_CENTRES
    from mreseat_control.fnn.rules import candidate_rules

    assert isinstance(fnn, MamdaniFnn)
    sets = fnn.sets
    weights = fnn.weights
    tables = [tuple(enumerate(candidate_rules(n, m))) for n in range(N_SETS)
              for m in range(N_SETS)]
    ca, cb, ka, kb = sets.centres_a, sets.centres_b, sets.k_a, sets.k_b
    first_a, first_b = ca[0], cb[0]
    inv_a, inv_b = sets.inv_spacing_a, sets.inv_spacing_b
    exp = math.exp

    def evaluate(x1: float, x2: float) -> float:
        pos = (x1 - first_a) * inv_a
        n_star = 0 if pos <= 0.5 else (6 if pos >= 5.5 else int(pos + 0.5))
        pos = (x2 - first_b) * inv_b
        m_star = 0 if pos <= 0.5 else (6 if pos >= 5.5 else int(pos + 0.5))
        ea = [(x1 - c) * (x1 - c) * ka for c in ca]
        eb = [(x2 - c) * (x2 - c) * kb for c in cb]
        num = 0.0
        den = 0.0
        for k, group in tables[7 * n_star + m_star]:
            e = math.inf
            for n, m in group:
                a = ea[n]
                b = eb[m]
                if b > a:
                    a = b
                if a < e:
                    e = a
            o = exp(-e)
            num += weights[k] * o * OUTPUT_CENTRES[k]
            den += o
        return num / den

    return evaluate


def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks; 0 when every target is met."""
    global CLOCK
    args = sys.argv[1:] if argv is None else argv
    if "--cpu" in args:
        CLOCK = time.thread_time

    from mreseat_control.fnn.batch import batch_command
    from mreseat_control.fnn.network import MamdaniFnn
    from mreseat_control.limits import limit_current
    from mreseat_control.pso import PsoOptions
    from mreseat_control.psofnn.controller import PsoFnnController
    from mreseat_control.psofnn.training import TrainingOptions, train_psofnn
    from mreseat_core.interfaces import Measurement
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
    kernel = MamdaniFnn().fast_raw()

    def run_fnn() -> None:
        for a, v in zip(a4, vr, strict=True):
            limit_current(kernel(a, v))

    us = best_of(run_fnn) / n * 1e6
    learning = MamdaniFnn().fast_raw_learn(0.1)

    def run_learning() -> None:
        for a, v in zip(a4, vr, strict=True):
            learning(a, v, 0.5)

    us_learning = best_of(run_learning) / n * 1e6
    loop = loop_kernel(MamdaniFnn())

    def run_loop() -> None:
        for a, v in zip(a4, vr, strict=True):
            loop(a, v)

    us_loop = best_of(run_loop) / n * 1e6
    bare = MamdaniFnn().fast_raw()

    def run_bare() -> None:
        for a, v in zip(a4, vr, strict=True):
            bare(a, v)

    us_bare = best_of(run_bare) / n * 1e6
    reference = MamdaniFnn().raw_output

    def run_reference() -> None:
        for a, v in zip(a4[:2000], vr[:2000], strict=True):
            reference(a, v)

    us_ref = best_of(run_reference, 3) / 2000 * 1e6

    def run_numpy() -> None:
        for a, v in zip(a4[:2000], vr[:2000], strict=True):
            batch_command(a, v, 3.181, 0.1459)

    us_np = best_of(run_numpy, 3) / 2000 * 1e6
    rows += [
        ("FNN step (fast kernel + clamp)", us, "us", "<=", FNN_TARGET_US),
        ("  fast kernel + learning (offline path)", us_learning, "us", "", None),
        ("  the kernel's rule tables by loops (no codegen)", us_loop, "us", "", None),
        ("  ratio loops / generated kernel", us_loop / us_bare, "x", "", None),
        ("  reference, layer by layer (all 49 rules)", us_ref, "us", "", None),
        ("  numpy batch path, one sample", us_np, "us", "", None),
    ]

    # --- PSO-FNN controller per step ----------------------------------------------------
    dt = 1e-3
    steps = 10000
    controller = PsoFnnController(best_current_map=best_current_map())
    floor = make_excitation("bell412-noise", steps * dt, 1000.0, 0).accel_m_per_s2.tolist()
    alpha = controller.params.fnn.alpha_m_per_s2
    beta = controller.params.fnn.beta_m_per_s
    stream = [Measurement(i * dt, a, 0.0, f, 0.0, 0.0, v, 0.0, 0.0) for i, (f, a, v) in
              enumerate(zip(floor, rng.normal(0.0, 0.5 * alpha, steps).tolist(),
                            rng.normal(0.0, 0.5 * beta, steps).tolist(), strict=True))]
    controller.prewarm(dt)

    def run_split() -> None:
        controller.reset()
        command = controller.command
        finish = controller.finish_step
        for m in stream:
            command(m, dt)
            finish()

    def run_step() -> None:
        controller.reset()
        step = controller.step
        for m in stream:
            step(m, dt)

    rows += [
        ("PSO-FNN command + finish_step (node path)", best_of(run_split, 7) / steps * 1e6,
         "us", "", None),
        ("PSO-FNN step", best_of(run_step, 7) / steps * 1e6, "us", "", None),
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

    clock = "CPU time" if CLOCK is time.thread_time else "wall time"
    print(f"{'benchmark (' + clock + ')':48s} {'measured':>12s}  {'target':<12s} status")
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
