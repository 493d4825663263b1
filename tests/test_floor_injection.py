"""Issue 12: a stranger on ``floor/trajectory`` cannot steer or end the plant's run.

A second process (this test's own rclpy node, a different participant than the excitation)
publishes, while a lock-step skyhook run steps, chunks of "future" floor samples (a 50 mm
step, the reporter's injection) at several step offsets and empty trajectories (the
end-of-record marker's shape) stamped mid-run. Before the fix the first injected sample of
an index replaced the real one and one empty trajectory ended the run early with status 0.
Now (``mreseat.plant_loop.floor_buffer``: the stream must be contiguous, the end marker must
carry the last sample's stamp) every injected message is rejected and counted, the run
takes all its steps, and its recorded head acceleration equals the offline simulation's:
the reference is independent of the graph.
"""

from __future__ import annotations

import json
import os
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rclpy")

from _ros_harness import launch, ros_env

from mreseat.bags import read_recording
from mreseat_control.registry import make_controller
from mreseat_plant.excitation.profiles import make_excitation
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.run import simulate

pytestmark = [pytest.mark.ros, pytest.mark.slow]

DURATION_S = 3.0
RATE_HZ = 1000.0
N = round(DURATION_S * RATE_HZ)
STEP_M = 0.05  # the injected floor step
INJECTED = (  # (first step index, samples): chunks of a 50 mm step ahead of the stream
    (500, 50), (1200, 50), (1900, 50), (2600, 50))
EMPTY_AT_S = (1.0, 2.0)  # empty trajectories stamped mid-run
ROUNDS = 2


def _inject(env: dict[str, str], done: threading.Event, sent: list[str]) -> None:
    import rclpy
    from rclpy.context import Context
    from trajectory_msgs.msg import JointTrajectory

    from mreseat_msgs_py.conversions import FloorChunk, floor_chunk_to_msg, ns_to_time
    from mreseat_msgs_py.qos import qos_profile
    from mreseat_msgs_py.topics import FLOOR_JOINT, FLOOR_TRAJECTORY

    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    context = Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("intruder", context=context)
        pub = node.create_publisher(JointTrajectory, FLOOR_TRAJECTORY.name,
                                    qos_profile(FLOOR_TRAJECTORY))
        deadline = time.monotonic() + 60.0
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            if done.wait(0.02):
                return
        # two rounds: as soon as a reader matched (before the real stream: the first chunk
        # may not become the stream's start) and 2 s later (mid-run)
        for round_ in range(ROUNDS):
            if round_ and done.wait(2.0):
                return
            for first, n in INJECTED:
                k = np.arange(first, first + n)
                chunk = FloorChunk(np.round(k * 1e9 / RATE_HZ).astype(np.int64),
                                   np.full(n, STEP_M), np.zeros(n), np.zeros(n))
                pub.publish(floor_chunk_to_msg(chunk))
                sent.append(f"chunk {first}")
            for at_s in EMPTY_AT_S:
                end = JointTrajectory()
                end.header.stamp = ns_to_time(round(at_s * 1e9))
                end.joint_names = [FLOOR_JOINT]
                pub.publish(end)
                sent.append(f"empty {at_s}")
        done.wait(30.0)  # keep the writer (reliable) until the run is over
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_injected_floor_chunks_and_empty_markers_are_rejected(tmp_path: Path) -> None:
    env = ros_env()
    done = threading.Event()
    sent: list[str] = []
    intruder = threading.Thread(target=_inject, args=(env, done, sent), daemon=True)
    intruder.start()
    try:
        result, err = launch("scenario.launch.yaml", {
            "controller": "skyhook", "profile": "bell412-noise", "duration_s": DURATION_S,
            "bag_dir": tmp_path, "bag_name": "run", "summary_path": tmp_path / "s.json",
        }, env)
    finally:
        done.set()
        intruder.join(timeout=10)
    messages = ROUNDS * (len(INJECTED) + len(EMPTY_AT_S))
    assert len(sent) == messages, sent
    summary: dict[str, Any] = json.loads((tmp_path / "s.json").read_text())
    assert summary["steps"] == N, summary  # no empty trajectory ended the run early
    # every injected message was seen and refused (none can have been used: see below)
    assert summary["rejected_floor_chunks"] == messages, summary
    assert summary["rejected_floor_samples"] == ROUNDS * sum(n for _, n in INJECTED), summary
    assert summary["bad_messages"] == messages, summary
    assert summary["level"] == "warn", summary  # counted and reported, not silent
    assert "floor chunk of 50 samples rejected" in err, err[-3000:]
    assert result["returncode"] == 0, err[-3000:]
    rec = read_recording(tmp_path / "run")
    offline = simulate(make_excitation("bell412-noise", DURATION_S, RATE_HZ, 0),
                       make_controller("skyhook"), SimulationConfig(), engine="step")
    np.testing.assert_allclose(rec.head_accel_m_per_s2, offline.head_accel_m_per_s2,
                               rtol=1e-9, atol=1e-9)
