"""Cost of what a person watches (issue 14): the accelerometer topics and the Foxglove bridge.

1. **Publishing floor/seat/head accel every step**: CPU per step of the plant's publishes
   (``suspension/state`` alone, then + the three ``geometry_msgs/AccelStamped`` packed by
   ``mreseat_msgs_py.wire.accel_to_cdr``, then + the three filled and serialized by rclpy),
   each topic matched by a reader in another process as the recorder is, measured side by
   side in alternating rounds. Target: the three topics take <= 10 % of the 1 ms step at
   1 kHz (100 us of CPU).
2. **The bridge beside a lock-step graph**: simulated seconds per wall second of the
   scenario graph (skyhook, not recorded) with ``foxglove:=true`` and a Foxglove WebSocket
   client watching ``suspension/state`` and the three accel topics, against the same graph
   without the bridge, in alternating runs; the ratio's target is >= 0.8 (on a 2-CPU VM the
   bridge process competes for a CPU; it cannot delay a message, being a best-effort
   reader). The messages the client received are printed.

Each run uses its own random ROS_DOMAIN_ID on localhost. ``--json``: one JSON document.

    .venv/bin/python bench/bench_live_view.py [--rounds 3] [--graph-runs 2] [--json]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.result_table import ResultTable  # noqa: E402

LAUNCH = ROOT / "ros_ws" / "src" / "mreseat" / "launch" / "scenario.launch.yaml"
WATCHED = ("/suspension/state", "/floor/accel", "/seat/accel", "/head/accel")

_READER = r"""
import sys, time
import rclpy
from geometry_msgs.msg import AccelStamped
from trajectory_msgs.msg import JointTrajectory
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import FLOOR_ACCEL, HEAD_ACCEL, SEAT_ACCEL, SUSPENSION_STATE
rclpy.init()
node = rclpy.create_node("bench_reader")
subs = [node.create_subscription(AccelStamped, s.name, lambda m: None,
                                 qos_profile(s, keep_all=True), raw=True)
        for s in (FLOOR_ACCEL, SEAT_ACCEL, HEAD_ACCEL)]
subs.append(node.create_subscription(JointTrajectory, SUSPENSION_STATE.name, lambda m: None,
                                     qos_profile(SUSPENSION_STATE, keep_all=True), raw=True))
end = time.monotonic() + float(sys.argv[1])
try:
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.1)
except (KeyboardInterrupt, Exception):  # stopped by the benchmark
    pass
rclpy.try_shutdown()
"""


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 200))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    return env


def publish_cost(rounds: int, steps: int = 5000) -> dict[str, list[float]]:
    """CPU microseconds per step of each publishing variant, ``rounds`` alternating rounds."""
    os.environ.update({k: v for k, v in _env().items() if k.startswith("ROS_")})
    import rclpy
    from geometry_msgs.msg import AccelStamped
    from trajectory_msgs.msg import JointTrajectory

    from mreseat_msgs_py.conversions import SuspensionState, accel_to_msg, fill_accel_msg
    from mreseat_msgs_py.qos import qos_profile
    from mreseat_msgs_py.topics import FLOOR_ACCEL, HEAD_ACCEL, SEAT_ACCEL, SUSPENSION_STATE
    from mreseat_msgs_py.wire import accel_to_cdr, state_to_cdr

    reader = subprocess.Popen([sys.executable, "-c", _READER, "600"], env=dict(os.environ))
    rclpy.init()
    try:
        node = rclpy.create_node("bench_publisher")
        specs = (FLOOR_ACCEL, SEAT_ACCEL, HEAD_ACCEL)
        pubs = [node.create_publisher(AccelStamped, s.name, qos_profile(s)) for s in specs]
        state_pub = node.create_publisher(JointTrajectory, SUSPENSION_STATE.name,
                                          qos_profile(SUSPENSION_STATE))
        deadline = time.monotonic() + 30.0
        while any(p.get_subscription_count() < 1 for p in [*pubs, state_pub]):
            if time.monotonic() > deadline:
                raise RuntimeError("the reader process never matched")
            time.sleep(0.05)
        time.sleep(0.5)
        frames = tuple(s.frame_id for s in specs)
        msgs = [accel_to_msg(0, f, 0.0) for f in frames]
        state = SuspensionState(0, (0.1, 0.2, 0.3, 0.4), (0.1, 0.2, 0.3, 0.4),
                                (0.1, 0.2, 0.3, 0.4), 1.0)

        def run(kind: str) -> float:
            cpu = 0.0
            for k in range(steps):
                ns = k * 1_000_000
                t0 = time.process_time()
                state_pub.publish(state_to_cdr(state))
                if kind == "wire":
                    for pub, frame in zip(pubs, frames, strict=True):
                        pub.publish(accel_to_cdr(ns, frame, -1.25))
                elif kind == "rclpy":
                    for pub, msg in zip(pubs, msgs, strict=True):
                        pub.publish(fill_accel_msg(msg, ns, -1.25))
                cpu += time.process_time() - t0
                if k % 50 == 49:
                    time.sleep(0.005)  # the reader keeps up (as the recorder does)
            return cpu / steps * 1e6

        out: dict[str, list[float]] = {"state": [], "wire": [], "rclpy": []}
        for _ in range(rounds):
            for kind in out:
                out[kind].append(run(kind))
        return out
    finally:
        rclpy.try_shutdown()
        reader.send_signal(signal.SIGINT)
        reader.wait(timeout=10)


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


async def _watch(port: int, stop_at: float) -> int:
    """Subscribe to :data:`WATCHED` like the Foxglove app; count the messages received."""
    import websockets

    while True:
        try:
            ws = await websockets.connect(f"ws://127.0.0.1:{port}", max_size=None,
                                          subprotocols=["foxglove.sdk.v1"])  # type: ignore[list-item]
            break
        except OSError:
            if time.monotonic() > stop_at:
                return 0
            await asyncio.sleep(0.2)
    received = 0
    try:
        while time.monotonic() < stop_at:
            try:
                raw = await asyncio.wait_for(ws.recv(), max(0.01, stop_at - time.monotonic()))
            except (TimeoutError, websockets.ConnectionClosed):
                break
            if isinstance(raw, str):
                op = json.loads(raw)
                if op["op"] == "advertise":
                    subs = [{"id": c["id"], "channelId": c["id"]} for c in op["channels"]
                            if c["topic"] in WATCHED]
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
            else:
                received += 1
    finally:
        await ws.close()
    return received


def graph_run(bridge: bool, duration_s: float, tmp: Path) -> dict[str, Any]:
    """One lock-step graph run; its plant summary, and what the client received."""
    summary = tmp / f"summary_{bridge}_{time.monotonic_ns()}.json"
    port = _free_port()
    cmd = [sys.executable, "-m", "mreseat", "launch", str(LAUNCH), "controller:=skyhook",
           f"duration_s:={duration_s}", "record:=false", f"summary_path:={summary}",
           f"foxglove:={'true' if bridge else 'false'}", f"foxglove_port:={port}", "--json",
           "--timeout-s", "300"]
    proc = subprocess.Popen(cmd, env=_env(), cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    received = 0
    if bridge:
        received = asyncio.run(_watch(port, time.monotonic() + 300.0))
    _out, err = proc.communicate(timeout=320)
    if proc.returncode != 0:
        raise RuntimeError(f"graph run failed ({proc.returncode}): {err[-2000:]}")
    result = json.loads(summary.read_text())
    result["received"] = received
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--graph-runs", type=int, default=2)
    parser.add_argument("--duration-s", type=float, default=5.0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    table = ResultTable()
    cost = publish_cost(args.rounds)
    state = min(cost["state"])
    for kind in ("wire", "rclpy"):
        added = min(cost[kind]) - state
        table.row(f"3 accel topics per step, {kind} (+ state, min of {args.rounds})", added,
                  "us CPU", "<= 100", added <= 100.0 if kind == "wire" else None)
    table.row("state publish alone per step (min)", state, "us CPU", "-", None)
    speeds: dict[bool, list[float]] = {False: [], True: []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.graph_runs):
            for bridge in (False, True):
                s = graph_run(bridge, args.duration_s, Path(tmp))
                speeds[bridge].append(s["simulated_s"] / s["wall_s"])
                if bridge:
                    table.row("client received (messages)", s["received"], "msgs", "-", None)
    ratio = (sum(speeds[True]) / len(speeds[True])) / (sum(speeds[False]) / len(speeds[False]))
    table.row("lock-step speed without bridge (mean)", sum(speeds[False]) / len(speeds[False]),
              "x real", "-", None)
    table.row("lock-step speed with bridge + client (mean)",
              sum(speeds[True]) / len(speeds[True]), "x real", "-", None)
    table.row("speed ratio with / without bridge", ratio, "ratio", ">= 0.8", ratio >= 0.8)
    return table.report(as_json=args.json)


if __name__ == "__main__":
    sys.exit(main())
