"""Reduction of the Wk head aw against passive 0 A over seeds, for the causal controllers.

``python bench/causal_seeds.py --seeds 0-9 --controllers clipped-optimal predictive``
prints, per excitation and controller, the mean reduction [%] (negative = better) over the
seeds with its 95 % interval (Student t over the per-seed reductions, each against passive
0 A on the same seed), and whether the interval excludes zero. ``--set NAME.KEY=VALUE``
passes an option to a controller (tuning). Not a test and not a ``bench_*`` script (it
runs for minutes); docs/controllers.md quotes its output with the command line.
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

import numpy as np
import scipy.stats

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from mreseat_control.registry import make_controller
from mreseat_plant.excitation.profiles import (
    BELL412_AMPLITUDES_G,
    BELL412_FREQS_HZ,
    STANDARD_GRAVITY_M_PER_S2,
    FloorExcitation,
    harmonic,
    make_excitation,
    noise,
)
from mreseat_plant.simulation import simulate
from mreseat_plant.simulation.coil import CoilDriverParameters
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.metrics import compute_metrics

DETERMINISTIC = ("bell412", "bump", "sweep")


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def interval(values: list[float]) -> tuple[float, float, float]:
    """Mean and 95 % Student-t interval of ``values``."""
    arr = np.asarray(values, dtype=float)
    mean = float(arr.mean())
    if arr.size < 2:
        return mean, mean, mean
    half = float(scipy.stats.t.ppf(0.975, arr.size - 1) * arr.std(ddof=1) / np.sqrt(arr.size))
    return mean, mean - half, mean + half


def main(argv: list[str] | None = None) -> int:
    """Run the comparison and print one line per (excitation, controller)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9")
    parser.add_argument("--excitations", nargs="+", default=["bell412-noise", "noise", "bump"])
    parser.add_argument("--controllers", nargs="+",
                        default=["stiffness-switching", "clipped-optimal", "predictive"])
    parser.add_argument("--set", nargs="*", default=[], metavar="NAME.KEY=VALUE")
    parser.add_argument("--coil-tau", type=float, default=None, metavar="S")
    parser.add_argument("--rotor-scale", type=float, default=1.0,
                        help="bell412-noise with the Table 5.1 frequencies scaled (held out)")
    parser.add_argument("--amplitude-scale", type=float, default=1.0,
                        help="bell412-noise with the Table 5.1 amplitudes scaled (held out)")
    args = parser.parse_args(argv)
    options: dict[str, dict[str, object]] = {}
    for item in args.set:
        target, _, value = item.partition("=")
        name, _, key = target.partition(".")
        options.setdefault(name, {})[key] = ast.literal_eval(value)
    coil = (CoilDriverParameters(time_constant_s=args.coil_tau)
            if args.coil_tau is not None else None)
    config = SimulationConfig(coil=coil)
    seeds = _seeds(args.seeds)

    def excitation_of(exc: str, duration: float, seed: int) -> FloorExcitation:
        if exc == "bell412-noise" and (args.rotor_scale != 1.0 or args.amplitude_scale != 1.0):
            amps = (np.asarray(BELL412_AMPLITUDES_G) * STANDARD_GRAVITY_M_PER_S2
                    * args.amplitude_scale)
            return (harmonic(np.asarray(BELL412_FREQS_HZ) * args.rotor_scale, amps, duration,
                             1000.0) + noise(duration, 1000.0, seed))
        return make_excitation(exc, duration, 1000.0, seed)

    for exc in args.excitations:
        runs = [0] if exc in DETERMINISTIC else seeds
        duration = 2.0 if exc == "bump" else 10.0
        passive = {}
        for seed in runs:
            excitation = excitation_of(exc, duration, seed)
            passive[seed] = compute_metrics(
                simulate(excitation, make_controller("passive"), config)).head_aw_m_s2
        for name in args.controllers:
            reductions = []
            for seed in runs:
                excitation = excitation_of(exc, duration, seed)
                ctrl = make_controller(name, **options.get(name, {}))
                aw = compute_metrics(simulate(excitation, ctrl, config)).head_aw_m_s2
                reductions.append(100.0 * (aw - passive[seed]) / passive[seed])
            mean, lo, hi = interval(reductions)
            helps = "helps" if hi < 0.0 else ("worse" if lo > 0.0 else "no significant change")
            print(f"{exc:14s} {name:20s} {options.get(name, {})!s:40s} seeds {args.seeds:7s} "
                  f"mean {mean:+6.2f} % [{lo:+6.2f}, {hi:+6.2f}]  {helps}  "
                  f"worst {max(reductions):+6.2f} %", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
