"""The plant detects a silent coil driver, controller or excitation: faults injected for real.

Each test starts the graph as separate processes (the nodes' own ``python -m`` entry points
via ``tests/_ros_harness.py``: a random domain, their own sessions, all stopped at the end),
lets it run healthily, then SIGKILLs or SIGSTOPs one node and checks what the plant does:

- lock-step: the run ends ``command_timeout_s`` after the fault plus the stop, with exit
  status 1, and the summary names the silent node and the step (it never stalls, never goes
  on with a dead node);
- real time: ERROR in ``/diagnostics`` (read back from the recorded bag) within a few
  periods of the loss, naming the resolved topic, then the run ends (exit 1) once the
  silence lasted ``fault_timeout_s``.

The references are independent of the plant: the test's own clock at the injection, the
bag's ``/diagnostics`` and the steps recorded in it.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("rclpy")

from _ros_harness import (
    LAUNCH_DIR,
    ROOT,
    LineProcess,
    launch,
    ros_env,
    silence_in,
    start,
    state_stream_ends_with_the_marker,
    stop,
    wait_for,
)

from mreseat.bags import bag_info, iter_messages
from mreseat.plant_loop.silence import SILENCE_PERIODS

pytestmark = [pytest.mark.ros, pytest.mark.slow]

RATE_HZ = 1000.0


class Node(LineProcess):
    """A node process (its ``python -m`` entry point) whose output is read as it comes."""

    def __init__(self, name: str, module: str, env: dict[str, str], *params: str,
                 remaps: tuple[str, ...] = ()) -> None:
        args = [x for p in params for x in ("-p", p)] + [x for r in remaps for x in ("-r", r)]
        super().__init__(name, [sys.executable, "-m", module, "--ros-args", *args], env)


class Graph:
    """excitation, plant, controller, coil driver (and recorder), one process each."""

    def __init__(self, tmp: Path, time_mode: str, *, record: bool = True,
                 plant_params: tuple[str, ...] = ()) -> None:
        self.env = ros_env()
        self.summary_path = tmp / "summary.json"
        self.bag = tmp / "run"
        mode = f"time_mode:={time_mode}"
        self.nodes: dict[str, Node] = {}
        try:
            if record:
                self._add("recorder", "recorder_node", f"output_dir:={tmp}", "bag_name:=run")
            self._add("controller", "controller_node", "controller:=skyhook")
            self._add("coil_driver", "coil_driver_node", "model:=ideal")
            self._add("excitation", "excitation_node", mode, "duration_s:=120.0",
                      "profile:=bell412-noise")
            self._add("plant", "plant_node", mode, f"summary_path:={self.summary_path}",
                      "publish_sensor_topics:=false", *plant_params)
        except BaseException:
            self.stop()
            raise

    def _add(self, name: str, module: str, *params: str) -> None:
        self.nodes[name] = Node(name, f"mreseat.nodes.{module}", self.env, *params)

    def __getitem__(self, name: str) -> Node:
        return self.nodes[name]

    def wait_stepping(self, run_s: float) -> None:
        """Until the plant steps, then ``run_s`` more seconds of healthy running."""
        assert wait_for(lambda: self["plant"].saw("stepping"), 90.0), self.output()
        time.sleep(run_s)
        assert self["plant"].proc.poll() is None, self.output()

    def wait_plant_exit(self, timeout_s: float) -> tuple[int, float]:
        """The plant's exit code and when it exited (monotonic [s])."""
        proc = self["plant"].proc
        assert wait_for(lambda: proc.poll() is not None, timeout_s), self.output()
        return int(proc.returncode), time.monotonic()

    def summary(self) -> dict[str, Any]:
        return json.loads(self.summary_path.read_text())

    def output(self) -> str:
        return "\n".join(f"--- {n}:\n{''.join(node.lines)[-2500:]}"
                         for n, node in self.nodes.items())

    def stop(self) -> None:
        """Every process stopped (the recorder last: it closes the bag)."""
        for name, node in self.nodes.items():
            if name != "recorder":
                node.stop()
        if "recorder" in self.nodes:
            self.nodes["recorder"].stop()


def plant_statuses(bag: Path) -> list[tuple[float, int, str, dict[str, str]]]:
    """The plant's ``/diagnostics`` in the bag: (stamp [s, wall clock], level, message,
    values)."""
    out = []
    for _, _, msg in iter_messages(bag, "/diagnostics"):
        for status in msg.status:
            if status.name.endswith("plant"):
                stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
                values = {kv.key: kv.value for kv in status.values}
                out.append((stamp, int(status.level), status.message, values))
    return out


ERROR = 2


# ---------------------------------------------------------------------------- lock-step
@pytest.mark.lockstep
def test_lockstep_a_killed_coil_driver_ends_the_run_naming_it_and_the_step(
        tmp_path: Path) -> None:
    graph = Graph(tmp_path, "lockstep", record=False, plant_params=("command_timeout_s:=2.0",))
    try:
        graph.wait_stepping(3.0)
        graph["coil_driver"].signal(signal.SIGKILL)
        killed = time.monotonic()
        code, ended = graph.wait_plant_exit(2.0 + 10.0)
    finally:
        graph.stop()
    out = graph.output()
    print(f"lock-step coil driver SIGKILL -> the plant exited after {ended - killed:.3f} s")
    assert code == 1, out
    # never stalled: the fault decided command_timeout_s after the last reply, then the stop
    assert ended - killed < 2.0 + 5.0, out
    summary = graph.summary()
    assert summary["fault_node"] == "coil_driver", summary
    assert summary["fault_topic"] == "/coil/current"
    step = summary["fault_step"]
    # the state of the last step taken got no reply; every earlier one did
    assert step == summary["steps"] - 1 > 100, summary
    assert summary["replies"] == step
    assert summary["error"].startswith(f"lock-step step {step}: coil_driver silent: the "
                                       f"command for the state of step {step} came on "
                                       "/coil/current_cmd, no measured current on "
                                       "/coil/current"), summary
    assert summary["level"] == "error"
    assert summary["late_commands"] == 1
    assert f"lock-step step {step}: coil_driver silent" in "".join(graph["plant"].lines)


def test_lockstep_a_stopped_controller_ends_the_launch_naming_it(tmp_path: Path) -> None:
    """Through ``mreseat launch``: the controller SIGSTOPped (the launcher sees nothing
    exit), the plant ends the run, the launch ends non-zero."""
    env = ros_env()
    summary_path = tmp_path / "s.json"
    cmd = [sys.executable, "-m", "mreseat", "launch", str(LAUNCH_DIR / "scenario.launch.yaml"),
           "controller:=skyhook", "duration_s:=600", "record:=false",
           "command_timeout_s:=2.0", f"summary_path:={summary_path}", "--json",
           "--timeout-s", "120"]
    launcher = subprocess.Popen(cmd, env=env, cwd=ROOT, start_new_session=True, text=True,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    err_lines: list[str] = []  # the nodes' logs, read as they come
    reader = threading.Thread(target=lambda: err_lines.extend(iter(launcher.stderr.readline, "")),
                              daemon=True)  # type: ignore[union-attr]
    reader.start()
    controller: int | None = None
    try:
        def find_controller() -> int | None:
            for pid in os.listdir("/proc"):
                if not pid.isdigit():
                    continue
                try:
                    cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
                    ppid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
                except (OSError, IndexError, ValueError):
                    continue
                if ppid == launcher.pid and b"mreseat.nodes.controller_node" in cmdline:
                    return int(pid)
            return None

        assert wait_for(lambda: find_controller() is not None, 30.0)
        controller = find_controller()
        assert controller is not None
        # start-up (about 3 s here, more under load), then a few seconds of stepping: the
        # controller is stopped mid-run, not before step 0's reply
        assert wait_for(lambda: any("stepping" in line for line in err_lines), 90.0)
        time.sleep(3.0)
        assert launcher.poll() is None
        os.kill(controller, signal.SIGSTOP)
        stopped = time.monotonic()
        # the plant decides after command_timeout_s, the launcher then stops the graph; the
        # stopped controller is continued as soon as the plant has written its summary
        assert wait_for(summary_path.is_file, 2.0 + 10.0)
        decided = time.monotonic()
        os.kill(controller, signal.SIGCONT)
        launcher.wait(timeout=30)  # its stdout: one JSON document, far below a pipe's buffer
        ended = time.monotonic()
    finally:
        if controller is not None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(controller, signal.SIGCONT)
        if launcher.poll() is None:
            os.killpg(launcher.pid, signal.SIGINT)
            launcher.wait(timeout=30)
    assert launcher.stdout is not None
    out = launcher.stdout.read()
    reader.join(timeout=5)
    err = "".join(err_lines)
    print(f"lock-step controller SIGSTOP -> the plant's summary after {decided - stopped:.3f} s,"
          f" the launch ended after {ended - stopped:.3f} s")
    result = json.loads([line for line in out.splitlines() if line.startswith("{")][-1])
    assert result["returncode"] == 1, err[-3000:]
    assert result["exit_codes"]["plant"] == 1, result
    assert decided - stopped < 2.0 + 3.0, err[-3000:]
    assert ended - stopped < 2.0 + 15.0, err[-3000:]
    summary = json.loads(summary_path.read_text())
    step = summary["fault_step"]
    assert summary["fault_node"] == "controller", summary
    assert summary["error"] == summary["status"]
    assert summary["error"].startswith(f"lock-step step {step}: controller silent: no command "
                                       f"on /coil/current_cmd for the state of step {step}")
    assert step == summary["steps"] - 1 > 100
    assert f"controller silent: no command on /coil/current_cmd for the state of step {step}" \
        in err


@pytest.mark.lockstep
def test_lockstep_a_lost_reply_ends_the_run_at_its_step(tmp_path: Path) -> None:
    """A driver (the stand-in, through hil.launch.yaml) that never answers its 50th setpoint:
    the run ends there, naming the driver and step 49; nothing is stepped on a held current
    (the previous tree held it and went on, rc 0)."""
    env = ros_env()
    cmd_topic, cur_topic = "/lossy/setpoint_a", "/lossy/current_a"
    driver = start([sys.executable, str(ROOT / "tests" / "standin_coil_driver.py"),
                    "--command-topic", cmd_topic, "--current-topic", cur_topic,
                    "--drop-every", "50"], env)
    try:
        result, err = launch("hil.launch.yaml", {
            "driver_command_topic": cmd_topic, "driver_current_topic": cur_topic,
            "time_mode": "lockstep", "controller": "skyhook", "duration_s": 0.5,
            # the default 2 s: a shorter timeout is hit by healthy steps on this loaded VM
            # (lock-step round trips up to 0.28 s measured)
            "command_timeout_s": 2.0, "bag_dir": tmp_path, "bag_name": "lossy",
            "summary_path": tmp_path / "s.json",
        }, env)
    finally:
        driver_out = stop(driver)
    assert result["returncode"] == 1, err[-3000:] + driver_out[-2000:]
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["steps"] == 50, summary  # state 49 got no reply: no step 50
    assert (summary["fault_node"], summary["fault_step"]) == ("coil_driver", 49), summary
    assert summary["fault_topic"] == cur_topic
    assert summary["replies"] == 49
    assert summary["commands_seen"] == 50  # the monitor follows the driver's remap
    assert summary["error"].startswith(
        f"lock-step step 49: coil_driver silent: the command for the state of step 49 came "
        f"on {cmd_topic}, no measured current on {cur_topic}"), summary
    counts = {t: v["count"] for t, v in bag_info(tmp_path / "lossy")["topics"].items()}
    assert counts["/suspension/state"] == 50 + 1, counts  # + the end-of-run marker
    assert state_stream_ends_with_the_marker(tmp_path / "lossy")
    assert counts[cmd_topic] >= 50, counts  # + the controller's fail-safe 0 A, if any
    assert counts[cur_topic] >= 49, counts  # + the driver's ramp to 0 A on its stop


# ---------------------------------------------------------------------------- real time
def _realtime_fault(tmp_path: Path, victim: str) -> tuple[Graph, float, float]:
    """Real-time graph, ``victim`` SIGKILLed after 3 s of stepping; returns the graph, the
    kill time (wall clock [s]) and how long after the kill the plant exited [s]."""
    graph = Graph(tmp_path, "realtime")
    try:
        graph.wait_stepping(3.0)
        killed_wall, killed = time.time(), time.monotonic()
        graph[victim].signal(signal.SIGKILL)
        code, ended = graph.wait_plant_exit(10.0)
        assert code == 1, graph.output()
    finally:
        graph.stop()
    return graph, killed_wall, ended - killed


def test_realtime_a_killed_coil_driver_is_an_error_within_periods_then_ends_the_run(
        tmp_path: Path) -> None:
    graph, killed, exit_after_s = _realtime_fault(tmp_path, "coil_driver")
    out = graph.output()
    summary = graph.summary()
    assert summary["fault_node"] == "coil_driver", summary
    assert summary["fault_topic"] == "/coil/current"
    assert "coil_driver silent: no message on /coil/current for" in summary["error"]
    assert "longer than fault_timeout_s (0.5 s)" in summary["error"]
    assert summary["silences_coil_driver"] >= 1  # + any stall of the loaded VM before
    assert exit_after_s < 0.5 + 3.0, out
    statuses = plant_statuses(graph.bag)
    assert any(s[0] < killed for s in statuses), statuses  # recorded before the kill too
    # the first ERROR after the kill names the driver, within a few periods: 50 ticks without
    # a current (50 ms on time), published at the tick that made them 50, plus the delivery;
    # ticks that the loaded VM delayed (the plant's own measure) add their lateness
    errors = [s for s in statuses if s[1] == ERROR and s[0] > killed]
    assert errors, statuses
    first_s, _, message, values = errors[0]
    assert message.startswith("coil_driver silent: no message on /coil/current for "), message
    silent_s, ticks, lateness_s = silence_in(message)
    print(f"coil driver SIGKILL -> ERROR in /diagnostics after {first_s - killed:.3f} s "
          f"({ticks} ticks in {silent_s:.3f} s: {lateness_s:.3f} s late); "
          f"the plant exited {exit_after_s:.3f} s after the kill")
    assert ticks == SILENCE_PERIODS, message  # detected at the 50th tick, not later
    assert first_s - killed < 0.3 + lateness_s, (first_s - killed, message)
    assert values["level"] == "error"
    assert bag_info(graph.bag)["topics"]["/suspension/state"]["count"] > 2000


def test_realtime_a_killed_excitation_is_an_error_then_ends_the_run(tmp_path: Path) -> None:
    """The floor is streamed ahead: the plant runs on the buffered samples, and reports the
    excitation once they are used up and 50 ticks in a row had no sample."""
    graph, killed, exit_after_s = _realtime_fault(tmp_path, "excitation")
    summary = graph.summary()
    assert summary["fault_node"] == "excitation", summary
    assert summary["fault_topic"] == "/floor/trajectory"
    assert "excitation silent: no floor sample for the step on /floor/trajectory for" in \
        summary["error"]
    assert summary["silences_excitation"] == 1
    statuses = plant_statuses(graph.bag)
    errors = [s for s in statuses if s[1] == ERROR and s[0] > killed
              and s[2].startswith("excitation")]
    assert errors, statuses
    first_s, _, message, values = errors[0]
    print(f"excitation SIGKILL -> ERROR in /diagnostics after {first_s - killed:.3f} s "
          f"(the buffered floor used up first); the plant exited {exit_after_s:.3f} s after "
          "the kill")
    assert message.startswith("excitation silent: no floor sample for the step on "
                              "/floor/trajectory for "), message
    # the buffer ahead of the plant: at most the excitation's lead (its clock starts when
    # the plant subscribes, before the plant's settle of 1 s) plus its 0.2 s lookahead
    assert 0.0 < first_s - killed < 1.0 + 0.2 + 1.0, first_s - killed
    underruns = int(values["floor_underruns"])
    assert underruns >= 50, values  # 50 ticks in a row without a sample
    assert exit_after_s < 1.0 + 0.2 + 0.5 + 3.0
