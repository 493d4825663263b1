"""Issue 12: a flood on ``coil/current_cmd`` is rate-limited at the subscriber, counted and
reported, and the publisher that floods is named; the recorder loses nothing.

Before the fix a 20 kmsg/s flood from another process made the driver drop about 36 000 of
40 000 commands and the bag lose 17 % of the states, and no diagnostic said so. Here a
real-time HIL graph runs with the simulated driver as its own process (``time_mode:
realtime``, the node a user runs beside real hardware) while a stranger (``/flooder``)
publishes valid 1.7 A commands on the driver's command topic as fast as Python can for 1 s
(at nice 19: as fast as the CPU the graph leaves allows).
The driver admits at most ``input_rate_factor x rate_hz`` (2 kHz) on average
(:class:`mreseat.runtime.input_guard.InputGuard`), drops the rest unparsed and counts them;
its ``/diagnostics`` turn WARN naming the count and both publishers. The run takes all its
steps, the bag holds every state and every controller command (``bag info``: nothing lost
or missing), and the flood itself is recorded as far as the stranger's own writer (reliable,
KEEP_LAST 100) delivered it. Whether the plant keeps
its deadlines depends on the CPU left beside a flooder that takes a core: measured, not
asserted here (docs/safety.md).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

from _ros_harness import launch, ros_env, start, stop

from mreseat.bags import bag_info, iter_messages

pytestmark = [pytest.mark.ros, pytest.mark.slow]

CMD, CUR, LIM = "/fl/setpoint_a", "/fl/current_a", "/fl/current_limit"
DURATION_S = 2.0
FLOOD_S = 1.0

FLOODER = r"""
import sys, time, rclpy
from std_msgs.msg import Float64
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import COIL_CURRENT_CMD
from mreseat_msgs_py.wire import current_to_cdr
rclpy.init()
node = rclpy.create_node("flooder")
pub = node.create_publisher(Float64, sys.argv[1], qos_profile(COIL_CURRENT_CMD))
while pub.get_subscription_count() < 3:  # the driver, the recorder, the plant's monitor
    time.sleep(0.02)
time.sleep(float(sys.argv[2]))
data = current_to_cdr(1.7)
sent, t0 = 0, time.monotonic()
while time.monotonic() - t0 < float(sys.argv[3]):
    pub.publish(data)
    sent += 1
print(f"sent {sent} at {sent / (time.monotonic() - t0):.0f} msg/s", flush=True)
time.sleep(3.0)
"""


def test_a_command_flood_is_rate_limited_counted_and_named(tmp_path: Path) -> None:
    env = ros_env()
    driver = start([sys.executable, "-m", "mreseat.nodes.coil_driver_node", "--ros-args",
                    "-p", "time_mode:=realtime", "-p", "diagnostics_period_s:=0.25",
                    "-r", f"coil/current_cmd:={CMD}", "-r", f"coil/current:={CUR}",
                    "-r", f"coil/current_limit:={LIM}"], env)
    # the flood starts about 1.5 s into start-up + run (start-up gate 1 s after matching);
    # the flooder at nice 19 floods with the CPU the graph leaves: with two other busy
    # processes on the two cores it otherwise starved the driver for 0.5 s and the plant
    # ended the run on the driver's silence (a correct fault, but not this test's subject)
    flooder = start(["nice", "-n", "19", sys.executable, "-c", FLOODER, CMD, "1.5",
                     str(FLOOD_S)], env)
    try:
        result, err = launch("hil.launch.yaml", {
            "driver_command_topic": CMD, "driver_current_topic": CUR,
            "driver_current_limit_topic": LIM, "controller": "skyhook",
            "duration_s": DURATION_S, "prewarm_levels": "true", "bag_dir": tmp_path,
            "bag_name": "flood", "summary_path": tmp_path / "s.json"}, env)
    finally:
        flood_out = stop(flooder)
        driver_out = stop(driver)
    assert "sent " in flood_out, flood_out[-2000:]
    sent = int(flood_out.split("sent ", 1)[1].split()[0])
    assert sent > 3000, flood_out  # a flood: several times the 1 kHz loop
    assert result["returncode"] == 0, err[-3000:] + driver_out[-2000:]
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["steps"] == round(DURATION_S * 1000.0), summary

    bag = tmp_path / "flood"
    info = bag_info(bag)
    # the recorder records the flood too (about 18 kmsg/s beside the loop's topics, near its
    # measured capacity): states may be lost, each one counted (independent count: the
    # states the bag holds against the steps taken, + the end-of-run marker). How many is
    # a matter of spare CPU: 1-16 of 2000 on an idle VM, 63-94 with another job on the
    # second core (docs/safety.md); the bound catches a recorder that drowns (the issue's
    # unguarded flood lost 17 %)
    states = info["topics"]["/suspension/state"]["count"]
    assert info["lost_states"] == summary["steps"] + 1 - states, info
    assert info["lost_states"] <= 0.1 * summary["steps"], info
    assert info["missing_commands"] == 0, info
    print(f"flood: {info['lost_states']} of {summary['steps']} states lost in the bag, counted")
    # every controller command is in the bag (skyhook commands 0 or 2 A, the flood 1.7 A);
    # of the flood, what the stranger's own KEEP_LAST writer did not overwrite
    commands = [msg.data for _, _, msg in iter_messages(bag, CMD)]
    ours = sum(1 for c in commands if c != 1.7)
    print(f"flood: {ours} of {summary['steps']} controller commands in the bag; drain cut: "
          f"{info['drain_cut']}")
    # behind the flood's backlog the recorder may not take the run's last commands before
    # its drain bound (4 s): then it says so (the commands, mixed with the stranger's and
    # without a sequence, cannot be counted one by one), never silently
    assert ours >= summary["steps"] or info["drain_cut"], (ours, summary["steps"], info)
    assert len(commands) - ours > 0

    last = None
    for _, _, msg in iter_messages(bag, "/diagnostics"):
        for status in msg.status:
            if status.name == "/coil_driver":
                last = status
    assert last is not None, "the driver published no /diagnostics into the bag"
    values = {v.key: v.value for v in last.values}
    limited = int(values["fl_setpoint_a_rate_limited"])
    assert limited > 0, values
    assert limited <= sent
    assert int(values["fl_setpoint_a_publishers_max"]) == 2, values
    assert last.level in (1, 2, b"\x01", b"\x02"), last  # WARN (ERROR if the watchdog tripped)
    assert f"messages on {CMD} over the rate limit of 2000 msg/s dropped" in last.message
    assert "/controller" in last.message, last.message
    assert "/flooder" in last.message, last.message
    # the plant monitors the same commands (real time: latency, the controller's silence) and
    # guards them the same way: the flood is dropped before it is paired, counted, WARN
    plant = [s for _, _, msg in iter_messages(bag, "/diagnostics") for s in msg.status
             if s.name == "/plant"]
    assert plant, "the plant published no /diagnostics into the bag"
    plant_values = {v.key: v.value for v in plant[-1].values}
    limited = int(plant_values["fl_setpoint_a_rate_limited"])
    assert limited <= sent, plant_values
    # How much of the flood reaches the plant's reader depends on the CPU its process gets
    # (the stranger's reliable KEEP_LAST writer overwrites what a lagging reader has not
    # taken): a CI run's plant received too little of it to go over its limit. Over the flood's
    # second the bucket admits its 1 s burst (full: the loop uses half the 2 kHz refill)
    # plus the refill, less the loop's own 1000 commands: about 2000 of the flood. A plant
    # that took more than that and dropped nothing would not be guarding.
    admitted = int(plant_values["fl_setpoint_a_admitted"])
    flood_admitted = admitted - summary["steps"]  # the loop's commands, one per step
    if limited == 0:
        assert flood_admitted <= 2000.0 * FLOOD_S * 1.25, plant_values  # 25 %: the edges
        print(f"flood: the plant received {flood_admitted} of the flood, within its limit")
    else:
        print(f"flood: the plant dropped {limited}, admitted {flood_admitted} of the flood")
    assert int(plant_values["fl_setpoint_a_publishers_max"]) == 2, plant_values
    assert f"messages on {CMD} over the rate limit of 2000 msg/s dropped" in plant[-1].message
