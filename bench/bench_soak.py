"""The real-time soak (issue 11): 10 minutes at 1 kHz with recording, printed beside targets.

Runs the graph of ``scenario.launch.yaml`` through the project's launcher, one process per
node, the way the docs recommend for real time (``mreseat launch scenario.launch.yaml
time_mode:=realtime prewarm_levels:=true scheduling:=realtime``: levels discretised before
the run, SCHED_FIFO loop nodes, niced recorder and excitation), PSO-FNN on the Bell-412 +
noise floor, recorded, for ``--duration-s`` wall seconds (default 600). The recorder logs
reception wall times (``log_time:=wall``, the one difference from the shipped launch file,
which it is generated from), so the bag holds both the messages' own stamps and when the
recorder got them. While it runs, this process samples every ``--sample-s`` (2 s) the
resident memory of each node process (``VmRSS`` of ``/proc/<pid>/status``; the launcher's
children) and the load average, and prints a progress line every ``--progress-s`` (30 s).

Reported, with the targets and why (``pass`` empty where a figure only describes the run):

* **deadline misses** of the plant (its summary JSON: steps taken more than one period
  late), per 10 000 steps; target <= 100 (1 %, issue 5's bound, as in ``bench_graph.py``);
  and the loop's own view of silence: the longest runs of plant ticks without a measured
  current / command / floor sample (``longest_gap_ticks_*``) and ``silences_*``; target:
  below the plant's ``silence_periods`` (50 ticks) and no silence, i.e. a healthy run never
  crosses the fault threshold;
* **heartbeat gaps**: per node, the largest gap between its consecutive ``/diagnostics``
  messages in the bag while the loop ran, by their stamps (the sender's clock) and by their
  reception; target: below :data:`HEARTBEAT_GAP_MAX_PERIODS` x the node's
  ``diagnostics_period_s`` (read from its ``config/*.yaml``): 1.5 s at the shipped 1 s, so
  one missing heartbeat (a 2-period gap) is caught, while a heartbeat late by less than half
  a period (timer and scheduling delays under load are tens of ms) is not;
  and the number of ``/diagnostics`` statuses that were not OK while the loop ran (target 0:
  a healthy run stays OK);
* the largest gap between consecutive ``/suspension/state`` stamps (target: one period;
  more is a state missing from the bag) and between their receptions (no target: the
  recorder is niced and off the loop's path; the controller's 20 ms stale-input watchdog and
  the plant's silence rule judge the loop);
* **messages lost** in the bag: the plant's steps against the recorded states (target 0),
  and against the recorded commands and measured currents (target 0 lost; the bag holds a
  few more, the fail-safe 0 A after the last step, printed as "after the last step");
* **memory** per node process: RSS at the first sample while stepping, at the last one, and
  the least-squares slope over the second half of the run (start-up allocations and the
  level pre-warm excluded) in MiB per minute; target: below
  :data:`MEMORY_SLOPE_MAX_MIB_PER_MIN` (0.5 MiB/min) for each node. A leak of one small
  Python object per step (a float kept in a list: 32 bytes) at 1 kHz grows 1.8 MiB/min, one
  message-sized object per step 9 MiB/min; 0.5 MiB/min is 5 MiB over 10 minutes, well
  above the sampling noise of a flat process (the arena-sized steps of pymalloc, 256 KiB,
  give slopes below 0.1 MiB/min over 5 minutes), so such a leak fails and flat passes;
* the load average (1 min) during the run (mean, max) and the steal time: the machine's
  other work, without which the figures cannot be read.

Exit status 1 when a target is missed. ``--json`` prints one strict JSON document (the
result rows) on standard output.

    .venv/bin/python bench/bench_soak.py [--duration-s 600] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import json
import math
import os
import random
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.machine import cpu_times, steal_share  # noqa: E402
from bench.result_table import ResultTable  # noqa: E402
from mreseat_core.strict_json import strict_json  # noqa: E402

LAUNCH = ROOT / "ros_ws" / "src" / "mreseat" / "launch" / "scenario.launch.yaml"
CONFIG = ROOT / "ros_ws" / "src" / "mreseat" / "config"
NODE_CONFIGS = {"plant": "plant.yaml", "controller": "controller_psofnn.yaml",
                "coil_driver": "coil_driver.yaml", "excitation": "excitation.yaml",
                "recorder": "recorder.yaml"}
"""Each node's parameter file (its ``diagnostics_period_s``)."""

MEMORY_SLOPE_MAX_MIB_PER_MIN = 0.5
"""Target: RSS growth over the run's second half [MiB/min] (module docstring: why)."""
HEARTBEAT_GAP_MAX_PERIODS = 1.5
"""Target: the largest gap between a node's ``/diagnostics``, in its periods."""
SILENCE_PERIODS = 50
"""The plant's ``silence_periods`` default: a run of this many ticks without a message is a
fault (``mreseat.plant_loop.silence``)."""
DEADLINE_MISSES_MAX_PER_10000 = 100.0
"""Target: the plant's deadline misses per 10 000 steps (issue 5, ``bench_graph.py``)."""
DT_S = 0.001
"""The plant period at the shipped 1 kHz [s]."""
_NODE_MODULE = re.compile(r"mreseat\.nodes\.(\w+)_node")


def launch_file(tmp: Path, recorder_priority: int = 0) -> Path:
    """``scenario.launch.yaml`` with the recorder logging reception wall times; with
    ``recorder_priority`` > 0 also the recorder at that SCHED_FIFO priority and nice 0
    instead of the scheduling file's (an experiment: ``--recorder-priority``)."""
    entities = yaml.safe_load(LAUNCH.read_text())
    for entity in entities["launch"]:
        node = entity.get("node") if isinstance(entity, dict) else None
        if node and node.get("exec") == "recorder":
            params = node.setdefault("param", [])
            params.append({"name": "log_time", "value": "wall"})
            if recorder_priority > 0:  # after the scheduling file: these win
                params += [{"name": "thread_priority", "value": recorder_priority},
                           {"name": "nice", "value": 0}]
    path = tmp / "soak.launch.yaml"
    path.write_text(yaml.safe_dump(entities, sort_keys=False))
    return path


def diagnostics_periods() -> dict[str, float]:
    """``{node: diagnostics_period_s}`` from the shipped parameter files."""
    out = {}
    for node, name in NODE_CONFIGS.items():
        params = yaml.safe_load((CONFIG / name).read_text())["/**"]["ros__parameters"]
        out[node] = float(params["diagnostics_period_s"])
    return out


# -- the processes ----------------------------------------------------------------------------
def node_pids(launcher_pid: int) -> dict[str, int]:
    """``{node name: pid}`` of the launcher's child processes that run a node module."""
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            if ppid != launcher_pid:
                continue
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except (OSError, ValueError, IndexError):
            continue  # gone meanwhile
        if match := _NODE_MODULE.search(cmdline):
            out[match.group(1)] = int(entry.name)
    return out


def rss_mib(pid: int) -> float | None:
    """Resident memory of ``pid`` [MiB] (``VmRSS``), None when it is gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        return None
    return None


def slope_per_min(times_s: list[float], values: list[float]) -> float:
    """Least-squares slope of ``values`` over ``times_s`` [unit per minute]; NaN if < 3."""
    n = len(times_s)
    if n < 3:
        return math.nan
    mean_t, mean_v = sum(times_s) / n, sum(values) / n
    var = sum((t - mean_t) ** 2 for t in times_s)
    if var <= 0.0:
        return math.nan
    cov = sum((t - mean_t) * (v - mean_v) for t, v in zip(times_s, values, strict=True))
    return 60.0 * cov / var


class LaunchOutput:
    """The launcher's standard error, read by a thread: kept, and the run's start and end
    noted (monotonic times of the plant's 'stepping' and 'run complete' lines)."""

    def __init__(self, stream: Any) -> None:
        self.lines: list[str] = []
        self.start_s: float | None = None
        self.end_s: float | None = None
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def _read(self, stream: Any) -> None:
        for line in stream:
            self.lines.append(line)
            if self.start_s is None and "stepping (realtime)" in line:
                self.start_s = time.monotonic()
            if self.end_s is None and "[plant]" in line and "run complete" in line:
                self.end_s = time.monotonic()

    def join(self) -> None:
        self._thread.join(timeout=10)


# -- the bag ----------------------------------------------------------------------------------
def _largest_gap_s(times_ns: list[int]) -> float:
    return max((b - a for a, b in itertools.pairwise(times_ns)), default=0) * 1e-9


def read_bag(path: Path) -> dict[str, Any]:
    """Counts, stamp and reception gaps of the states, and each node's heartbeats."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    from mreseat.recording.stamps import STAMP

    counts: dict[str, int] = {}
    state_stamps: list[int] = []
    state_received: list[int] = []
    diag: dict[str, list[tuple[int, int, int]]] = {}
    """``{node: [(stamp ns, received ns, level)]}``"""
    values: dict[str, dict[str, str]] = {}
    """``{node: the key-values of its last status while the loop ran}``"""
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn in reader.connections:
            counts[conn.topic] = int(conn.msgcount)
        state = [c for c in reader.connections if c.topic == "/suspension/state"]
        for _, log_ns, raw in reader.messages(connections=state):
            sec, nanosec = STAMP.unpack_from(raw, 4)  # the header stamp comes first
            state_stamps.append(sec * 1_000_000_000 + nanosec)
            state_received.append(log_ns)
        diagnostics = [c for c in reader.connections if c.topic == "/diagnostics"]
        for conn, log_ns, raw in reader.messages(connections=diagnostics):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            for status in msg.status:
                node = status.name.lstrip("/")
                diag.setdefault(node, []).append((stamp_ns, log_ns, int(status.level)))
                if not state_received or log_ns <= state_received[-1]:
                    values[node] = {kv.key: kv.value for kv in status.values}
    run_from = state_received[0] if state_received else 0
    run_to = state_received[-1] if state_received else 0
    heartbeats = {}
    for node, beats in diag.items():
        # from the node's start to the loop's last step: not the stop, when nodes close
        beats = sorted(b for b in beats if b[1] <= run_to)
        during = [b for b in beats if b[1] >= run_from]
        heartbeats[node] = {
            "messages": len(beats),
            "gap_stamp_s": _largest_gap_s([b[0] for b in beats]),
            "gap_received_s": _largest_gap_s(sorted(b[1] for b in beats)),
            "not_ok": sum(1 for b in during if b[2] != 0),
        }
    return {"counts": counts, "states": len(state_stamps),
            "state_gap_stamp_s": _largest_gap_s(state_stamps),
            "state_gap_received_s": _largest_gap_s(state_received),
            "heartbeats": heartbeats, "values": values}


# -- the run ----------------------------------------------------------------------------------
def say(text: str) -> None:
    """A progress line on standard error."""
    print(f"[bench_soak] {text}", file=sys.stderr, flush=True)


def soak(tmp: Path, args: argparse.Namespace) -> dict[str, Any]:
    """One launch, sampled while it runs; the plant summary, the samples, the launcher."""
    summary_path = tmp / "plant.json"
    launch_args = {"time_mode": "realtime", "prewarm_levels": "true",
                   "scheduling": args.scheduling, "controller": args.controller,
                   "profile": "bell412-noise", "duration_s": args.duration_s,
                   "bag_dir": tmp, "bag_name": "soak", "summary_path": summary_path}
    cmd = [sys.executable, "-m", "mreseat", "launch",
           str(launch_file(tmp, args.recorder_priority)),
           *(f"{k}:={v}" for k, v in launch_args.items()),
           "--json", "--timeout-s", str(args.duration_s + 300)]
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               ROS_DOMAIN_ID=str(args.domain_id or random.SystemRandom().randint(1, 200)))
    say(f"{args.duration_s:g} s real time: {' '.join(cmd[3:])}")
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    out = LaunchOutput(proc.stderr)
    stdout: list[str] = []
    reader = threading.Thread(target=lambda: stdout.extend(proc.stdout or []), daemon=True)
    reader.start()
    samples: list[tuple[float, dict[str, float], float]] = []
    """``(monotonic s, {node: RSS MiB}, load average 1 min)``"""
    pids: dict[str, int] = {}
    cpu_before = cpu_times()
    next_progress = time.monotonic() + args.progress_s
    try:
        while proc.poll() is None:
            now = time.monotonic()
            pids.update(node_pids(proc.pid))
            rss = {name: r for name, pid in pids.items() if (r := rss_mib(pid)) is not None}
            samples.append((now, rss, os.getloadavg()[0]))
            if now >= next_progress:
                next_progress += args.progress_s
                ran = 0.0 if out.start_s is None else now - out.start_s
                memory = ", ".join(f"{k} {v:.1f}" for k, v in sorted(rss.items()))
                say(f"{ran:5.0f} / {args.duration_s:g} s stepping; load {samples[-1][2]:.2f};"
                    f" RSS MiB: {memory}")
            with_sleep = args.sample_s - (time.monotonic() - now)
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(timeout=max(with_sleep, 0.0))
    except BaseException:
        proc.terminate()  # the launcher stops its graph (SIGTERM: actuation first)
        proc.wait(timeout=60)
        raise
    steal = steal_share(cpu_before, cpu_times())
    out.join()
    reader.join(timeout=10)
    launch: dict[str, Any] = next(
        (json.loads(x) for x in reversed(stdout) if x.startswith("{")), {})
    if proc.returncode != 0 or not summary_path.is_file():
        print("".join(out.lines[-60:]), file=sys.stderr)
        say(f"the launch ended with status {proc.returncode} ({launch.get('stop_reason')})")
    plant = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
    return {"plant": plant, "launch": launch, "samples": samples, "steal": steal,
            "start_s": out.start_s, "end_s": out.end_s, "returncode": proc.returncode,
            "bag": tmp / "soak"}


def memory_rows(run: dict[str, Any]) -> list[tuple[str, float, float, float]]:
    """``(node, first MiB, last MiB, slope MiB/min over the second half)`` per node."""
    start, end = run["start_s"], run["end_s"]
    if start is None:
        return []
    if end is None:
        end = run["samples"][-1][0]
    stepping = [s for s in run["samples"] if start <= s[0] <= end]
    half = start + (end - start) / 2
    rows = []
    for node in sorted({n for s in stepping for n in s[1]}):
        series = [(t, rss[node]) for t, rss, _ in stepping if node in rss]
        late = [(t, v) for t, v in series if t >= half]
        slope = slope_per_min([t for t, _ in late], [v for _, v in late])
        rows.append((node, series[0][1], series[-1][1], slope))
    return rows


def report(run: dict[str, Any], args: argparse.Namespace) -> ResultTable:
    """The figures of one soak beside their targets."""
    table = ResultTable()
    row = table.row
    p = run["plant"]
    steps = int(p.get("steps", 0))
    target_steps = round(args.duration_s / DT_S)
    row("launch exit status", run["returncode"], "status", "0", run["returncode"] == 0)
    row("steps at 1 kHz (run sustained)", steps, "steps", f">= {target_steps - 1}",
        steps >= target_steps - 1)
    row("plant status at the end", 0 if p.get("level") == "ok" else 1, "not ok", "0",
        p.get("level") == "ok")
    misses = float(p.get("deadline_misses_per_10000", math.nan))
    row("deadline misses of the plant", float(p.get("deadline_misses", math.nan)), "steps",
        "-", None)
    row("deadline misses per 10000 steps", misses, "steps",
        f"<= {DEADLINE_MISSES_MAX_PER_10000:g}", misses <= DEADLINE_MISSES_MAX_PER_10000)
    row("plant step lateness p99", 1e3 * float(p.get("step_lateness_p99_s", math.nan)), "ms",
        "-", None)
    row("plant step lateness max", 1e3 * float(p.get("step_lateness_max_s", math.nan)), "ms",
        "-", None)
    for what in ("current", "command", "floor"):
        ticks = int(p.get(f"longest_gap_ticks_{what}", -1))
        row(f"longest run of plant ticks without a {what}", ticks, "ticks",
            f"< {SILENCE_PERIODS}", 0 <= ticks < SILENCE_PERIODS)
    for node in ("coil_driver", "controller", "excitation"):
        n = int(p.get(f"silences_{node}", -1))
        row(f"silences of the {node} seen by the plant", n, "faults", "0", n == 0)
    for q in ("p50", "p99", "max"):
        row(f"sensor-to-command {q}", 1e3 * float(p.get(f"command_latency_{q}_s", math.nan)),
            "ms", "-", None)

    bag = read_bag(run["bag"]) if (run["bag"] / "metadata.yaml").is_file() else None
    if bag is None:
        row("bag written", 0, "bags", "1", False)
    else:
        counts = bag["counts"]
        row("states lost in the bag (steps - recorded)", max(0, steps - bag["states"]), "msgs",
            "0", bag["states"] >= steps)
        row("states recorded beyond the steps (the end-of-run marker, c276ab2)",
            max(0, bag["states"] - steps), "msgs", "-", None)
        replies = int(p.get("replies", steps))
        for topic, expected in (("/coil/current_cmd", steps), ("/coil/current", replies)):
            got = counts.get(topic, 0)
            row(f"{topic} lost in the bag", max(0, expected - got), "msgs", "0", got >= expected)
            row(f"{topic} after the last step (fail-safe 0 A)", max(0, got - expected), "msgs",
                "-", None)
        gap = bag["state_gap_stamp_s"]
        row("largest gap between /suspension/state stamps", 1e3 * gap, "ms",
            f"{1e3 * DT_S:g}", abs(gap - DT_S) < 1e-6)
        row("largest gap between /suspension/state receptions (recorder)",
            1e3 * bag["state_gap_received_s"], "ms", "-", None)
        periods = diagnostics_periods()
        for node in sorted(bag["heartbeats"]):
            beat = bag["heartbeats"][node]
            bound = HEARTBEAT_GAP_MAX_PERIODS * periods.get(node, math.nan)
            row(f"heartbeat gap of {node} (/diagnostics stamps)", beat["gap_stamp_s"], "s",
                f"<= {bound:g}", beat["gap_stamp_s"] <= bound)
            row(f"heartbeat gap of {node} (/diagnostics receptions)", beat["gap_received_s"],
                "s", f"<= {bound:g}", beat["gap_received_s"] <= bound)
            row(f"/diagnostics of {node} not OK while the loop ran", beat["not_ok"], "msgs",
                "0", beat["not_ok"] == 0)
        driver = bag["values"].get("coil_driver", {})
        row("coil driver in real-time mode (its watchdog on)", int("watchdog_trips" in driver),
            "yes", "-", None)
        for node, key in (("controller", "stale_input_trips"), ("coil_driver", "watchdog_trips")):
            if key in bag["values"].get(node, {}):
                trips = int(bag["values"][node][key])
                row(f"{key} of the {node} while the loop ran (fail-safe in a healthy run)",
                    trips, "trips", "0", trips == 0)
        missing = sorted(set(periods) - set(bag["heartbeats"]))
        row("nodes without /diagnostics in the bag", len(missing), "nodes", "0", not missing)
    for node, first, last, slope in memory_rows(run):
        row(f"RSS of {node}: first sample while stepping", first, "MiB", "-", None)
        row(f"RSS of {node}: last sample while stepping", last, "MiB", "-", None)
        row(f"RSS of {node}: slope over the second half", slope, "MiB/min",
            f"< {MEMORY_SLOPE_MAX_MIB_PER_MIN:g}", slope < MEMORY_SLOPE_MAX_MIB_PER_MIN)
    loads = [s[2] for s in run["samples"]
             if run["start_s"] is not None and s[0] >= run["start_s"]]
    if loads:
        row("load average (1 min) while stepping: mean", sum(loads) / len(loads), "procs", "-",
            None)
        row("load average (1 min) while stepping: max", max(loads), "procs", "-", None)
    row("steal time during the run", 100 * run["steal"], "%", "-", None)
    return table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration-s", type=float, default=600.0,
                        help="wall seconds at 1 kHz (issue 11: 10 minutes)")
    parser.add_argument("--controller", default="psofnn")
    parser.add_argument("--scheduling", default="realtime",
                        help="the launch argument (docs: realtime for separate processes)")
    parser.add_argument("--recorder-priority", type=int, default=0,
                        help="experiment: the recorder at this SCHED_FIFO priority instead of "
                        "the scheduling file's (0 = as shipped)")
    parser.add_argument("--sample-s", type=float, default=2.0, help="RSS sampling period")
    parser.add_argument("--progress-s", type=float, default=30.0)
    parser.add_argument("--domain-id", type=int, default=0, help="0 = random")
    parser.add_argument("--keep", type=Path, default=None,
                        help="keep the bag, the summaries and the RSS samples here")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    if args.keep is not None:
        args.keep.mkdir(parents=True, exist_ok=True)
        run = soak(args.keep, args)
        table = report(run, args)
        (args.keep / "samples.json").write_text(strict_json(  # t from the loop's start
            [[t - (run["start_s"] or 0.0), rss, load] for t, rss, load in run["samples"]]))
    else:
        with tempfile.TemporaryDirectory(prefix="bench_soak_") as tmpdir:
            run = soak(Path(tmpdir), args)
            table = report(run, args)
    if args.json:
        print(strict_json(table.rows))  # NaN -> null (the table's own JSON keeps NaN)
        return 0 if table.passed() else 1
    return table.report(as_json=False)


if __name__ == "__main__":
    raise SystemExit(main())
