"""Two hosts: the plant and the coil driver on two network "hosts", the link cut mid-run.

Issue 11's two-host test. Two network namespaces joined by a veth pair
(``tests/_netns.py``: created by the test as root, removed afterwards even on failure;
skipped, with the reason printed, only where namespaces cannot be created): namespace A
holds the excitation, the plant, the controller and a recorder, namespace B the simulated
coil driver (real time, its 20 ms ``command_timeout_s`` watchdog; the ideal coil, and the
lag coil with its 200 A/s ramp to 0 A) and a second recorder of what B sees
(``coil/current_cmd`` as the driver receives it, ``coil/current`` as it publishes it,
``/diagnostics``; log time = reception wall time). The coil driver runs SCHED_FIFO 60 and
B's recorder, the test's clock for it, SCHED_FIFO 50 (``scheduling:=realtime`` runs the
loop's nodes at 50; docs/safety.md: at the ordinary priority the
driver's watchdog misses its time under load): at the ordinary priority on this loaded
VM the driver once tripped 102 ms after its last command (its process not scheduled) and
the recorders received in bursts, up to 0.2 s late. The plant, the controller and A's
recorder keep the ordinary priority: with five or six FIFO processes on the two vCPUs
(beside other tests' FIFO processes) all of them, the driver included, stalled together
for 30-60 ms at a time (the signature of the kernel's RT throttling, 95 % of each second,
which dmesg reported active).
After ~2 s of healthy real-time stepping the driver's end of the link (in B) is taken down
for ~1 s, then up again. The plant runs with ``fault_timeout_s`` 10 s, longer than the
outage, so the run survives it.

DDS across the two namespaces:

- ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` (multicast discovery). ``LOCALHOST`` would not
  cross the link; inside the two private namespaces the veth is the only interface besides
  ``lo``, so the subnet is these two namespaces and nothing else (the random
  ``ROS_DOMAIN_ID`` of the harness keeps concurrent tests apart as well).
- ``FASTDDS_BUILTIN_TRANSPORTS=UDPv4``: Fast DDS's shared-memory transport (``/dev/shm``
  is the same in both namespaces) would carry the samples between participants it takes
  for one host, past the veth. Fast DDS 2.14.5 under rmw_fastrtps_cpp 8.4.3 honours the
  variable: a node started with it maps no ``/dev/shm/fastrtps_*`` segment, one without it
  maps two (checked here; the test asserts it for every node). Measured, the default
  transports also crossed the veth between the two namespaces (about 1.2 packets per
  sample either way), but that rests on how Fast DDS decides "same host"; UDP only does
  not. The test asserts that the link's packet counters grew, that the driver received no
  command while the link was down and that its watchdog tripped: the outage really
  interrupted the traffic.
- The namespaces are returned once both veth ends are operationally up
  (``tests/_netns.py``): a participant started earlier saw no veth and never discovered
  the other namespace (intermittently, measured).

The references are independent of the nodes' claims: the test's own wall clock at the
link's down and up, the two bags' time stamps (B: when the commands and currents were seen
in B; A: the plant's ``/diagnostics`` header stamps, the states stepped) and the driver's
log. Asserted: the driver's measured current is 0 A within ``command_timeout_s`` + the
ramp ``I / S`` + 2 periods (the bound of ``mreseat/nodes/coil_driver_node.py``; the ideal
coil: no ramp) + a wake-up allowance after the last command it received, ramping down by
at most ``S dt`` per period (the lag coil: in at least ``ceil(I / (S dt))`` steps), and
stays 0 A until commands
return; the driver logged the trip naming its command topic and was ERROR in
``/diagnostics``; the plant reported the silent driver (ERROR naming ``/coil/current``)
within a few periods of the outage; after the link returns commands reach the driver
again, it follows them (its log says so), the plant's currents flow again and its status
is no longer ERROR, the states were stepped throughout, and the run ends (exit 0); no
process is left and the namespaces are gone. Printed, not asserted (a node behaviour this
test found, docs/node_graph.md "The driver on another host"): the controller in A stalls
while the driver is unreachable, since its reliable command writer blocks in ``publish()``
once its history is full of unacknowledged samples.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("rclpy")

from _netns import NetnsPair, netns_pair, netns_unavailable, ns_list
from _ros_harness import LineProcess, ros_env, silence_in, wait_for

from mreseat.bags import iter_messages
from mreseat.plant_loop.silence import SILENCE_PERIODS

pytestmark = [pytest.mark.ros, pytest.mark.slow]

RATE_HZ = 1000.0
PERIOD_S = 1.0 / RATE_HZ
COMMAND_TIMEOUT_S = 0.02
"""The simulated driver's watchdog (its default in real time)."""
HEALTHY_S = 2.0
"""Healthy stepping before the outage [s]."""
OUTAGE_S = 1.0
"""How long the link is down [s]."""
AFTER_S = 3.0
"""Stepping after the link returns, before the run's end [s]."""
FAULT_TIMEOUT_S = 10.0
"""The plant's fault timeout: longer than the outage, so the run survives it."""
WAKE_UP_ALLOWANCE_S = 0.03
"""Scheduling delay allowed on top of the driver's bound, on this loaded 2-vCPU VM: the
driver's timer wake-up and the B recorder's reception of both messages."""
REPORT_WITHIN_S = 0.3
"""The plant's ERROR after the last command crossed the link: 50 ticks (50 ms) without a
current and the delivery (the same allowance as tests/test_plant_faults.py), plus the lateness
of those 50 ticks that the plant measured itself (its ticks, not the wall clock, count)."""
ERROR = 2
LAG_SLEW_A_PER_S = 200.0
"""The lag model's slew limit (the driver's default ``slew_rate_a_per_s``), the rate of its
ramp to 0 A."""
FIFO_PRIORITY = 50
"""SCHED_FIFO priority of B's recorder (the value of config/scheduling_realtime.yaml; the
test runs as root, as the namespaces need)."""
DRIVER_FIFO_PRIORITY = 60
"""The coil driver's: above the rest, so that it is not kept waiting by the other FIFO
processes (at 50 like the others it once received its commands 51 ms after B's recorder
did, at a load average of 14)."""
OFF_CURRENT_A = 0.5
"""The skyhook's off current: the commands are 0.5 or 2 A, so the driver's 0 A is its
fail-safe, never a command."""


Node = LineProcess
"""A process (a node inside a namespace) whose output is read line by line as it comes."""


def dds_env() -> dict[str, str]:
    """The harness's environment (random domain), with discovery across the link and UDP
    only (module docstring)."""
    env = ros_env()
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SUBNET"
    env["FASTDDS_BUILTIN_TRANSPORTS"] = "UDPv4"
    env.pop("ROS_STATIC_PEERS", None)
    return env


class TwoHostGraph:
    """Excitation, plant, controller and recorder in namespace A; coil driver and recorder
    in namespace B; one process each."""

    def __init__(self, pair: NetnsPair, tmp: Path, duration_s: float, model: str) -> None:
        self.pair = pair
        self.env = dds_env()
        self.summary_path = tmp / "summary.json"
        self.bag_a = tmp / "a"
        self.bag_b = tmp / "b"
        self.nodes: dict[str, Node] = {}
        rt = "time_mode:=realtime"
        fifo = f"thread_priority:={FIFO_PRIORITY}"  # as scheduling:=realtime (module doc)
        try:
            self._add("recorder_b", pair.ns_b, "recorder_node", fifo, f"output_dir:={tmp}",
                      "bag_name:=b", "log_time:=wall",
                      "topics:=['/coil/current_cmd', '/coil/current', '/diagnostics']")
            self._add("coil_driver", pair.ns_b, "coil_driver_node", rt,
                      f"thread_priority:={DRIVER_FIFO_PRIORITY}",
                      f"model:={model}",
                      f"command_timeout_s:={COMMAND_TIMEOUT_S}")
            self._add("recorder", pair.ns_a, "recorder_node", f"output_dir:={tmp}",
                      "bag_name:=a", "log_time:=wall")
            # never 0 A while healthy: every loss of the commands trips the watchdog
            self._add("controller", pair.ns_a, "controller_node", rt,
                      "controller:=skyhook",
                      f"options:='{{off_current_a: {OFF_CURRENT_A}}}'")
            self._add("excitation", pair.ns_a, "excitation_node", rt, "duration_s:=120.0",
                      "profile:=bell412-noise")
            self._add("plant", pair.ns_a, "plant_node", rt,
                      f"duration_s:={duration_s}",
                      f"summary_path:={self.summary_path}", "publish_sensor_topics:=false",
                      f"fault_timeout_s:={FAULT_TIMEOUT_S}")
        except BaseException:
            self.stop()
            raise

    def _add(self, name: str, ns: str, module: str, *params: str) -> None:
        args = [x for p in params for x in ("-p", p)]
        cmd = [sys.executable, "-m", f"mreseat.nodes.{module}", "--ros-args", *args]
        self.nodes[name] = Node(name, self.pair.command(ns, cmd), self.env)

    def __getitem__(self, name: str) -> Node:
        return self.nodes[name]

    def output(self) -> str:
        return "\n".join(f"--- {n}:\n{''.join(node.lines)[-2500:]}"
                         for n, node in self.nodes.items())

    def stop(self) -> None:
        """Every process stopped (the recorders last: they close the bags)."""
        for name, node in self.nodes.items():
            if not name.startswith("recorder"):
                node.stop()
        for name, node in self.nodes.items():
            if name.startswith("recorder"):
                node.stop()


def link_packets(pair: NetnsPair) -> int:
    """Packets received plus sent by A's end of the veth pair."""
    stats = Path(f"/sys/class/net/{pair.veth_a}/statistics")
    cmd = pair.command(pair.ns_a, ["cat", str(stats / "rx_packets"), str(stats / "tx_packets")])
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, timeout=10).stdout
    return sum(int(x) for x in out.split())


def shm_mappings(pid: int) -> int:
    """How many Fast DDS shared-memory segments (``/dev/shm/fastrtps_*``) ``pid`` maps."""
    try:
        maps = Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return 0
    return sum("/dev/shm/fastrtps" in line for line in maps.splitlines())


def floats(bag: Path, topic: str) -> list[tuple[float, float]]:
    """``(log time [s], data)`` of a ``std_msgs/Float64`` topic."""
    return [(1e-9 * t, float(msg.data)) for t, _, msg in iter_messages(bag, topic)]


def statuses(bag: Path, node: str) -> list[tuple[float, int, str]]:
    """``(header stamp [s, wall clock], level, message)`` of ``node``'s ``/diagnostics``."""
    out = []
    for _, _, msg in iter_messages(bag, "/diagnostics"):
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        out += [(stamp, int(s.level), s.message) for s in msg.status if s.name.endswith(node)]
    return out


def driver_values(bag: Path, stamp_s: float) -> dict[str, str]:
    """The values of the coil driver's ``/diagnostics`` status stamped ``stamp_s``."""
    for _, _, msg in iter_messages(bag, "/diagnostics"):
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        for status in msg.status:
            if status.name.endswith("coil_driver") and stamp == stamp_s:
                return {kv.key: kv.value for kv in status.values}
    msg = f"no coil_driver status stamped {stamp_s}"
    raise AssertionError(msg)


def log_time(line: str) -> float:
    """The wall time [s] of an rclpy log line (``[ERROR] [1797449034.108146512] [...]``;
    0 for another line)."""
    parts = line.split("] [", 2)
    try:
        return float(parts[1])
    except (IndexError, ValueError):
        return 0.0


@pytest.fixture
def pair() -> Iterator[NetnsPair]:
    reason = netns_unavailable()
    if reason:
        print(f"two-host test skipped: {reason}")
        pytest.skip(reason)
    with netns_pair() as created:
        yield created
    assert not created.exists(), "the namespaces were not removed"


# the lag coil (a ramp at the slew limit); the ideal coil's immediate 0 A is covered by
# tests/test_coil_driver_failsafe.py (one graph run per file keeps the suite under 10 min)
@pytest.mark.parametrize("model", ["lag"])
def test_link_down_between_plant_and_driver_trips_the_driver_to_0a_and_the_loop_resumes(
        pair: NetnsPair, tmp_path: Path, model: str) -> None:
    graph = TwoHostGraph(pair, tmp_path, HEALTHY_S + OUTAGE_S + AFTER_S, model)
    try:
        assert wait_for(lambda: graph["plant"].saw("stepping"), 60.0), graph.output()
        time.sleep(HEALTHY_S)
        assert graph["plant"].proc.poll() is None, graph.output()
        packets_before = link_packets(pair)
        # the link is certainly down from down_done_s to up_s (the ip commands take a while)
        down_s = time.time()
        pair.set_link(pair.ns_b, up=False, fifo_priority=DRIVER_FIFO_PRIORITY)
        down_done_s = time.time()
        time.sleep(OUTAGE_S)
        up_s = time.time()
        pair.set_link(pair.ns_b, up=True, fifo_priority=DRIVER_FIFO_PRIORITY)
        shm = {name: shm_mappings(node.proc.pid) for name, node in graph.nodes.items()
               if node.proc.poll() is None}
        ended = wait_for(lambda: graph["plant"].proc.poll() is not None, AFTER_S + 15.0)
        code = graph["plant"].proc.returncode
    finally:
        graph.stop()
        left = pair.pids()
    out = graph.output()
    assert ended, out
    assert not left, f"processes left in the namespaces: {left}"
    assert code == 0, out
    assert packets_before > 1000, packets_before  # the link carried the traffic
    assert len(shm) == len(graph.nodes), shm  # every node, running after the outage
    assert not any(shm.values()), shm  # UDP only: no shared-memory transport

    # --- B: the driver's own view: the commands it received, the currents it published
    cmds = floats(graph.bag_b, "/coil/current_cmd")
    currents = floats(graph.bag_b, "/coil/current")
    before = [c for c in cmds if c[0] < up_s]
    assert len(before) > 0.1 * HEALTHY_S * RATE_HZ, len(before)  # stepping reached B
    last_cmd_s, last_cmd_a = before[-1]
    resumed = [c for c in cmds if c[0] > up_s]
    assert resumed, "no command reached the driver after the link returned\n" + out
    first_back_s = resumed[0][0]
    # The driver's 0 A of the outage: the run of 0 A currents that lasts until commands
    # come back, and the ramp down to it (each step at most S dt: the ideal coil at once).
    # The times are the B recorder's receptions; under load the driver's own may differ by a
    # few ms either way (WAKE_UP_ALLOWANCE_S); the driver's own account is checked below.
    after = [c for c in currents if last_cmd_s < c[0] < first_back_s]
    assert after, currents[-20:]
    nonzero = [k for k, c in enumerate(after) if c[1] != 0.0]
    first_zero = nonzero[-1] + 1 if nonzero else 0
    held = after[first_zero:]  # 0 A for the rest of the outage
    assert held, after[-20:]
    zero_after_s = held[0][0] - last_cmd_s
    start = first_zero
    while start > 0 and after[start - 1][1] >= after[start][1]:
        start -= 1
    ramp = [c[1] for c in after[start:first_zero + 1]]  # from its top down to 0 A
    slew_a_per_s = LAG_SLEW_A_PER_S if model == "lag" else math.inf
    bound_s = COMMAND_TIMEOUT_S + ramp[0] / slew_a_per_s + 2 * PERIOD_S + WAKE_UP_ALLOWANCE_S
    print(f"two hosts: link down for {up_s - down_s:.3f} s; the driver's last command "
          f"{1e3 * (last_cmd_s - down_s):.1f} ms after the down ({last_cmd_a:.3f} A), its "
          f"{model} coil: 0 A {1e3 * zero_after_s:.1f} ms after that command, ramped from "
          f"{ramp[0]:.3f} A in {len(ramp) - 1} steps (bound {1e3 * bound_s:.1f} ms),"
          f" {len(held)} currents published at 0 A, then the first command back "
          f"{1e3 * (first_back_s - up_s):.1f} ms after the up ({len(resumed)} after it)")
    # the outage cut the commands: the last one came before the link went down (plus what
    # was in flight), none during it
    assert last_cmd_s < down_done_s + 0.05, last_cmd_s - down_done_s
    assert last_cmd_a >= OFF_CURRENT_A, last_cmd_a
    assert zero_after_s <= bound_s, (zero_after_s, bound_s)
    falls = [a - b for a, b in itertools.pairwise(ramp)]
    assert all(0.0 <= f <= slew_a_per_s * PERIOD_S + 1e-9 for f in falls), ramp
    if model == "lag":
        assert len(ramp) - 1 >= math.ceil(ramp[0] / (slew_a_per_s * PERIOD_S) - 1e-9), ramp
    assert len(held) > 0.5 * OUTAGE_S * RATE_HZ, len(held)  # and the driver kept publishing
    assert any(c[1] > 0.0 for c in currents if c[0] > first_back_s), "not following again"

    driver_log = "".join(graph["coil_driver"].lines)
    trips = [line for line in graph["coil_driver"].lines
             if "watchdog: no valid command on '/coil/current_cmd' for" in line
             and down_s < log_time(line) < up_s]
    assert trips, driver_log
    assert "watchdog: valid commands on '/coil/current_cmd' are back" in driver_log, driver_log
    driver_errors = [s for s in statuses(graph.bag_b, "coil_driver")
                     if s[1] == ERROR and down_s < s[0] < up_s]
    assert driver_errors, statuses(graph.bag_b, "coil_driver")
    assert driver_errors[0][2].startswith("watchdog: no valid command on /coil/current_cmd")
    # the driver's own account (published at the trip): how old its last valid command was;
    # B's recorder, the independent clock above, receives beside the driver, a few ms apart
    age_s = float(driver_values(graph.bag_b, driver_errors[0][0])["command_age_s"])
    print(f"two hosts: the driver's ERROR says its last valid command was {1e3 * age_s:.1f} ms "
          "old at the trip")
    assert COMMAND_TIMEOUT_S <= age_s <= COMMAND_TIMEOUT_S + 2 * PERIOD_S + WAKE_UP_ALLOWANCE_S

    # --- A: the plant reported the silent driver, went on stepping, and the loop resumed
    plant = statuses(graph.bag_a, "plant")
    assert any(s[0] < down_s and s[1] != ERROR for s in plant), plant  # healthy before
    # (the message joins every silent input's description with "; ")
    silent_driver = "coil_driver silent: no message on /coil/current for "
    errors = [s for s in plant if s[1] == ERROR and s[0] > down_s and silent_driver in s[2]]
    assert errors, plant
    first_error_s, _, message = errors[0]
    # the link was up until the last command crossed it (B's recorder saw it; the currents
    # crossed the other way until then too): the reference for the plant, independent of
    # the plant and of how long the `ip` command took to return under load
    print(f"two hosts: the plant's ERROR {1e3 * (first_error_s - last_cmd_s):.1f} ms after the "
          f"last command crossed the link: {message!r}; its last status: {plant[-1][2]!r}")
    summary: dict[str, Any] = json.loads(graph.summary_path.read_text())
    load = (f"plant: {summary.get('deadline_misses_per_10000')} deadline misses per 10000 "
            f"steps; load average {os.getloadavg()[0]:.1f}")
    _, ticks, lateness_s = silence_in(message)
    assert ticks == SILENCE_PERIODS, message  # detected at the 50th tick, not later
    assert first_error_s - last_cmd_s < REPORT_WITHIN_S + lateness_s, (
        first_error_s - last_cmd_s, message, load)
    # Not asserted, reported: the controller (in A) stalls while the driver is unreachable
    # (its reliable command writer blocks in publish() once its history is full of samples
    # the driver never acknowledged), so the plant also reports the controller silent.
    a_cmds = [t for t, _ in floats(graph.bag_a, "/coil/current_cmd") if down_s < t < up_s]
    stall = max((b - a for a, b in zip([down_s, *a_cmds], [*a_cmds, up_s], strict=True)))
    print(f"two hosts: the controller's longest pause in A during the outage {1e3 * stall:.0f} ms"
          f" ({len(a_cmds)} commands in {up_s - down_s:.3f} s)")
    assert plant[-1][0] > up_s, plant[-1]
    assert plant[-1][1] != ERROR, plant[-1]  # resumed: WARN (it was silent) at worst
    a_currents = [c for c in floats(graph.bag_a, "/coil/current") if c[0] > up_s]
    assert any(c[1] > 0.0 for c in a_currents), "no current from the driver after the outage"
    resumes = [log_time(line) for line in graph["plant"].lines
               if "coil_driver resumed on /coil/current at step" in line
               and log_time(line) > up_s]
    assert resumes, "".join(graph["plant"].lines)
    print(f"two hosts: after the up, the first current in A {1e3 * (a_currents[0][0] - up_s):.1f}"
          f" ms, the plant's 'coil_driver resumed' {1e3 * (resumes[0] - up_s):.1f} ms")
    states = [t for t, _, _ in iter_messages(graph.bag_a, "/suspension/state")]
    during = [t for t in states if down_s * 1e9 < t < up_s * 1e9]
    assert len(during) > 0.5 * OUTAGE_S * RATE_HZ, len(during)  # stepped through the outage
    assert summary["silences_coil_driver"] >= 1, summary
    assert summary["steps"] == round((HEALTHY_S + OUTAGE_S + AFTER_S) * RATE_HZ), summary


# ---------------------------------------------------------------------------- the helper
def _fail_inside(started: list[subprocess.Popen[bytes]],
                 created: list[NetnsPair]) -> None:
    with netns_pair() as pair:
        created.append(pair)
        started.append(subprocess.Popen(pair.command(pair.ns_b, ["sleep", "60"])))
        assert pair.exists()
        msg = "the body failed"
        raise RuntimeError(msg)


def test_the_namespaces_and_their_processes_are_removed_when_the_body_fails() -> None:
    reason = netns_unavailable()
    if reason:
        print(f"two-host helper test skipped: {reason}")
        pytest.skip(reason)
    started: list[subprocess.Popen[bytes]] = []
    created: list[NetnsPair] = []
    with pytest.raises(RuntimeError, match="the body failed"):
        _fail_inside(started, created)
    assert started[0].wait(timeout=5) == -signal.SIGKILL  # killed by the teardown
    assert not created[0].exists()
    # a pair whose creator died before its teardown is removed by the next one
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale = f"mreseat_p{dead.pid}x00_a"
    subprocess.run(["ip", "netns", "add", stale], check=True, timeout=10)
    try:
        assert stale in ns_list()
        with netns_pair():
            assert stale not in ns_list()
    finally:
        subprocess.run(["ip", "netns", "del", stale], check=False, capture_output=True,
                       timeout=10)
