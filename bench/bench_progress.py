"""What the plant's progress file costs its loop (issue 14), measured side by side.

The plant node rewrites its progress document (:mod:`mreseat.plant_loop.progress`) from a
4 Hz timer, never from the per-step path. Measured in one run:

1. direct timing, in this process: one progress write as the node makes it
   (``PlantLoop.progress()`` + ``ProgressWriter.write`` into a temporary directory), wall and CPU
   time per write (p50/p99/max over ``--writes``), beside one plant step
   (``PlantStepper.step``, the 1 kHz loop's physics) timed the same way; the write's CPU
   share of the plant at 4 writes a second (target <= 0.1 %), and the mean write against
   the 1 ms step period at 1 kHz (target <= 10 %: a write that lands in a step's window
   leaves it most of its budget);
2. lock-step graph runs (``scenario.launch.yaml``, one process, ``--graph-s`` simulated s),
   alternating without and with the progress file (``MRESEAT_LAUNCH_NO_PROGRESS=1``) for
   ``--pairs`` pairs: the plant's speed (simulated / wall s) with the file over the speed
   without (target >= 0.95; each pair side by side, the median ratio reported).

The graph runs use ``ROS_DOMAIN_ID`` when it is set, else a random domain, on localhost.
Exit status 1 when a target is missed; ``--json``: one JSON document of the rows.

    .venv/bin/python bench/bench_progress.py [--writes 2000] [--pairs 3] [--graph-s 10] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.result_table import ResultTable  # noqa: E402

LAUNCH = ROOT / "ros_ws" / "src" / "mreseat" / "launch" / "scenario.launch.yaml"


def _percentiles(values_s: list[float]) -> tuple[float, float, float]:
    ordered = sorted(values_s)
    p99 = ordered[min(len(ordered) - 1, round(0.99 * (len(ordered) - 1)))]
    return statistics.median(ordered), p99, ordered[-1]


def _direct(writes: int, tmp: Path) -> dict[str, tuple[float, float, float]]:
    """Wall and CPU seconds per progress write and per plant step (p50, p99, max)."""
    from mreseat.nodes.plant_parameters import PlantNodeParameters, build_stepper
    from mreseat.plant_loop.loop import PlantLoop
    from mreseat.plant_loop.progress import ProgressWriter
    from mreseat_plant.excitation.profiles import FloorSample

    params = PlantNodeParameters(duration_s=10.0)
    stepper = build_stepper(params)
    stepper.reset()
    loop = PlantLoop(stepper, params, publish=lambda *_: None, on_finish=lambda _: None,
                     report=lambda *_: None)
    loop.start()
    writer = ProgressWriter(tmp / "plant_progress.json")  # opened once, as the node does
    out: dict[str, tuple[float, float, float]] = {}
    step_wall, step_cpu, write_wall, write_cpu = [], [], [], []
    for k in range(writes):
        sample = FloorSample(k / params.rate_hz, 1e-3, 0.0, 0.1)
        w0, c0 = time.perf_counter(), time.thread_time()
        stepper.step(sample, 0.5)
        w1, c1 = time.perf_counter(), time.thread_time()
        loop.steps = loop.k_next = k + 1
        writer.write(loop.progress())
        w2, c2 = time.perf_counter(), time.thread_time()
        step_wall.append(w1 - w0)
        step_cpu.append(c1 - c0)
        write_wall.append(w2 - w1)
        write_cpu.append(c2 - c1)
    writer.close()
    out["write_wall"] = _percentiles(write_wall)
    out["write_cpu"] = _percentiles(write_cpu)
    out["step_wall"] = _percentiles(step_wall)
    out["step_cpu"] = _percentiles(step_cpu)
    out["write_cpu_mean"] = (statistics.fmean(write_cpu),) * 3
    return out


def _graph_speed(tmp: Path, name: str, graph_s: float, progress: bool) -> float:
    """One lock-step run in one process: the plant's simulated / wall seconds."""
    summary = tmp / f"{name}.json"
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 200)))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("MRESEAT_LAUNCH_NO_PROGRESS", None)
    if not progress:
        env["MRESEAT_LAUNCH_NO_PROGRESS"] = "1"
    cmd = [sys.executable, "-m", "mreseat", "launch", str(LAUNCH), "controller:=psofnn",
           f"duration_s:={graph_s}", "record:=false", f"summary_path:={summary}",
           "--single-process", "--json", "--timeout-s", "300"]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=360,
                          check=False)
    launch = next((json.loads(x) for x in reversed(proc.stdout.splitlines())
                   if x.startswith("{")), {})
    if proc.returncode != 0 or not summary.is_file():
        print(proc.stderr[-3000:], file=sys.stderr)
        msg = f"benchmark run {name} failed (exit {proc.returncode})"
        raise SystemExit(msg)
    if progress != (launch.get("progress") is not None):
        msg = f"run {name}: progress file {'missing' if progress else 'written'}"
        raise SystemExit(msg)
    plant = json.loads(summary.read_text())
    speed = float(plant["simulated_s"]) / float(plant["wall_s"])
    print(f"[bench_progress] {name}: {speed:.2f}x real time", file=sys.stderr)
    return speed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--writes", type=int, default=2000)
    parser.add_argument("--pairs", type=int, default=3, help="graph pairs (0: none)")
    parser.add_argument("--graph-s", type=float, default=10.0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    if args.writes < 10 or args.pairs < 0 or args.graph_s <= 0.0:
        parser.error(f"--writes {args.writes} (>= 10), --pairs {args.pairs} (>= 0), "
                     f"--graph-s {args.graph_s} (> 0) expected")
    table = ResultTable()
    with tempfile.TemporaryDirectory(prefix="bench_progress_") as tmp_name:
        tmp = Path(tmp_name)
        direct = _direct(args.writes, tmp)
        for key, label in (("write_wall", "progress write, wall"),
                           ("write_cpu", "progress write, CPU"),
                           ("step_wall", "plant step, wall"), ("step_cpu", "plant step, CPU")):
            p50, p99, worst = direct[key]
            table.row(f"{label} p50", p50 * 1e6, "us", "-", None)
            table.row(f"{label} p99", p99 * 1e6, "us", "-", None)
            table.row(f"{label} max", worst * 1e6, "us", "-", None)
        mean_cpu_s = direct["write_cpu_mean"][0]
        share = 4.0 * mean_cpu_s  # 4 writes per second of wall time
        table.row("progress CPU share of the plant at 4 Hz", 100 * share, "%", "<= 0.1",
                  share <= 1e-3)
        budget = mean_cpu_s / 1e-3
        table.row("mean write / 1 ms step period", 100 * budget, "%", "<= 10", budget <= 0.1)
        ratios: list[float] = []
        for pair in range(args.pairs):
            off = _graph_speed(tmp, f"off{pair}", args.graph_s, progress=False)
            on = _graph_speed(tmp, f"on{pair}", args.graph_s, progress=True)
            ratios.append(on / off)
            table.row(f"pair {pair}: lock-step speed without the file", off, "x", "-", None)
            table.row(f"pair {pair}: lock-step speed with the file", on, "x", "-", None)
        if ratios:
            ratio = statistics.median(ratios)
            table.row("lock-step speed with / without the file (median)", ratio, "-",
                      ">= 0.95", ratio >= 0.95)
    return table.report(as_json=args.json)


if __name__ == "__main__":
    sys.exit(main())
