"""Speed of the per-step semi-active limit (issue 13, part 1); exits 1 on a miss.

    .venv/bin/python bench/bench_limit.py [--json]

* the whole solver, ``semi_active_limit`` with its defaults (starts 0 A, best constant,
  stiffness switching, the 50-segment optimum by adjoint gradients; 25 screening iterations
  each, 300 in all) on bell412-noise, seed 0, 10 s at 1 kHz (10 000 steps = 10 000
  variables), cache off: **target under 60 s wall time**; its CPU time, the time of the
  default starts alone, iterations, forward+adjoint passes, the achieved Wk aw (re-simulated
  by the engine) against passive 0 A, and the gradient-check error;
* the 50-segment start both ways: by adjoint gradients (``segments``, the default) and the
  old :func:`~mreseat_control.bound.offline_bound` by finite differences (``bound``), time
  and value;
* one forward + adjoint pass on that record (best of 5), beside the same pass with the
  time-varying recursion as a plain Python loop of 13 x 13 matrix-vector products
  (``scan_blocks_loop``) instead of the chunked scan: the measurement behind the choice.

Small matrix products run with one BLAS thread (set below before numpy is imported). The
machine's load average and steal share are printed beside the figures: on a shared host
the wall time says as much about the neighbours as about the code.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bench.machine import cpu_times, steal_share
from bench.result_table import ResultTable

LIMIT_TARGET_S = 60.0


def best_of(fn: Callable[[], object], repeats: int = 5) -> tuple[float, float]:
    """Best wall and best CPU time [s] of ``repeats`` calls."""
    wall = cpu = float("inf")
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def main(argv: list[str] | None = None) -> int:
    """Run the measurements and print the table."""
    import numpy as np

    from mreseat_control.bound import TrajectoryController
    from mreseat_control.optimal import semi_active_limit
    from mreseat_control.optimal.adjoint import adjoint
    from mreseat_control.optimal.forward import forward
    from mreseat_control.optimal.objective import Objective
    from mreseat_control.optimal.problem import RecordProblem
    from mreseat_control.optimal.scan import scan_blocks, scan_blocks_loop
    from mreseat_control.optimal.starts import START_NAMES, start_commands
    from mreseat_control.passive import PassiveController
    from mreseat_plant.excitation.profiles import make_excitation
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.run import simulate

    args = sys.argv[1:] if argv is None else argv
    as_json = "--json" in args
    table = ResultTable()
    ex = make_excitation("bell412-noise", 10.0, 1000.0, 0)
    cfg = SimulationConfig()
    problem = RecordProblem.build(ex, cfg, None, 2.0)  # warms the plant's level table
    segment = problem.segment(0, problem.n_steps, problem.z0, problem.initial_current_a)
    obj = Objective("aw", ex.fs_hz)
    past = obj.start(problem.head0_m_s2)
    applied = np.random.default_rng(0).uniform(0.0, 2.0, problem.n_steps)

    def one_pass(scan: Callable[..., object] = scan_blocks) -> None:
        tape = forward(segment, applied, scan=scan)  # type: ignore[arg-type]
        _, gh, gm = obj.value_and_grad(past, tape.head_m_s2, tape.mean_current_a)
        adjoint(segment, tape, gh, gm, scan=scan)  # type: ignore[arg-type]

    wall, cpu = best_of(one_pass)
    table.row("forward+adjoint pass, 10 000 steps (wall)", wall * 1e3, "ms", "-", None)
    table.row("forward+adjoint pass, 10 000 steps (CPU)", cpu * 1e3, "ms", "-", None)
    loop_cpu = best_of(lambda: one_pass(scan_blocks_loop), 3)[1]
    table.row("the same pass, recursion as a plain loop (CPU)", loop_cpu * 1e3, "ms", "-",
              None)

    c0 = time.process_time()
    t0 = time.perf_counter()
    start_commands(START_NAMES, ex, cfg, 2.0)
    table.row("default starts alone (wall)", time.perf_counter() - t0, "s", "-", None)
    table.row("default starts alone (CPU)", time.process_time() - c0, "s", "-", None)
    for name in ("segments", "bound"):
        c0 = time.process_time()
        commands = start_commands([name], ex, cfg, 2.0)[name]
        spent = time.process_time() - c0
        aw = compute_metrics(simulate(ex, TrajectoryController(commands), cfg)).head_aw_m_s2
        table.row(f"start {name!r} (CPU)", spent, "s", "-", None)
        table.row(f"start {name!r} Wk aw", aw, "m/s^2", "-", None)

    before = cpu_times()
    load = os.getloadavg()[0]
    c0 = time.process_time()
    t0 = time.perf_counter()
    limit = semi_active_limit(ex, cfg, cache=False)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    steal = steal_share(before, cpu_times())
    passive = compute_metrics(simulate(ex, PassiveController(0.0), cfg)).head_aw_m_s2
    table.row("limit, bell412-noise 10 s (wall)", wall, "s", f"< {LIMIT_TARGET_S:g}",
              wall < LIMIT_TARGET_S)
    table.row("limit, bell412-noise 10 s (CPU)", cpu, "s", "-", None)
    table.row("limit iterations", limit.iterations, "-", "-", None)
    table.row("limit forward+adjoint passes", limit.evaluations, "-", "-", None)
    table.row("limit Wk aw (re-simulated)", limit.value, "m/s^2", "-", None)
    table.row("passive 0 A Wk aw", passive, "m/s^2", "-", None)
    table.row("limit reduction vs passive 0 A", 100.0 * (passive - limit.value) / passive, "%",
              "-", None)
    table.row("surrogate - re-simulated", limit.surrogate_value - limit.value, "m/s^2", "-",
              None)
    table.row("gradient check rel. error", limit.gradient_check_rel_error, "-", "< 1e-5",
              limit.gradient_check_rel_error < 1e-5)
    table.row("load average (1 min) at start", load, "-", "-", None)
    table.row("steal share during the solve", 100.0 * steal, "%", "-", None)
    return table.report(as_json=as_json)


if __name__ == "__main__":
    sys.exit(main())
