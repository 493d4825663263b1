"""Where the real-time tail comes from: the graph in one process, timed callback by callback.

Runs ``scenario.launch.yaml`` with ``--single-process`` and ``time_mode:=realtime`` in this
process (PSO-FNN, Bell-412 + noise, level pre-warm, recorder on; ``--pacing`` busy by
default), wrapping the callbacks that run in the loop's thread with ``time.perf_counter``
(~1 us each). Prints, per callback, how often it ran and its p50 / p99 / max duration; then
the plant's sensor-to-command series analysed by step index: the slowest 2 % of steps
counted by residue ``k mod 5``, ``mod 50`` and ``mod 100`` (a periodic cause, e.g. a
refresh every 50 steps, shows as one dominant residue) and how many of them come in bursts
(>= 5 in a 100-step block: an outside cause). The wrappers lengthen the loop a little, so
compare runs of this tool with each other, not with ``bench_graph.py``.

    .venv/bin/python bench/profile_realtime.py [--duration-s 15] [--pacing busy]
        [--controller psofnn] [launch args name:=value ...]
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import io
import os
import random
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.call_timing import time_calls  # noqa: E402

LAUNCH = ROOT / "ros_ws" / "src" / "mreseat" / "launch" / "scenario.launch.yaml"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration-s", type=float, default=15.0)
    parser.add_argument("--pacing", default="busy", choices=("busy", "thread", "timer"))
    parser.add_argument("--controller", default="psofnn")
    parser.add_argument("launch_args", nargs="*", help="more launch arguments (name:=value)")
    args = parser.parse_args(argv)
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 200)))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    from mreseat.cli import main as cli_main
    from mreseat.nodes import (
        coil_driver_node,
        controller_node,
        excitation_node,
        plant_node,
        recorder_node,
    )
    from mreseat.runtime.graph_node import GraphNode

    durations: dict[str, list[float]] = collections.defaultdict(list)
    for owner, name, label in (
            (plant_node.PlantNode, "_on_tick", "plant tick (steps + state publish)"),
            (plant_node.PlantNode, "_on_floor_now", "plant floor chunk"),
            (plant_node.PlantNode, "_on_watchdog", "plant watchdog"),
            (controller_node.ControllerNode, "_on_state", "controller state -> command"),
            (coil_driver_node.CoilDriverNode, "_on_command", "coil driver command"),
            (recorder_node.RecorderNode, "_write", "recorder write"),
            (excitation_node.ExcitationNode, "_on_timer", "excitation timer"),
            (GraphNode, "publish_diagnostics", "diagnostics (any node)")):
        time_calls(owner, name, label, durations)
    plants: list[Any] = []
    init = plant_node.PlantNode.__init__

    def keep(self: Any, *a: Any, **k: Any) -> None:
        init(self, *a, **k)
        plants.append(self)

    plant_node.PlantNode.__init__ = keep  # type: ignore[method-assign]
    with tempfile.TemporaryDirectory(prefix="profile_realtime_") as tmpdir:
        launch_args = {"controller": args.controller, "profile": "bell412-noise",
                       "duration_s": args.duration_s, "prewarm_levels": "true",
                       "time_mode": "realtime", "realtime_pacing": args.pacing,
                       "bag_dir": tmpdir, "bag_name": "bag"}
        with contextlib.redirect_stdout(io.StringIO()):
            code = cli_main(["launch", str(LAUNCH),
                             *(f"{k}:={v}" for k, v in launch_args.items()),
                             *args.launch_args, "--single-process"])
    if code != 0 or not plants:
        print(f"ERROR: the profiled run failed (exit {code})", file=sys.stderr)
        return 1
    plant = plants[0]
    print(f"{args.duration_s:g} s real time, pacing {args.pacing}, {args.controller}; "
          "callback durations [us]:")
    for label, values in durations.items():
        a = 1e6 * np.asarray(values)
        print(f"  {label:<36} n={a.size:7d}  p50 {np.percentile(a, 50):7.1f}  "
              f"p99 {np.percentile(a, 99):7.1f}  max {a.max():8.1f}")
    lat = 1e3 * np.asarray(plant.loop.commands.latencies_s)
    late = 1e3 * np.asarray(plant.loop.pacer.lateness_s)
    print(f"sensor-to-command: n={lat.size}  p50 {np.percentile(lat, 50):.3f}  "
          f"p99 {np.percentile(lat, 99):.3f}  max {lat.max():.2f} ms; step lateness p99 "
          f"{np.percentile(late, 99):.3f} ms")
    k = np.arange(lat.size)
    slow = k[lat > np.percentile(lat, 98)]
    for m in (5, 50, 100):
        counts = np.bincount(slow % m, minlength=m)
        top = np.argsort(counts)[::-1][:3]
        print(f"  slowest 2 % ({slow.size} steps) by k mod {m:<3}: top residues "
              + ", ".join(f"{int(r)}: {int(counts[r])}" for r in top))
    blocks = np.bincount(slow // 100, minlength=lat.size // 100 + 1)
    print(f"  in bursts (>= 5 in a 100-step block): "
          f"{blocks[blocks >= 5].sum() / max(1, slow.size):.0%} of them")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
