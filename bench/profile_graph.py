"""Where a lock-step step goes: the graph in one process with timers on its callbacks.

Runs ``scenario.launch.yaml`` with ``--single-process`` in this process, wrapping the
per-step callbacks (plant ``_on_current``, controller ``_on_state``, coil driver
``_on_command``, recorder ``_write``), ``PlantStepper.step``, the controller's ``step`` and
``Publisher.publish`` with ``time.perf_counter`` (nested: the plant's callback contains its
stepper and its publish). Prints microseconds per step for each, beside the wall time per
step; the rest is the executor's take/dispatch and DDS. The wrappers add ~1 us per call.
Unlike cProfile, which inflates pure-Python code several times, this keeps the proportions.

    .venv/bin/python bench/profile_graph.py [--duration-s 5] [--controller psofnn] [--json]
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import io
import json
import os
import random
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.call_timing import time_calls  # noqa: E402

LAUNCH = ROOT / "ros_ws" / "src" / "mreseat" / "launch" / "scenario.launch.yaml"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--controller", default="psofnn")
    parser.add_argument("--duration-s", type=float, default=5.0,
                        help="simulated seconds of the lock-step run")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 200)))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    import rclpy.publisher

    from mreseat.cli import main as cli_main
    from mreseat.nodes import coil_driver_node, controller_node, plant_node, recorder_node
    from mreseat_control.registry import make_controller
    from mreseat_plant.simulation.stepper import PlantStepper

    controller_cls = type(make_controller(args.controller))
    split = all(hasattr(controller_cls, name) for name in ("command", "finish_step"))
    controller_methods = (
        ((controller_cls, "command", "  controller: command()"),
         (controller_cls, "finish_step", "  controller: finish_step()"))
        if split else ((controller_cls, "step", "  controller: step()"),)
    )
    durations: dict[str, list[float]] = collections.defaultdict(list)
    wrapped = (
        (plant_node.PlantNode, "_on_current", "plant callback (all of it)"),
        (PlantStepper, "step", "  plant: PlantStepper.step"),
        (plant_node, "state_cdr_from_outputs", "  plant: serialize the state"),
        (controller_node.ControllerNode, "_on_state", "controller callback (all of it)"),
        (controller_node, "measurement_from_state_cdr", "  controller: parse the state"),
        *controller_methods,
        (coil_driver_node.CoilDriverNode, "_on_command", "coil driver callback"),
        (recorder_node.RecorderNode, "_write", "recorder callback"),
        (rclpy.publisher.Publisher, "publish", "publish (inside the callbacks)"),
    )
    for owner, name, label in wrapped:
        time_calls(owner, name, label, durations)
    with tempfile.TemporaryDirectory(prefix="profile_graph_") as tmpdir:
        summary_path = Path(tmpdir) / "plant.json"
        launch_args = {"controller": args.controller, "profile": "bell412-noise",
                       "duration_s": args.duration_s, "prewarm_levels": "true",
                       "bag_dir": tmpdir, "bag_name": "bag", "summary_path": summary_path}
        with contextlib.redirect_stdout(io.StringIO()):
            code = cli_main(["launch", str(LAUNCH), *(f"{k}:={v}" for k, v in
                                                      launch_args.items()),
                             "--single-process", "--json"])
        if code != 0 or not summary_path.is_file():
            print(f"ERROR: the profiled run failed (exit {code})", file=sys.stderr)
            return 1
        plant = json.loads(summary_path.read_text())
    steps = plant["steps"]
    rows = {"wall per step": 1e6 * plant["wall_s"] / steps}
    rows.update({label: 1e6 * sum(durations[label]) / steps for _, _, label in wrapped})
    calls = {label: len(values) for label, values in durations.items()}
    if args.json:
        print(json.dumps({"steps": steps, "speed_x": plant["simulated_s"] / plant["wall_s"],
                          "us_per_step": rows, "calls": dict(calls)}))
    else:
        print(f"{steps} steps, {plant['simulated_s'] / plant['wall_s']:.2f}x real time "
              f"(timers included), microseconds per step:")
        for label, value in rows.items():
            per_call = f"  ({calls[label]} calls)" if label in calls else ""
            print(f"  {label:<34} {value:8.1f}{per_call}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
