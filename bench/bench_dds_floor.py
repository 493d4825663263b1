"""The floor under the node graph: rclpy + FastDDS hops alone, with empty callbacks.

One std_msgs/Float64 goes round; each node only forwards the bytes it got. The setup is the
project's (``mreseat.runtime.spin``): EventsExecutor in a ``spin_once`` loop,
``RMW_FASTRTPS_PUBLICATION_MODE=SYNCHRONOUS``, the 1 us timer slack
(``MRESEAT_TIMER_SLACK_NS``), the message serialized once and published as
bytes, ``raw=True`` subscriptions, reliable QoS depth 100 (the loop topics). Cases:

1. ping-pong between 2 processes (2 hops);
2. a ring of 3 processes a -> b -> c -> a (3 hops: the graph's plant -> controller -> coil
   driver -> plant loop);
3. the same ring plus a 4th process subscribed to all three ring topics (the recorder);
4. the 3-node ring in one process on one EventsExecutor (the graph's ``--single-process``);
5. that ring plus the recorder's subscriptions, all in one process.

Each case times ``--n`` round trips in sequence (default 5000) once every endpoint is
matched and 1.5 s have passed: round trips per second, round trip p50/p99/max in
microseconds, steal time during the case (``/proc/stat``). The graph's latency targets
(``bench_graph.py``) sit on top of this floor, so there are no targets here. Each case has
its own random ROS_DOMAIN_ID on localhost; its processes run in their own sessions and get
SIGINT, SIGTERM, then SIGKILL at its end. Exit status 1 when a case does not connect within
30 s. ``--json`` prints one JSON list of rows on stdout.

    .venv/bin/python bench/bench_dds_floor.py [--n 5000] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import os
import queue
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import IO, Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.machine import cpu_times, steal_share

CONNECT_S = 30.0
SETTLE_S = 1.5
# (case, hops, the nodes of each process as "kind:subscribed topics>published topic", want):
# ``want`` is the number of subscriptions each publisher must match (2 with the recorder).
RING = [["driver:t3>t1"], ["relay:t1>t2"], ["relay:t2>t3"]]
CASES: list[tuple[str, int, list[list[str]], int]] = [
    ("ping-pong, 2 processes", 2, [["driver:t2>t1"], ["relay:t1>t2"]], 1),
    ("ring, 3 processes", 3, RING, 1),
    ("ring + recorder, 4 processes", 3, [*RING, ["listen:t1,t2,t3>"]], 2),
    ("ring, one process", 3, [[s for p in RING for s in p]], 1),
    ("ring + recorder, one process", 3, [[*(s for p in RING for s in p), "listen:t1,t2,t3>"]],
     2),
]


def _worker(specs: list[str], want: int, n: int) -> int:
    """One process of a case: its nodes on one EventsExecutor; a driver times round trips."""
    stop, parent = [False], os.getppid()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.__setitem__(0, True))
    os.environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")
    from mreseat.runtime.timer_slack import reduce_timer_slack

    reduce_timer_slack()  # as the node processes do, before rclpy.init
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message
    from rclpy.signals import SignalHandlerOptions
    from std_msgs.msg import Float64

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    executor = EventsExecutor()
    data = serialize_message(Float64(data=1.0))
    clock, lat, sent = time.perf_counter, [], [0.0]
    pubs, subs, driver = [], [], None
    for i, spec in enumerate(specs):
        kind, topics = spec.split(":")
        ins, out = topics.split(">")
        node = rclpy.create_node(f"floor_{kind}_{i}")
        executor.add_node(node)
        pub = node.create_publisher(Float64, f"floor/{out}", qos) if out else None
        pubs += [pub] if pub else []

        def forward(msg: bytes, pub: Any = pub) -> None:
            pub.publish(msg)

        def reply(msg: bytes, pub: Any = pub) -> None:
            lat.append(clock() - sent[0])
            if len(lat) < n:
                sent[0] = clock()
                pub.publish(data)

        callback = {"relay": forward, "driver": reply, "listen": lambda msg: None}[kind]
        subs += [node.create_subscription(Float64, f"floor/{t}", callback, qos, raw=True)
                 for t in ins.split(",")]
        driver = pub if kind == "driver" else driver

    def running() -> bool:
        return not stop[0] and os.getppid() == parent

    try:
        while running() and not (all(p.get_subscription_count() >= want for p in pubs)
                                 and all(s.get_publisher_count() >= 1 for s in subs)):
            executor.spin_once(timeout_sec=0.05)
        print("ready", flush=True)
        if driver is not None and sys.stdin.readline().strip() == "go":
            gc.collect()
            gc.freeze()  # as spin_nodes does
            start = sent[0] = clock()
            driver.publish(data)
            while running() and len(lat) < n:
                executor.spin_once(timeout_sec=0.1)
            elapsed, a = clock() - start, [1e6 * x for x in sorted(lat)]
            if len(a) == n:  # not when stopped early
                print(json.dumps({"round_trips_per_s": n / elapsed, "p50_us": a[n // 2],
                                  "p99_us": a[int(0.99 * n)], "max_us": a[-1]}), flush=True)
        while running():
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.shutdown()
        rclpy.try_shutdown()
    return 0


def _stop_all(procs: list[subprocess.Popen[str]]) -> None:
    """SIGINT, then SIGTERM, then SIGKILL to every process group still alive; reap them."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # a 2nd Ctrl-C must not skip this
    try:
        for sig, wait_s in ((signal.SIGINT, 3.0), (signal.SIGTERM, 2.0), (signal.SIGKILL, 5.0)):
            alive = [p for p in procs if p.poll() is None]
            for p in alive:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(p.pid, sig)
            end = time.monotonic() + wait_s
            for p in alive:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.wait(timeout=max(0.0, end - time.monotonic()))
    finally:
        signal.signal(signal.SIGINT, previous)


def _read(i: int, stream: IO[str], lines: queue.Queue[tuple[int, str | None]]) -> None:
    for line in stream:
        lines.put((i, line.strip()))
    lines.put((i, None))


def _case(name: str, procs_specs: list[list[str]], want: int, n: int) -> dict[str, float]:
    """Start one case's processes, wait until they match, settle, time it; stop them."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(random.SystemRandom().randint(1, 200)),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")
    print(f"[bench_dds_floor] {name}: ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}", file=sys.stderr)
    lines: queue.Queue[tuple[int, str | None]] = queue.Queue()
    procs: list[subprocess.Popen[str]] = []

    def next_line(deadline: float, why: str) -> str:
        try:
            i, line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
        except queue.Empty:
            raise SystemExit(f"ERROR: {name}: {why}") from None
        if line is None:
            code = procs[i].wait(timeout=10)
            raise SystemExit(f"ERROR: {name}: process {i} {procs_specs[i]} exited ({code})")
        return line

    try:
        for i, specs in enumerate(procs_specs):  # their stderr is ours
            procs.append(subprocess.Popen(
                [sys.executable, __file__, "--worker", *specs, "--want", str(want),
                 "--n", str(n)], env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                text=True, start_new_session=True))
            threading.Thread(target=_read, args=(i, procs[-1].stdout, lines),
                             daemon=True).start()
        deadline = time.monotonic() + CONNECT_S
        for k in range(len(procs)):
            next_line(deadline, f"endpoints not matched within {CONNECT_S:g} s "
                                f"({k} of {len(procs)} processes ready)")
        time.sleep(SETTLE_S)
        before = cpu_times()
        assert procs[0].stdin is not None  # the driver is the first node of process 0
        procs[0].stdin.write("go\n")
        procs[0].stdin.flush()
        result = json.loads(next_line(time.monotonic() + 30.0 + 0.01 * n,
                                      f"{n} round trips not done in {30 + 0.01 * n:g} s"))
        return {**result, "steal_pct": 100 * steal_share(before, cpu_times())}
    finally:
        _stop_all(procs)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=5000, help="round trips per case")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    parser.add_argument("--want", type=int, default=1, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        return _worker(args.worker, args.want, args.n)
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))
    try:  # every case stops its processes on the way out
        rows = [{"case": name, "hops": hops, "n": args.n, **_case(name, specs, want, args.n)}
                for name, hops, specs, want in CASES]
    except KeyboardInterrupt:
        print("interrupted; all processes stopped", file=sys.stderr)
        return 130
    if args.json:
        print(json.dumps(rows))
    else:
        width = max(len(r["case"]) for r in rows)
        print(f"{'case':<{width}}  hops  round trips/s  p50 us  p99 us  max us  steal %")
        for r in rows:
            print(f"{r['case']:<{width}}  {r['hops']:>4}  {r['round_trips_per_s']:>13.0f}  "
                  f"{r['p50_us']:>6.0f}  {r['p99_us']:>6.0f}  {r['max_us']:>6.0f}  "
                  f"{r['steal_pct']:>7.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
