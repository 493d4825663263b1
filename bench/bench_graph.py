"""Benchmarks of the ROS 2 node graph (issue 5), printed beside their targets.

Runs the full graph of ``scenario.launch.yaml`` (excitation, plant, controller, simulated
coil driver, recorder) through ``mreseat launch`` and reads the plant's JSON run summary and
the recorded bag:

1. lock-step throughput, simulated seconds per wall second, one process per node (with the
   default scheduling and with ``scheduling:=pinned``, side by side) and all nodes in one
   process (targets >= 1.5x and >= 5x real time);
2. recorder: messages lost in the graph runs (target 0), messages per second, bag size per
   simulated minute, and a stress test (a publisher at 2, 5, 10 and 20 kmsg/s into a recorder
   process: messages lost, target 0);
3. real time at 1 kHz (wall clock, level pre-warm), one process and separate processes,
   each with the default scheduling and with ``scheduling:=realtime`` (SCHED_FIFO loop,
   niced recorder), and one process with ``realtime_pacing:=busy`` (the plant ticked from
   the executor's loop, polled without sleeping; one CPU kept busy; not offered for
   separate processes, where a busy plant process takes one of this VM's two CPUs from the
   four others): sensor-to-command latency p50/p99/max (state published -> command
   delivered; target p99 <= 0.6 ms), the round trip to the measured current (p50/p99/max),
   deadline misses per 10 000 steps (target <= 100, i.e. 1 %), CPU per node, over
   ``--realtime-s`` seconds (default 60 s).

Every run also reports the *steal time* during it: the share of the VM's CPU time the host
gave to other guests (``/proc/stat``), without which a latency figure on a shared machine
cannot be read. Each run uses its own random ROS_DOMAIN_ID on localhost. Exit status 1 when
a target is missed. ``--json`` prints one JSON document (rows with value, target and pass)
on stdout.

    .venv/bin/python bench/bench_graph.py [--quick] [--controller psofnn] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.machine import cpu_times, steal_share  # noqa: E402
from bench.result_table import ResultTable  # noqa: E402
from mreseat.bags import bag_info  # noqa: E402

LAUNCH = ROOT / "ros_ws" / "src" / "mreseat" / "launch" / "scenario.launch.yaml"


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 200))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


def _run(tmp: Path, name: str, args: dict[str, Any], *, single: bool,
         timeout_s: float) -> dict[str, Any]:
    """One launch; returns the plant summary, the launcher summary, the bag info, steal."""
    summary_path = tmp / f"{name}.json"
    cmd = [sys.executable, "-m", "mreseat", "launch", str(LAUNCH),
           *(f"{k}:={v}" for k, v in {**args, "bag_dir": tmp, "bag_name": name,
                                       "summary_path": summary_path}.items()),
           "--json", "--timeout-s", str(timeout_s)]
    if single:
        cmd.append("--single-process")
    print(f"[bench_graph] {name}: {' '.join(f'{k}:={v}' for k, v in args.items())}"
          f"{' (one process)' if single else ''}", file=sys.stderr)
    start = time.monotonic()
    cpu_before = cpu_times()
    proc = subprocess.run(cmd, cwd=ROOT, env=_env(), capture_output=True, text=True,
                          timeout=timeout_s + 60, check=False)
    steal = steal_share(cpu_before, cpu_times())
    launch = next((json.loads(x) for x in reversed(proc.stdout.splitlines())
                   if x.startswith("{")), {})
    if proc.returncode != 0 or not summary_path.is_file():
        print(proc.stderr[-3000:], file=sys.stderr)
        msg = f"benchmark run {name} failed (exit {proc.returncode})"
        raise SystemExit(msg)
    plant = json.loads(summary_path.read_text())
    info = bag_info(tmp / name) if (tmp / name / "metadata.yaml").is_file() else {}
    print(f"[bench_graph] {name}: done in {time.monotonic() - start:.1f} s", file=sys.stderr)
    return {"plant": plant, "launch": launch, "bag": info, "bag_path": tmp / name,
            "steal": steal}


def _steady_cpu(launch: dict[str, Any], wall_s: float) -> dict[str, float]:
    """CPU cores used per process over the last ``wall_s / 2`` seconds before the run ended.

    Computed from the launcher's 0.25 s CPU samples, so imports and level pre-warming at
    start-up are excluded.
    """
    samples = launch.get("cpu_samples", [])
    if len(samples) < 3:
        return {}
    end_t, end = samples[-2]  # the last sample may be taken while processes stop
    start_t, start = min(samples, key=lambda s: abs(s[0] - (end_t - wall_s / 2)))
    if end_t <= start_t:
        return {}
    return {k: (end[k] - start.get(k, 0.0)) / (end_t - start_t) for k in end}


def _recorder_stress(tmp: Path, rate_hz: float, seconds: float) -> tuple[int, int, float]:
    """Publish ``suspension/state`` at ``rate_hz`` to a recorder process; count what it wrote.

    Returns (published, recorded, achieved publish rate [msg/s]).
    """
    import signal

    import rclpy
    from rclpy.qos import QoSProfile
    from trajectory_msgs.msg import JointTrajectory

    from mreseat_msgs_py.conversions import SuspensionState, state_to_msg
    from mreseat_msgs_py.qos import qos_profile
    from mreseat_msgs_py.topics import SUSPENSION_STATE

    env = _env()
    name = f"stress_{int(rate_hz)}"
    rec = subprocess.Popen(
        [sys.executable, "-m", "mreseat.nodes.recorder_node", "--ros-args",
         "-p", f"output_dir:={tmp}", "-p", f"bag_name:={name}",
         "-p", "topics:=['suspension/state']", "-p", "diagnostics_period_s:=0.0"],
        cwd=ROOT, env=env, start_new_session=True, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env["ROS_DOMAIN_ID"]))
    try:
        node = rclpy.create_node("stress_publisher", context=context)
        pub = node.create_publisher(JointTrajectory, SUSPENSION_STATE.name,
                                    qos_profile(SUSPENSION_STATE) or QoSProfile(depth=100))
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)
        msg = state_to_msg(SuspensionState(0, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, 0.0))
        n = round(rate_hz * seconds)
        start = time.monotonic()
        for k in range(n):
            target = start + k / rate_hz
            delay = target - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            state_to_msg(SuspensionState(k * 1_000_000, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4,
                                         0.0), msg)
            pub.publish(msg)
        achieved = n / (time.monotonic() - start)
        time.sleep(1.0)
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
        os.killpg(rec.pid, signal.SIGINT)
        rec.wait(timeout=30)
    recorded = bag_info(tmp / name)["topics"]["/suspension/state"]["count"]
    return n, recorded, achieved


def _bag_bytes(path: Path) -> int:
    return sum(f.stat().st_size for f in path.iterdir() if f.is_file())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--controller", default="psofnn")
    parser.add_argument("--lockstep-s", type=float, default=20.0,
                        help="simulated seconds of each lock-step run")
    parser.add_argument("--realtime-s", type=float, default=60.0,
                        help="wall seconds of each real-time run (issue 5: 60 s)")
    parser.add_argument("--quick", action="store_true", help="5 s lock-step, 10 s real time")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    lock_s = 5.0 if args.quick else args.lockstep_s
    rt_s = 10.0 if args.quick else args.realtime_s
    table = ResultTable()
    row = table.row

    # Level pre-warm: every current level of the plant is discretised before the run (the
    # same matrices, computed up front), so PSO-FNN's continuously varying current does not
    # put matrix exponentials into the timed loop.
    base = {"controller": args.controller, "profile": "bell412-noise", "duration_s": lock_s,
            "prewarm_levels": "true"}
    with tempfile.TemporaryDirectory(prefix="bench_graph_") as tmpdir:
        tmp = Path(tmpdir)
        multi = _run(tmp, "lock_multi", base, single=False, timeout_s=600)
        pinned = _run(tmp, "lock_multi_pinned", {**base, "scheduling": "pinned"},
                      single=False, timeout_s=600)
        single = _run(tmp, "lock_single", base, single=True, timeout_s=600)

        def speed_of(run: dict[str, Any]) -> float:
            return float(run["plant"]["simulated_s"] / run["plant"]["wall_s"])

        for label, run, target in (("separate processes", multi, 1.5),
                                   ("separate processes, scheduling:=pinned", pinned, 1.5),
                                   ("one process", single, 5.0)):
            speed = speed_of(run)
            row(f"lock-step sim s per wall s, {label}", speed, "x", f">= {target}",
                speed >= target)
            row(f"lock-step steal time during the run, {label}", 100 * run["steal"], "%",
                "-", None)
        row("lock-step speed ratio pinned / default, separate processes",
            speed_of(pinned) / speed_of(multi), "x", "-", None)
        row("lock-step speed ratio one process / separate", speed_of(single) / speed_of(multi),
            "x", "-", None)
        # recorder: nothing lost, rate, size
        for label, run in (("separate processes", multi), ("one process", single)):
            steps = run["plant"]["steps"]
            counts = {t: v["count"] for t, v in run["bag"]["topics"].items()}
            # one state (+ the end-of-run marker), command and current per step; the 0 A
            # commands and currents after the last step are extra, not a loss
            lost = sum(max(0, steps - n) for n in (
                counts["/suspension/state"] - 1, counts["/coil/current_cmd"],
                counts["/coil/current"]))
            row(f"recorder messages lost, {label}", lost, "msgs", "0", lost == 0)
            total = run["bag"]["message_count"]
            row(f"recorder messages per wall s, {label}", total / run["plant"]["wall_s"],
                "msg/s", "-", None)
        for rate in (2000.0, 5000.0, 10000.0, 20000.0):
            sent, got, achieved = _recorder_stress(tmp, rate, 2.0 if args.quick else 5.0)
            row(f"recorder stress at {achieved:.0f} msg/s (separate process): lost", sent - got,
                "msgs", "0", sent == got)
        size = _bag_bytes(multi["bag_path"])
        row("bag size per simulated minute", size / multi["plant"]["simulated_s"] * 60 / 2**20,
            "MiB/min", "-", None)
        speed = multi["plant"]["simulated_s"] / multi["plant"]["wall_s"]
        for node, cores in sorted(_steady_cpu(multi["launch"], multi["plant"]["wall_s"]).items()):
            row(f"lock-step CPU per simulated s, separate processes, {node}", cores / speed,
                "s/s", "-", None)
        # real time at 1 kHz
        rt_args = {**base, "duration_s": rt_s, "time_mode": "realtime"}
        for label, single_process, scheduling, pacing in (
                ("one process", True, "default", "thread"),
                ("one process, scheduling:=realtime", True, "realtime", "thread"),
                ("one process, realtime_pacing:=busy", True, "default", "busy"),
                ("separate processes", False, "default", "thread"),
                ("separate processes, scheduling:=realtime", False, "realtime", "thread")):
            run = _run(tmp, f"rt_{'single' if single_process else 'multi'}_{scheduling}_"
                            f"{pacing}",
                       {**rt_args, "scheduling": scheduling, "realtime_pacing": pacing},
                       single=single_process, timeout_s=rt_s + 180)
            p = run["plant"]
            row(f"real-time steal time during the run, {label}", 100 * run["steal"], "%",
                "-", None)
            row(f"real-time sensor-to-command p50, {label}",
                p["command_latency_p50_s"] * 1e3, "ms", "-", None)
            row(f"real-time sensor-to-command p99, {label}",
                p["command_latency_p99_s"] * 1e3, "ms", "<= 0.6",
                p["command_latency_p99_s"] <= 0.6e-3)
            row(f"real-time sensor-to-command max, {label}",
                p["command_latency_max_s"] * 1e3, "ms", "-", None)
            for q in ("p50", "p99", "max"):
                row(f"real-time round trip to the measured current {q}, {label}",
                    p[f"latency_{q}_s"] * 1e3, "ms", "-", None)
            row(f"real-time deadline misses per 10000 steps, {label}",
                p["deadline_misses_per_10000"], "steps", "<= 100",
                p["deadline_misses_per_10000"] <= 100)
            row(f"real-time held currents per 10000 steps, {label}",
                1e4 * p["held_currents"] / p["steps"], "steps", "-", None)
            row(f"real-time sustained, {label}", p["wall_s"], "s", f">= {rt_s:g}",
                p["steps"] >= round(rt_s * 1000) - 1)
            for node, cores in sorted(_steady_cpu(run["launch"], p["wall_s"]).items()):
                row(f"real-time CPU, {label}, {node}", cores, "cores", "-", None)
    return table.report(as_json=args.json)


if __name__ == "__main__":
    raise SystemExit(main())
