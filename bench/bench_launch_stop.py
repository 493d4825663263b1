"""Ctrl-C -> 0 A for a whole graph under ``mreseat launch`` (issue 11), beside its target.

``--stops`` launches (default 5) of ``scenario.launch.yaml time_mode:=realtime
coil_model:=lag controller:=passive controller_options:={current_a: 1.5}`` (the coil
commanded all the time; its topics remapped), each in its own random ROS_DOMAIN_ID on
localhost; once the measured current has settled, the launcher alone gets SIGINT (a
terminal's Ctrl-C). Its stop deactivates the controller, then the coil driver through their
lifecycle services, then signals the processes (:mod:`mreseat.launcher.lifecycle_plan`).
Printed:

- the time from the SIGINT to the first 0 A measured current the driver *published* (its
  DDS source timestamp: both ends on the host's CLOCK_REALTIME; this process's own delay in
  taking 1 kHz messages off its queue is not in it), p50 / max; target max <= 50 ms;
- the launcher's ``deactivated_s`` (from the start of its stop to the controller's and to
  the driver's answer to ``deactivate``), max, and how many stops fell back to the signals
  (``lifecycle_note``; target 0);
- with ``--signals-only``, the same graph stopped without the lifecycle stage (the nodes
  started stand-alone: ``autostart`` is not turned off, no deactivation), for comparison.

The single driver's SIGINT -> 0 A and the command-loss times are bench/bench_failsafe.py's.
Exit status 1 when a target is missed; ``--json`` prints the rows as one JSON list.

    .venv/bin/python bench/bench_launch_stop.py [--stops 5] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.machine import cpu_times, steal_share  # noqa: E402
from bench.result_table import ResultTable  # noqa: E402

CMD_TOPIC = "/bench_ls/setpoint_a"
CUR_TOPIC = "/bench_ls/current_a"
TARGET_S = 0.050
"""Issue 11: 0 A within 50 ms of Ctrl-C."""


class Listener:
    """The measured current with its DDS source timestamp (SingleThreadedExecutor: it passes
    the message info)."""

    def __init__(self, domain: int) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from std_msgs.msg import Float64

        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("bench_launch_stop", context=self.ctx)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.currents: list[float] = []
        self.sources_ns: list[int] = []
        qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
        self.node.create_subscription(Float64, CUR_TOPIC, self._on_current, qos)

    def _on_current(self, msg: Any, info: Any) -> None:
        self.currents.append(msg.data)
        self.sources_ns.append(int(info["source_timestamp"]))

    def spin(self, duration_s: float) -> None:
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.005)

    def close(self) -> None:
        from rclpy.utilities import try_shutdown

        self.executor.shutdown()
        self.node.destroy_node()
        try_shutdown(context=self.ctx)


def _kill(proc: subprocess.Popen[str]) -> None:
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            break
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=10)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


def _one_stop(current_a: float, signals_only: bool) -> tuple[float | None, dict[str, Any]]:
    """One launch SIGINTed at ``current_a``: (signal -> first 0 A published [s], summary)."""
    domain = random.SystemRandom().randint(1, 200)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("ROS_LOCALHOST_ONLY", None)
    if signals_only:  # the lifecycle stage off: the launcher manages nothing
        env["MRESEAT_LAUNCH_NO_LIFECYCLE"] = "1"
    cmd = [sys.executable, "-m", "mreseat", "launch",
           str(ROOT / "ros_ws" / "src" / "mreseat" / "launch" / "scenario.launch.yaml"),
           "time_mode:=realtime", "coil_model:=lag", "controller:=passive",
           f"controller_options:={{current_a: {current_a}}}", "duration_s:=600",
           "record:=false", f"coil_command_topic:={CMD_TOPIC}",
           f"coil_current_topic:={CUR_TOPIC}", "--json", "--timeout-s", "300"]
    launcher = subprocess.Popen(cmd, env=env, cwd=ROOT, start_new_session=True, text=True,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    listener = Listener(domain)
    try:
        deadline = time.monotonic() + 240.0
        while time.monotonic() < deadline:
            listener.spin(0.05)
            recent = listener.currents[-300:]
            if len(recent) == 300 and min(recent) > 0.9 * current_a:
                break
        else:
            msg = "the graph did not reach its current within 240 s"
            raise RuntimeError(msg)
        listener.spin(0.3)
        start = len(listener.currents)
        t_sig_ns = time.time_ns()
        launcher.send_signal(signal.SIGINT)
        # take everything queued (a loaded host delays this process, not the timestamps)
        end = time.monotonic() + 60.0
        seen = -1
        while time.monotonic() < end and (launcher.poll() is None
                                          or seen != len(listener.currents)):
            seen = len(listener.currents)
            listener.spin(0.3)
        zeros = [listener.sources_ns[i] for i in range(start, len(listener.currents))
                 if listener.currents[i] == 0.0]
        out, _ = launcher.communicate(timeout=60)
        summary = json.loads([line for line in out.splitlines() if line.startswith("{")][-1])
        return (1e-9 * (zeros[0] - t_sig_ns) if zeros else None), summary
    finally:
        listener.close()
        _kill(launcher)


def _quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, round(q * len(ordered) + 0.5) - 1))]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--stops", type=int, default=5)
    parser.add_argument("--current-a", type=float, default=1.5)
    parser.add_argument("--signals-only", action="store_true",
                        help="also measure the stop without the lifecycle stage")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    table = ResultTable()
    row = table.row
    for signals_only in (False, True) if args.signals_only else (False,):
        times: list[float] = []
        deactivated: list[float] = []
        fallbacks = 0
        before = cpu_times()
        for _ in range(args.stops):
            to_zero_s, summary = _one_stop(args.current_a, signals_only)
            if to_zero_s is not None:
                times.append(to_zero_s)
            deactivated.extend(summary.get("deactivated_s", {}).values())
            fallbacks += bool(summary.get("lifecycle_note"))
        how = "signals only" if signals_only else "lifecycle, then signals"
        label = f"launch Ctrl-C -> 0 A published ({how}), lag coil from {args.current_a:g} A"
        row(f"{label}: stops reaching 0 A", len(times), "stops", f"{args.stops}",
            len(times) == args.stops)
        if times:
            row(f"{label}: p50", 1e3 * _quantile(times, 0.5), "ms", "-", None)
            row(f"{label}: max", 1e3 * max(times), "ms", f"<= {1e3 * TARGET_S:g}",
                max(times) <= TARGET_S)
        if not signals_only:
            if deactivated:
                row(f"{label}: deactivate answered (controller, driver), max",
                    1e3 * max(deactivated), "ms", "-", None)
            row(f"{label}: stops that fell back to the signals", fallbacks, "stops", "0",
                fallbacks == 0)
        row(f"{label}: steal time", 100 * steal_share(before, cpu_times()), "%", "-", None)
    row("load average (1 min) at the end: other work on this machine", os.getloadavg()[0],
        "procs", "-", None)
    return table.report(as_json=args.json)


if __name__ == "__main__":
    raise SystemExit(main())
