"""The recorder's crash safety and its cost (issue 12), printed beside the targets.

1. **Write throughput**, ROS-free, in this process: ``--messages`` (default 60 000) CDR
   messages of the graph's types (``suspension/state``, ``head/accel``, ``coil/current``
   in turn, as ``tests/test_mcap_append.py`` builds them) written through the recorder's
   write path (``mreseat.recording.mcap_append``, the direct MCAP appending) into a new bag,
   messages per second of CPU-bound writing, best of ``--repeat`` (3): with the chunk
   closed and the file flushed every 700 messages (what ``chunk_period_s`` 0.1 s does at
   the graph's ~7 000 messages/s: 1 kHz x 7 topics) and with the old size-only 1 MiB
   chunks, side by side. No target: the cost figure (the graph needs ~7 000 msg/s).
2. **Data lost per SIGKILL**: a publisher process streams ``head/accel``,
   ``suspension/state`` (both stamped with the wall clock) and ``coil/current`` at 500 Hz
   each to a recorder process (``python -m mreseat.nodes.recorder_node``), which is
   SIGKILLed ``--kills`` times (default 20) at seeded random times 0.3-1.5 s after its
   first chunk reached the file; each bag is rebuilt by ``mreseat.bags.recover_bag`` and
   the loss is the wall time of the kill minus the last stamp recovered [s]: p50 / p99 /
   max, target p99 <= 0.25 s. The same with ``chunk_period_s:=0`` (the old 1 MiB
   chunks), ``--old-kills`` times (default 5; killed 0.3-6 s after the first 1 MiB chunk,
   which takes ~8 s at this rate), beside it.

Each recorder has a fresh random ROS_DOMAIN_ID on localhost, its own session, and is killed
by its group. ``--json`` prints the rows. Exit status 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import random
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from bench.result_table import ResultTable  # noqa: E402

CHUNK_MESSAGES = 700
"""Messages per chunk at the graph's ~7 000 msg/s with chunk_period_s 0.1 s."""


def write_throughput(n: int, flush_every: int, repeat: int) -> float:
    """Messages per second through the direct write path (best of ``repeat``)."""
    import numpy as np
    from rosbags.rosbag2 import StoragePlugin, Writer
    from test_mcap_append import STORE, TOPIC_TYPES, _message

    from mreseat.recording.mcap_append import FAST_PATH, bag_appender

    rng = np.random.default_rng(1)
    kinds = [TOPIC_TYPES[0], TOPIC_TYPES[3], TOPIC_TYPES[2]]  # state, accel, current
    pool = [[_message(t, topic, 1_000_000 * k, rng) for k in range(50)] for topic, t in kinds]
    best = 0.0
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            writer = Writer(Path(tmp) / "bag", version=8, storage_plugin=StoragePlugin.MCAP)
            with writer:
                conns = [writer.add_connection(topic, t, typestore=STORE) for topic, t in kinds]
                appender = bag_appender(writer)
                assert appender.path == FAST_PATH, appender.fallback_reason
                write, flush = appender.write, appender.flush
                start = time.perf_counter()
                for k in range(n):
                    i = k % 3
                    write(conns[i], 1_000_000 * k, pool[i][k % 50])
                    if flush_every and k % flush_every == flush_every - 1:
                        flush()
                flush()
                elapsed = time.perf_counter() - start
            best = max(best, n / elapsed)
    return best


def kill_losses(kills: int, seed: int, wait_s: tuple[float, float], *extra: str
                ) -> list[float]:
    """Seconds of stream lost by each of ``kills`` recorders SIGKILLed a seeded random
    ``wait_s`` (low, high) after their first chunk reached the file."""
    from _ros_harness import ros_env, start, stop
    from test_recorder_faults import PUBLISHER, _kill_and_recover

    env = ros_env()
    pick = random.Random(seed)
    losses = []
    pub = start([sys.executable, "-c", PUBLISHER, "stream", "100000"], env)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for i in range(kills):
                losses.append(_kill_and_recover(Path(tmp), env, f"kill{i}",
                                                pick.uniform(*wait_s), *extra))
    finally:
        stop(pub)
    return losses


def _quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--messages", type=int, default=60_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--kills", type=int, default=20)
    parser.add_argument("--old-kills", type=int, default=5)
    parser.add_argument("--seed", type=int, default=12)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    table = ResultTable()
    timed = write_throughput(args.messages, CHUNK_MESSAGES, args.repeat)
    size_only = write_throughput(args.messages, 0, args.repeat)
    table.row("write path msgs/s, chunks every 700 msgs (0.1 s)", timed, "msg/s", "-", None)
    table.row("write path msgs/s, 1 MiB chunks (old)", size_only, "msg/s", "-", None)
    table.row("write path cost of 0.1 s chunks", 100.0 * (size_only / timed - 1.0), "%", "-",
              None)
    if args.kills:
        losses = kill_losses(args.kills, args.seed, (0.3, 1.5))
        p99 = _quantile(losses, 0.99)
        table.row(f"lost per SIGKILL p50, 0.1 s chunks ({len(losses)} kills)",
                  _quantile(losses, 0.5), "s", "-", None)
        table.row(f"lost per SIGKILL p99, 0.1 s chunks ({len(losses)} kills)", p99, "s",
                  "<= 0.25", p99 <= 0.25)
        table.row("lost per SIGKILL max, 0.1 s chunks", max(losses), "s", "-", None)
    if args.old_kills:
        old = kill_losses(args.old_kills, args.seed + 1, (0.3, 6.0),
                          "-p", "chunk_period_s:=0.0")
        table.row(f"lost per SIGKILL p50, 1 MiB chunks ({len(old)} kills)",
                  _quantile(old, 0.5), "s", "-", None)
        table.row("lost per SIGKILL max, 1 MiB chunks", max(old), "s", "-", None)
    return table.report(as_json=args.json)


if __name__ == "__main__":
    sys.exit(main())
