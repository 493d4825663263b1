"""The coil driver's fail-safe timing (issue 11), printed beside its targets.

The simulated coil driver runs as its own process in real time at 1 kHz
(``python -m mreseat.nodes.coil_driver_node --ros-args -p time_mode:=realtime``, its topics
remapped), and this process commands it at 1 kHz and listens to its measured current:

1. **command loss -> 0 A**, ``--n`` injected losses (default 100) for each coil model
   (ideal; lag with the default 200 A/s slew): commands of ``--current-a`` (1 A) for
   ``--on-s`` (0.15 s), then none; the time from the *last command published* to the first
   0 A measured current *published by the driver* (its DDS source timestamp; both ends on
   the host's CLOCK_REALTIME, so the command's hop to the driver is in it, the way back
   and this process's own reception are not), p50 / p99 / max. Target: p99 <=
   ``command_timeout_s`` (20 ms) + the ramp, the ramp being its time at the slew limit
   rounded up to whole periods plus one period (the driver's documented bound,
   ``mreseat.nodes.coil_driver_node``): 21 ms ideal, 26 ms lag from 1 A. The same to the
   0 A *received* here (the way back included) is printed beside it, without a target.
   Every loss must count as one ``watchdog_trips`` in ``/diagnostics``; a pause of this
   process's own 1 kHz sending longer than ``timeout - 2 ms`` (it was not scheduled) may
   rightly trip once more, so the target is ``n`` to ``n +`` those pauses (printed).
2. **SIGINT -> 0 A**, ``--stops`` driver processes (default 10, lag model) each stopped by
   SIGINT while commanded at 1 A: the time from the signal to the first 0 A received, p50 /
   max; target max <= 50 ms (issue 11's Ctrl-C target for the whole graph). And the last
   current each published is 0 A (target: all).

The steal time during each part is printed too (``bench.machine``). Each driver process has
its own random ROS_DOMAIN_ID on localhost and its own session, and gets SIGINT, SIGTERM,
then SIGKILL at the end. Exit status 1 when a target is missed. ``--json`` prints the rows
(value, target, pass) as one JSON list.

    .venv/bin/python bench/bench_failsafe.py [--n 100] [--stops 10] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import math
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

CMD_TOPIC = "/bench_fs/setpoint_a"
CUR_TOPIC = "/bench_fs/current_a"
TIMEOUT_S = 0.02  # the driver's default command_timeout_s
DT_S = 0.001  # the driver's default rate_hz
SLEW_A_PER_S = 200.0  # the lag model's default slew
CONNECT_S = 30.0


def _driver(domain: int, model: str) -> subprocess.Popen[bytes]:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("ROS_LOCALHOST_ONLY", None)
    cmd = [sys.executable, "-m", "mreseat.nodes.coil_driver_node", "--ros-args",
           "-p", "time_mode:=realtime", "-p", f"model:={model}",
           "-p", "diagnostics_period_s:=0.2",
           "-r", f"coil/current_cmd:={CMD_TOPIC}", "-r", f"coil/current:={CUR_TOPIC}"]
    return subprocess.Popen(cmd, env=env, cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _stop(proc: subprocess.Popen[bytes]) -> None:
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            break
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=5)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


class Probe:
    """Commands out at 1 kHz, measured currents and the driver's diagnostics in."""

    def __init__(self, domain: int) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from std_msgs.msg import Float64

        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("bench_failsafe", context=self.ctx)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        # the SingleThreadedExecutor: the EventsExecutor does not pass the message info (the
        # source timestamp) to a callback here
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.pub = self.node.create_publisher(Float64, CMD_TOPIC, qos)
        self.msg_type = Float64
        self.currents: list[tuple[float, float]] = []
        """``(monotonic receipt time [s], current [A])``"""
        self.sources_ns: list[int] = []
        """The driver's publish times (DDS source timestamps, CLOCK_REALTIME) [ns]."""
        self.diag: dict[str, str] = {}
        self.node.create_subscription(Float64, CUR_TOPIC, self._on_current, qos)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 10)
        self.last_sent_s = math.nan
        self.last_sent_ns = 0
        self.sender_gaps = 0

    def _on_current(self, msg: Any, info: Any) -> None:
        self.currents.append((time.monotonic(), msg.data))
        self.sources_ns.append(int(info["source_timestamp"]))

    def _on_diag(self, msg: Any) -> None:
        for s in msg.status:
            if s.name == "/coil_driver":
                self.diag = {kv.key: kv.value for kv in s.values}

    def spin(self, duration_s: float, command_a: float | None = None) -> None:
        msg = None if command_a is None else self.msg_type(data=command_a)
        now = time.monotonic()
        end, next_s, previous = now + duration_s, now, math.nan
        while (now := time.monotonic()) < end:
            if msg is not None and now >= next_s:
                sent_ns = time.time_ns()  # before the call: a pause inside it counts in
                self.pub.publish(msg)
                self.last_sent_ns = sent_ns
                if now - previous > TIMEOUT_S - 0.002:
                    self.sender_gaps += 1
                previous = self.last_sent_s = now
                next_s = max(next_s + DT_S, now)
            self.executor.spin_once(timeout_sec=min(max(next_s - now, 0.0), 0.0005))

    def spin_until(self, predicate: Any, timeout_s: float,
                   command_a: float | None = None) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.spin(0.002, command_a)
            if predicate():
                return True
        return False

    def connected(self) -> bool:
        return self.pub.get_subscription_count() >= 1 and bool(self.currents)

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def _ramp_s(current_a: float, slew_a_per_s: float) -> float:
    """Whole periods at the slew limit until 0 A is published (0 without a limit)."""
    if math.isinf(slew_a_per_s):
        return 0.0
    return math.ceil(current_a / (slew_a_per_s * DT_S) - 1e-9) * DT_S


def _quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, math.ceil(q * len(ordered)) - 1))]


def _losses(model: str, n: int, current_a: float, on_s: float) -> dict[str, Any]:
    """``n`` command losses to one driver process: times to 0 A [s], trips, steal."""
    domain = random.SystemRandom().randint(1, 200)
    driver = _driver(domain, model)
    probe = Probe(domain)
    times: list[float] = []
    received: list[float] = []
    missed = 0
    try:
        if not probe.spin_until(probe.connected, CONNECT_S):
            msg = f"the {model} driver did not connect within {CONNECT_S:g} s"
            raise RuntimeError(msg)
        probe.spin(0.5, current_a)
        probe.sender_gaps = 0
        before = cpu_times()
        for _ in range(n):
            # commands: the driver follows (the ideal at once, the lag within ~5 tau)
            probe.spin(on_s, current_a)
            t_last, sent_ns, start = probe.last_sent_s, probe.last_sent_ns, len(probe.currents)

            def first_zero(start: int = start, sent_ns: int = sent_ns) -> int | None:
                # published after the last command (not a late 0 A of an earlier pause)
                return next((i for i in range(start, len(probe.currents))
                             if probe.currents[i][1] == 0.0 and probe.sources_ns[i] > sent_ns),
                            None)

            if not probe.spin_until(lambda: first_zero() is not None, 0.5):
                missed += 1
                continue
            i = first_zero()
            assert i is not None
            received.append(probe.currents[i][0] - t_last)
            times.append(1e-9 * (probe.sources_ns[i] - probe.last_sent_ns))
            probe.spin(0.02)  # a little silence at 0 A before the next resume
        steal = steal_share(before, cpu_times())
        probe.spin_until(lambda: int(probe.diag.get("watchdog_trips", "-1")) >= n, 2.0)
        trips = int(probe.diag.get("watchdog_trips", "-1"))
    finally:
        probe.close()
        _stop(driver)
    return {"times": times, "received": received, "missed": missed, "trips": trips,
            "steal": steal, "sender_gaps": probe.sender_gaps}


def _sigint_stops(stops: int, current_a: float) -> dict[str, Any]:
    """``stops`` lag drivers SIGINTed while commanded: signal -> first 0 A [s], last value."""
    times: list[float] = []
    last_zero = 0
    before = cpu_times()
    for _ in range(stops):
        domain = random.SystemRandom().randint(1, 200)
        driver = _driver(domain, "lag")
        probe = Probe(domain)
        try:
            if not probe.spin_until(probe.connected, CONNECT_S):
                msg = f"the lag driver did not connect within {CONNECT_S:g} s"
                raise RuntimeError(msg)
            probe.spin(0.3, current_a)
            start = len(probe.currents)
            t_sig = time.monotonic()
            driver.send_signal(signal.SIGINT)
            probe.spin_until(lambda d=driver: d.poll() is not None, 10.0, current_a)
            probe.spin(0.1)
            after = probe.currents[start:]
            zeros = [t for t, c in after if c == 0.0]
            if zeros:
                times.append(zeros[0] - t_sig)
            last_zero += bool(after) and after[-1][1] == 0.0
        finally:
            probe.close()
            _stop(driver)
    return {"times": times, "last_zero": last_zero, "steal": steal_share(before, cpu_times())}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=100, help="command losses per coil model")
    parser.add_argument("--stops", type=int, default=10, help="SIGINT stops of the driver")
    parser.add_argument("--current-a", type=float, default=1.0)
    parser.add_argument("--on-s", type=float, default=0.15)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    table = ResultTable()
    row = table.row

    for model, slew in (("ideal", math.inf), ("lag", SLEW_A_PER_S)):
        result = _losses(model, args.n, args.current_a, args.on_s)
        times = result["times"]
        target_s = TIMEOUT_S + _ramp_s(args.current_a, slew) + DT_S
        label = f"command loss -> 0 A, {model} coil from {args.current_a:g} A"
        row(f"{label}: losses that reached 0 A", len(times), "losses", f"{args.n}",
            len(times) == args.n)
        if times:
            row(f"{label}: p50", 1e3 * _quantile(times, 0.5), "ms", "-", None)
            p99 = _quantile(times, 0.99)
            row(f"{label}: p99", 1e3 * p99, "ms", f"<= {1e3 * target_s:g}", p99 <= target_s)
            row(f"{label}: max", 1e3 * max(times), "ms", "-", None)
            row(f"{label}: min", 1e3 * min(times), "ms", f"> {1e3 * TIMEOUT_S:g}",
                min(times) > TIMEOUT_S)
            for q in (0.5, 0.99):
                row(f"{label}: p{round(100 * q)} to the 0 A received here",
                    1e3 * _quantile(result["received"], q), "ms", "-", None)
        gaps = result["sender_gaps"]
        row(f"{label}: pauses of this process's own sending > timeout - 2 ms", gaps, "pauses",
            "-", None)
        row(f"{label}: watchdog_trips counted", result["trips"], "trips",
            f"{args.n}..{args.n + gaps}", args.n <= result["trips"] <= args.n + gaps)
        row(f"{label}: steal time", 100 * result["steal"], "%", "-", None)
    if args.stops > 0:
        result = _sigint_stops(args.stops, args.current_a)
        times = result["times"]
        label = f"driver SIGINT -> 0 A, lag coil from {args.current_a:g} A"
        row(f"{label}: stops ending on 0 A", result["last_zero"], "stops", f"{args.stops}",
            result["last_zero"] == args.stops)
        if times:
            row(f"{label}: p50", 1e3 * _quantile(times, 0.5), "ms", "-", None)
            row(f"{label}: max", 1e3 * max(times), "ms", "<= 50", max(times) <= 0.05)
        row(f"{label}: steal time", 100 * result["steal"], "%", "-", None)
    row("load average (1 min) at the end: other work on this machine", os.getloadavg()[0],
        "procs", "-", None)
    return table.report(as_json=args.json)


if __name__ == "__main__":
    raise SystemExit(main())
