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

**Priorities, side by side** (``--priorities``, default ``0,50``): part 1 runs once with the
driver at the ordinary policy (what ``scheduling:=default`` ships) and once at SCHED_FIFO 50
(its ``thread_priority``, what ``scheduling:=realtime`` gives it). This process runs at
SCHED_FIFO ``--probe-priority`` (default 50; its children start ordinary), so its own
pauses neither delay the commands it sends nor drop the 0 A it waits for (its reader is
KEEP_ALL): under load they used to count in (docs/benchmarks.md, issue 11).

**Where the time goes** (``--trace``): the driver process is :func:`traced_driver`, the
unchanged node with a timestamp at each callback, and each loss is split into the
command's hop to the driver, the deadline timer's wake-up delay, the checks that declined
(the stall guard), and the publish (:func:`breakdown`); the five slowest losses are printed.
``--load-procs K`` adds K busy-looping processes for the losses (a loaded host on purpose).

The steal time during each part is printed too (``bench.machine``). Each driver process has
its own random ROS_DOMAIN_ID on localhost and its own session, and gets SIGINT, SIGTERM,
then SIGKILL at the end. Exit status 1 when a target is missed. ``--json`` prints the rows
(value, target, pass) as one JSON list.

    .venv/bin/python bench/bench_failsafe.py [--n 100] [--stops 10] [--priorities 0,50]
        [--trace] [--load-procs 0] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import json
import math
import os
import random
import signal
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

CMD_TOPIC = "/bench_fs/setpoint_a"
CUR_TOPIC = "/bench_fs/current_a"
TIMEOUT_S = 0.02  # the driver's default command_timeout_s
DT_S = 0.001  # the driver's default rate_hz
SLEW_A_PER_S = 200.0  # the lag model's default slew
CONNECT_S = 30.0


def _driver(domain: int, model: str, trace: Path | None = None,
            priority: int = 0) -> subprocess.Popen[bytes]:
    """The driver process; with ``trace``, the traced one (:func:`traced_driver`)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("ROS_LOCALHOST_ONLY", None)
    start = (["-m", "mreseat.nodes.coil_driver_node"] if trace is None
             else [str(Path(__file__).resolve()), TRACED_DRIVER, str(trace)])
    cmd = [sys.executable, *start, "--ros-args",
           "-p", "time_mode:=realtime", "-p", f"model:={model}",
           "-p", "diagnostics_period_s:=0.2", "-p", f"thread_priority:={priority}",
           "-r", f"coil/current_cmd:={CMD_TOPIC}", "-r", f"coil/current:={CUR_TOPIC}"]
    return subprocess.Popen(cmd, env=env, cwd=ROOT, start_new_session=True, preexec_fn=_ordinary,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _ordinary() -> None:
    """``preexec_fn``: a child of this (possibly SCHED_FIFO) process starts with the ordinary
    policy; the driver sets its own from its ``thread_priority``."""
    os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))


def _set_own_priority(priority: int) -> int:
    """This process at SCHED_FIFO ``priority`` (0: unchanged), before any DDS thread exists
    (they inherit it); returns the priority applied (0 when refused)."""
    if priority <= 0:
        return 0
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, AttributeError) as err:
        print(f"[bench_failsafe] own SCHED_FIFO {priority} refused ({err}): the bench's own "
              "pauses count in", file=sys.stderr)
        return 0
    return priority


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
        from std_msgs.msg import Float64

        from mreseat_msgs_py.qos import qos_profile
        from mreseat_msgs_py.topics import COIL_CURRENT, COIL_CURRENT_CMD

        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("bench_failsafe", context=self.ctx)
        # the SingleThreadedExecutor: the EventsExecutor does not pass the message info (the
        # source timestamp) to a callback here
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        # the contract's QoS (the driver's subscription is transient-local since b804da5)
        self.pub = self.node.create_publisher(Float64, CMD_TOPIC, qos_profile(COIL_CURRENT_CMD))
        self.msg_type = Float64
        self.currents: list[tuple[float, float]] = []
        """``(monotonic receipt time [s], current [A])``"""
        self.sources_ns: list[int] = []
        """The driver's publish times (DDS source timestamps, CLOCK_REALTIME) [ns]."""
        self.diag: dict[str, str] = {}
        # KEEP_ALL: a pause of this process must not drop the first 0 A from its reader
        self.node.create_subscription(Float64, CUR_TOPIC, self._on_current,
                                      qos_profile(COIL_CURRENT, keep_all=True))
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


TRACED_DRIVER = "--traced-driver"
"""First argument of this script that makes it the traced driver process."""


def traced_driver(trace_path: str) -> int:
    """The simulated coil driver with a timestamp at each of its callbacks (measurement only).

    Records ``[kind, CLOCK_REALTIME ns, watchdog trips, stalled checks]`` for every command
    (``command``, after its callback: the deadline timer has been reset), every deadline-timer
    and tick callback (``deadline``, ``tick``: the time at its start, the counters after it)
    and every 0 A published (``zero``, after the publish call), and writes them to
    ``trace_path`` as JSON when the node stops. The node is :class:`CoilDriverNode`
    unchanged (a subclass that only wraps these four methods); a record costs about 1 us.
    """
    from mreseat.nodes.coil_driver_node import CoilDriverNode
    from mreseat.runtime.spin import run_node

    events: list[tuple[str, int, int, int]] = []
    now = time.time_ns

    class TracedDriver(CoilDriverNode):
        def _note(self, kind: str, t_ns: int) -> None:
            events.append((kind, t_ns, self.watchdog.trips, self.watchdog.stalled_checks))

        def _on_command(self, data: bytes) -> None:
            super()._on_command(data)
            self._note("command", now())

        def _on_deadline(self) -> None:
            t_ns = now()
            super()._on_deadline()
            self._note("deadline", t_ns)

        def _on_tick(self) -> None:
            t_ns = now()
            super()._on_tick()
            self._note("tick", t_ns)

        def _publish(self, current_a: float) -> None:
            super()._publish(current_a)
            if current_a == 0.0:
                self._note("zero", now())

    try:
        return run_node(TracedDriver)  # rclpy reads the --ros-args of sys.argv
    finally:
        Path(trace_path).write_text(json.dumps(events))


def breakdown(sent_ns: list[int], events: list[list[Any]],
              timeout_s: float = TIMEOUT_S) -> list[dict[str, Any]]:
    """Where each loss's time went, from the driver's trace (:func:`traced_driver`) [s].

    For the loss whose last command was sent at ``sent_ns[i]`` (CLOCK_REALTIME [ns]): ``hop``
    (sent -> the driver's command callback done, the deadline timer reset), ``wake`` (the
    first deadline callback after it against ``timeout_s`` after the reset: the timer's
    wake-up delay), ``decide`` (that callback -> the callback that tripped: 0 when the
    deadline timer tripped it; else the checks that declined, e.g. in the grace after a
    stall of the driver's own), ``publish`` (the tripping callback's start -> the first
    0 A published: the callback itself, and the ramp for the lag model), ``total`` (sent ->
    that 0 A), ``by`` (``deadline`` or ``tick``), ``stalled`` (checks that declined as
    stalled meanwhile), ``tick_gap`` (the longest gap between ticks from the command to the
    trip: the driver's own process not running).
    """
    # in time order: a callback's own record comes after what it published, its time before
    events = sorted(events, key=lambda e: int(e[1]))
    trips = []  # (index of the tripping callback in events)
    previous = 0
    for i, (kind, _, n_trips, _) in enumerate(events):
        if kind in ("deadline", "tick") and n_trips > previous:
            trips.append(i)
        previous = n_trips
    out = []
    for sent in sent_ns:
        trip = next((i for i in trips if events[i][1] > sent), None)
        if trip is None:
            continue
        last_cmd = next((i for i in range(trip, -1, -1) if events[i][0] == "command"), None)
        zero = next((i for i in range(trip, len(events)) if events[i][0] == "zero"), None)
        if last_cmd is None or zero is None:
            continue
        t_cmd = events[last_cmd][1]
        deadline = next(i for i in range(last_cmd, trip + 1)
                        if events[i][0] == "deadline" or i == trip)
        ticks = [events[i][1] for i in range(last_cmd, trip + 1) if events[i][0] == "tick"]
        t_trip, t_deadline = events[trip][1], events[deadline][1]
        out.append({
            "hop": 1e-9 * (t_cmd - sent),
            "wake": 1e-9 * (t_deadline - t_cmd) - timeout_s,
            "decide": 1e-9 * (t_trip - t_deadline),
            "publish": 1e-9 * (events[zero][1] - t_trip),
            "total": 1e-9 * (events[zero][1] - sent),
            "by": events[trip][0],
            "stalled": events[trip][3] - events[last_cmd][3],
            "tick_gap": 1e-9 * max((b - a for a, b in itertools.pairwise(ticks)), default=0),
        })
    return out


def _load(procs: int) -> list[subprocess.Popen[bytes]]:
    """``procs`` busy-looping processes (ordinary priority): a loaded machine, on purpose."""
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"],
                             start_new_session=True, preexec_fn=_ordinary)
            for _ in range(procs)]


def _quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, math.ceil(q * len(ordered)) - 1))]


def _losses(model: str, n: int, current_a: float, on_s: float, trace: Path | None = None,
            priority: int = 0) -> dict[str, Any]:
    """``n`` command losses to one driver process: times to 0 A [s], trips, steal; the last
    command's send time of each loss (CLOCK_REALTIME [ns]) and, with ``trace``, the driver's
    own trace (:func:`traced_driver`)."""
    domain = random.SystemRandom().randint(1, 200)
    driver = _driver(domain, model, trace, priority)
    probe = Probe(domain)
    times: list[float] = []
    received: list[float] = []
    sent: list[int] = []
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
            sent.append(sent_ns)
            probe.spin(0.02)  # a little silence at 0 A before the next resume
        steal = steal_share(before, cpu_times())
        probe.spin_until(lambda: int(probe.diag.get("watchdog_trips", "-1")) >= n, 2.0)
        trips = int(probe.diag.get("watchdog_trips", "-1"))
    finally:
        probe.close()
        _stop(driver)
    events = json.loads(trace.read_text()) if trace is not None and trace.is_file() else []
    if trace is not None and not events:
        print(f"[bench_failsafe] no trace in {trace}", file=sys.stderr)
    return {"times": times, "received": received, "missed": missed, "trips": trips,
            "steal": steal, "sender_gaps": probe.sender_gaps, "sent_ns": sent,
            "events": events}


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


def _loss_rows(row: Any, args: argparse.Namespace, model: str, slew: float, priority: int,
               result: dict[str, Any]) -> None:
    times = result["times"]
    target_s = TIMEOUT_S + _ramp_s(args.current_a, slew) + DT_S
    label = f"command loss -> 0 A, {model} coil from {args.current_a:g} A"
    if priority:
        label += f", driver SCHED_FIFO {priority}"
    if args.load_procs:
        label += f", {args.load_procs} busy processes"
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
    parts = breakdown(result["sent_ns"], result["events"]) if result["events"] else []
    if not parts:
        return
    # where the time went (the driver's trace), the quantiles of each part on their own
    for key, what in (("total", "sent -> 0 A published, by the driver's trace"),
                      ("hop", "hop: sent -> the driver's command callback done"),
                      ("wake", "wake: deadline callback - (reset + timeout)"),
                      ("decide", "decide: deadline callback -> tripping callback"),
                      ("publish", "publish: tripping callback -> 0 A published")):
        values = [x[key] for x in parts]
        row(f"{label}: {what}: p50 / p99 / max", 1e3 * _quantile(values, 0.5), "ms",
            f"{1e3 * _quantile(values, 0.99):.2f} / {1e3 * max(values):.2f}", None)
    row(f"{label}: trips decided by a tick, not the deadline timer",
        sum(x["by"] == "tick" for x in parts), "losses", "-", None)
    row(f"{label}: losses with checks declined as the driver's own stall",
        sum(x["stalled"] > 0 for x in parts), "losses", "-", None)
    row(f"{label}: longest gap between the driver's ticks during a loss",
        1e3 * max(x["tick_gap"] for x in parts), "ms", "-", None)
    over = sorted((x for x in parts if x["total"] > target_s), key=lambda x: -x["total"])
    row(f"{label}: losses over the target", len(over), "losses", "-", None)
    for x in over[:5]:
        print(f"[bench_failsafe] {label}: {1e3 * x['total']:.2f} ms = hop "
              f"{1e3 * x['hop']:.2f} + timeout {1e3 * TIMEOUT_S:g} + wake {1e3 * x['wake']:.2f}"
              f" + decide {1e3 * x['decide']:.2f} + publish {1e3 * x['publish']:.2f} (by "
              f"{x['by']}, stalled checks {x['stalled']}, longest tick gap "
              f"{1e3 * x['tick_gap']:.2f} ms)", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=100, help="command losses per coil model")
    parser.add_argument("--stops", type=int, default=10, help="SIGINT stops of the driver")
    parser.add_argument("--current-a", type=float, default=1.0)
    parser.add_argument("--on-s", type=float, default=0.15)
    parser.add_argument("--trace", action="store_true",
                        help="run the traced driver and print where each loss's time went")
    parser.add_argument("--priorities", default="0,50",
                        help="SCHED_FIFO priorities of the driver, side by side (0 = none)")
    parser.add_argument("--models", default="ideal,lag")
    parser.add_argument("--probe-priority", type=int, default=50,
                        help="SCHED_FIFO priority of this process (its sending and receiving; "
                        "0 = ordinary)")
    parser.add_argument("--load-procs", type=int, default=0,
                        help="busy-looping processes started for the losses (a loaded host)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    table = ResultTable()
    row = table.row

    slews = {"ideal": math.inf, "lag": SLEW_A_PER_S}
    load = _load(args.load_procs)
    own = _set_own_priority(args.probe_priority)
    try:
        with tempfile.TemporaryDirectory(prefix="bench_failsafe_") as tmp:
            for priority in (int(x) for x in args.priorities.split(",")):
                for model in args.models.split(","):
                    trace = Path(tmp) / f"{model}_{priority}.json" if args.trace else None
                    result = _losses(model, args.n, args.current_a, args.on_s, trace, priority)
                    _loss_rows(row, args, model, slews[model], priority, result)
    finally:
        for proc in load:
            _stop(proc)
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
    row("SCHED_FIFO priority of this process (0: ordinary, its own pauses count in)", own,
        "prio", "-", None)
    row("load average (1 min) at the end: other work on this machine", os.getloadavg()[0],
        "procs", "-", None)
    return table.report(as_json=args.json)


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == TRACED_DRIVER:
        raise SystemExit(traced_driver(sys.argv[2]))
    raise SystemExit(main())
