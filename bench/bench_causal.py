"""Real-time budget of the causal model-based controllers: at most 100 us per control step.

    .venv/bin/python bench/bench_causal.py [--json] [--cpu]

Each controller (clipped-optimal, predictive, the learned policy ``imitation`` (the
clipped-optimal's estimator plus a 16-unit network), both inside the shock guard
(``shock-guard``, ``shock-guard-imitation``), and stiffness switching beside them as
the cheap reference) is fed the measurements of a recorded 2 s bell412-noise run (seed 0, the
controller's own closed loop) and ``step`` is timed over the whole stream: the mean and the
99th percentile of the per-call time [us], best mean of 3 repeats. Small matrix products run
on one BLAS thread (set below before numpy is imported). With ``--cpu`` the thread's CPU
time is used (steadier on a loaded machine). Exits 1 when a mean misses the target.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bench.result_table import ResultTable
from mreseat_control.registry import make_controller
from mreseat_core.interfaces import Measurement
from mreseat_plant.excitation.profiles import make_excitation
from mreseat_plant.simulation import simulate
from mreseat_plant.simulation.config import SimulationConfig

TARGET_US = 100.0
CONTROLLERS = ("clipped-optimal", "predictive", "imitation", "shock-guard", "shock-guard-imitation",
               "stiffness-switching")


def _stream(name: str) -> list[Measurement]:
    """The measurements the controller saw in its own 2 s closed-loop run."""
    seen: list[Measurement] = []
    inner = make_controller(name)

    class Recorder:
        def __init__(self) -> None:
            self.name = name

        def reset(self) -> None:
            inner.reset()

        def step(self, m: Measurement, dt_s: float) -> float:
            seen.append(m)
            return inner.step(m, dt_s)

    simulate(make_excitation("bell412-noise", 2.0, 1000.0, 0), Recorder(), SimulationConfig(),
             engine="step")
    return seen


def main(argv: list[str] | None = None) -> int:
    """Time every controller; print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--cpu", action="store_true", help="thread CPU time instead of wall")
    args = parser.parse_args(argv)
    clock = time.thread_time if args.cpu else time.perf_counter
    table = ResultTable()
    for name in CONTROLLERS:
        stream = _stream(name)
        controller = make_controller(name)
        best_mean = float("inf")
        p99 = float("nan")
        for _ in range(3):
            controller.reset()
            times = np.empty(len(stream))
            for i, m in enumerate(stream):
                t0 = clock()
                controller.step(m, 1e-3)
                times[i] = clock() - t0
            mean = float(times.mean())
            if mean < best_mean:
                best_mean = mean
                p99 = float(np.percentile(times, 99))
        table.row(f"{name} step, mean", best_mean * 1e6, "us", f"<= {TARGET_US:g}",
                  best_mean * 1e6 <= TARGET_US)
        table.row(f"{name} step, 99th percentile", p99 * 1e6, "us", "-", None)
    return table.report(as_json=args.json)


if __name__ == "__main__":
    sys.exit(main())
