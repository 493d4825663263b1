"""Speed of the offline simulation core (10 s at 1 kHz), measured side by side in one run.

Targets (issue 4, this 2-core machine):
  passive 10 s at 1 kHz             <= 5 ms per run   (scipy.signal.dlsim is the reference)
  skyhook closed loop               >= 500x real time

Also printed (no target), all measured in the same run: the ratio to dlsim on the same
discretised system, the skyhook on the per-step loops (``engine="step"``, the reference
with a ``Measurement`` per sample, and ``engine="lean"``, what ``auto`` gives a generic
controller with an ideal coil) and their ratios to the switching engine, the per-call
cost of the stepper the ROS plant node uses (``PlantStepper.step``) and of its recursion
alone (``PlantStepper.advance``, what the step engine calls per sample), and a 50-plant
batch over the 0.1 s PSO window.

Small matrix products are timed with one BLAS thread (``OPENBLAS_NUM_THREADS=1``, set
below before numpy is imported): a multi-threaded BLAS is slower for the 12x12 products
here. Times are the best of several repeats.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys
import time
from collections.abc import Callable

import numpy as np
import scipy.signal

from mreseat_control.passive import PassiveController
from mreseat_control.skyhook import SkyhookController
from mreseat_plant.excitation import make_excitation
from mreseat_plant.simulation import (
    PlantStepper,
    SimulationConfig,
    default_plant_for,
    simulate,
    simulate_batch,
)

PASSIVE_TARGET_S = 5e-3
SKYHOOK_TARGET_RTF = 500.0


def best_time(func: Callable[[], object], repeats: int) -> float:
    """Best wall time [s] of ``repeats`` calls after one warm-up call."""
    func()
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> int:
    """Run the benchmarks; 0 when every target is met."""
    duration, fs = 10.0, 1000.0
    exc = make_excitation("bell412-noise", duration, fs, seed=0)
    cfg = SimulationConfig()
    plant = default_plant_for(cfg, 1.0 / fs)
    level = plant.level_at(0.0, cfg.mre_freq_hz)
    inputs = exc.inputs()
    pairs = np.hstack([inputs[:-1], inputs[1:]])
    dsys = (level.phi, np.hstack([level.gamma0, level.gamma1]), np.eye(plant.n_state),
            np.zeros((plant.n_state, 4)), plant.dt_s)

    t_passive = best_time(lambda: simulate(exc, PassiveController(0.0), cfg), 40)
    t_dlsim = best_time(lambda: scipy.signal.dlsim(dsys, pairs, x0=np.zeros(12)), 3)
    t_sky = best_time(lambda: simulate(exc, SkyhookController(), cfg), 25)
    t_sky_step = best_time(lambda: simulate(exc, SkyhookController(), cfg, engine="step"), 2)
    t_sky_lean = best_time(lambda: simulate(exc, SkyhookController(), cfg, engine="lean"), 2)

    stepper = PlantStepper(plant, cfg)
    samples = exc.samples()[:2000]

    def run_stepper() -> None:
        stepper.reset()
        for sample in samples:
            stepper.step(sample, 1.0)

    t_stepper = best_time(run_stepper, 3) / len(samples)
    floor = [(sample.displacement_m, sample.velocity_m_per_s) for sample in samples]

    def run_advance() -> None:
        stepper.reset()
        advance = stepper.advance
        for x0, v0 in floor:
            advance(x0, v0, 1.0)

    t_advance = best_time(run_advance, 3) / len(samples)
    window = exc.head(100)
    commands = np.random.default_rng(0).uniform(0.0, 2.0, size=(50, window.n_samples))
    t_batch = best_time(lambda: simulate_batch(window, commands, cfg), 5)

    passive_ok = t_passive <= PASSIVE_TARGET_S
    sky_rtf = duration / t_sky
    sky_ok = sky_rtf >= SKYHOOK_TARGET_RTF
    rows = [
        ("passive 0 A, 10 s @ 1 kHz", f"{t_passive * 1e3:8.2f} ms",
         f"<= {PASSIVE_TARGET_S * 1e3:g} ms", "ok" if passive_ok else "MISSED"),
        ("scipy.signal.dlsim, same system", f"{t_dlsim * 1e3:8.2f} ms", "(reference)", ""),
        ("  ratio dlsim / passive", f"{t_dlsim / t_passive:8.1f} x", "", ""),
        ("  passive real-time factor", f"{duration / t_passive:8.0f} x", "", ""),
        ("  passive if dlsim took 44 ms", f"{t_passive * 44e-3 / t_dlsim * 1e3:8.2f} ms",
         "(load-scaled)", ""),
        ("skyhook closed loop (switching)", f"{t_sky * 1e3:8.2f} ms", "", ""),
        ("  skyhook real-time factor", f"{sky_rtf:8.0f} x", f">= {SKYHOOK_TARGET_RTF:g} x",
         "ok" if sky_ok else "MISSED"),
        ("skyhook, step engine (reference)", f"{t_sky_step * 1e3:8.1f} ms",
         f"({duration / t_sky_step:.0f}x real time)", ""),
        ("  ratio step / switching", f"{t_sky_step / t_sky:8.1f} x", "", ""),
        ("skyhook, lean engine (per-step)", f"{t_sky_lean * 1e3:8.1f} ms",
         f"({duration / t_sky_lean:.0f}x real time)", ""),
        ("  ratio step / lean", f"{t_sky_step / t_sky_lean:8.1f} x", "", ""),
        ("PlantStepper.step (ROS node path)", f"{t_stepper * 1e6:8.1f} us", "per call", ""),
        ("PlantStepper.advance (step engine)", f"{t_advance * 1e6:8.1f} us", "per call", ""),
        ("batch 50 plants x 0.1 s", f"{t_batch * 1e3:8.2f} ms", "(PSO window)", ""),
    ]
    print(f"{'case':36} {'measured':>12}  {'target':<14} status")
    for case, value, target, status in rows:
        print(f"{case:36} {value:>12}  {target:<14} {status}")
    return 0 if passive_ok and sky_ok else 1


if __name__ == "__main__":
    sys.exit(main())
