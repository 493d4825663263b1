"""The managed nodes driven through their lifecycle transitions, as separate processes.

Each node runs as ``python -m mreseat.nodes.<x> --ros-args -p autostart:=false`` (its topics
remapped into a namespace of the test's own), and this test's process is its lifecycle
manager: it calls the standard ``lifecycle_msgs`` services (``<node>/change_state``,
``<node>/get_state``) from an rclpy client of its own, independent of the launcher, and
listens to what the node publishes:

- the coil driver (real time, lag model, 200 A/s): unconfigured and inactive it publishes no
  current whatever it is commanded; active it follows 2 A; deactivated while 2 A commands
  keep coming it ramps to 0 A at the slew limit (each received step mean at most ``S dt``
  below the previous one, 0 A within the ramp time + a period of the deactivate's answer)
  and stays there; shutdown ends its process with status 0;
- the controller (lock-step, passive at 1.5 A): inactive it answers no state; active it
  answers each; deactivated it commands 0 A (its three fail-safe commands) and answers no
  further state; activated again it answers again; cleaned up its topics are gone, and it
  configures and activates again;
- a bad parameter makes configure fail (the node stays unconfigured, alive) and its log
  carries the parameter's message; stand-alone (``autostart`` default) the same parameter
  ends the process with status 2 as before;
- ``mreseat launch`` (real time, lag coil): Ctrl-C deactivates the controller, then the
  driver, before any signal (their logs name the deactivate transition, not the signal; the
  summary's ``deactivated_s`` come before every process's exit), and the driver publishes a
  0 A measured current within 50 ms of the SIGINT (issue 11's target), timed by the DDS
  source timestamp an independent listener receives with it (both ends on the host's
  CLOCK_REALTIME; the listener's own queueing of 1 kHz messages is not in it);
- the same launch with the controller SIGSTOPped before the Ctrl-C: its deactivate is not
  answered, the launcher signals it at once and says so (``lifecycle_note``), then
  deactivates the driver all the same: 0 A within the deactivate's 25 ms timeout plus the
  driver's round trip.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from _ros_harness import LAUNCH_DIR, ROOT, late_beyond_period_s, ros_env, start, stop

rclpy = pytest.importorskip("rclpy")

pytestmark = [pytest.mark.ros, pytest.mark.slow]

NS = "/lc"
CMD_TOPIC = f"{NS}/setpoint_a"
CUR_TOPIC = f"{NS}/current_a"
STATE_TOPIC = f"{NS}/state"
DT_S = 0.001  # the nodes' default rate_hz
SLEW_A_PER_S = 200.0  # the lag model's default slew
SCHED_TOLERANCE_S = 0.010
"""Wake-ups of two executors and two DDS hops on a loaded 2-vCPU machine, on top of a bound
(the driver tests' allowance, tests/test_coil_driver_failsafe.py)."""
CTRL_C_TARGET_S = 0.050
"""Issue 11: 0 A within 50 ms of Ctrl-C."""


@dataclass
class Manager:
    """The test's lifecycle manager and listener."""

    node: Any
    executor: Any
    currents: list[tuple[float, float]] = field(default_factory=list)
    """``(monotonic receipt time [s], A)`` on :data:`CUR_TOPIC` (after :meth:`listen`)."""
    commands: list[tuple[float, float]] = field(default_factory=list)
    """The same on :data:`CMD_TOPIC`."""
    published_ns: list[int] = field(default_factory=list)
    """The DDS source timestamps (the publisher's CLOCK_REALTIME) of :attr:`currents`."""
    clients: dict[str, tuple[Any, Any]] = field(default_factory=dict)

    def listen(self, *, currents: bool = False, commands: bool = False) -> None:
        """Subscribe to the measured current and/or the command (reliable, deep queue)."""
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from std_msgs.msg import Float64

        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        if currents:
            def on_current(msg: Any, info: Any) -> None:
                self.currents.append((time.monotonic(), msg.data))
                self.published_ns.append(int(info["source_timestamp"]))

            self.node.create_subscription(Float64, CUR_TOPIC, on_current, qos)
        if commands:
            self.node.create_subscription(
                Float64, CMD_TOPIC, lambda msg: self.commands.append((time.monotonic(),
                                                                      msg.data)), qos)

    def spin(self, duration_s: float, step: Any = None, rate_hz: float = 1000.0) -> None:
        """Spin ``duration_s``, calling ``step()`` at ``rate_hz`` (commands, states)."""
        period = 1.0 / rate_hz
        now = time.monotonic()
        end, next_s = now + duration_s, now
        while (now := time.monotonic()) < end:
            if step is not None and now >= next_s:
                step()
                next_s = max(next_s + period, now)
            self.executor.spin_once(timeout_sec=min(max(next_s - now, 0.0), 0.0005))

    def _client(self, node: str) -> tuple[Any, Any]:
        from lifecycle_msgs.srv import ChangeState, GetState

        if node not in self.clients:
            self.clients[node] = (self.node.create_client(ChangeState, f"{node}/change_state"),
                                  self.node.create_client(GetState, f"{node}/get_state"))
        return self.clients[node]

    def _call(self, client: Any, request: Any, step: Any, timeout_s: float) -> Any:
        future = client.call_async(request)
        deadline = time.monotonic() + timeout_s
        while not future.done() and time.monotonic() < deadline:
            self.spin(0.002, step)
        assert future.done(), f"no answer from {client.srv_name} in {timeout_s} s"
        return future.result()

    def wait_for(self, node: str, timeout_s: float = 60.0) -> None:
        change, get = self._client(node)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if change.service_is_ready() and get.service_is_ready():
                return
            self.spin(0.05)
        pytest.fail(f"{node}'s lifecycle services did not appear")

    def state(self, node: str) -> str:
        from lifecycle_msgs.srv import GetState

        return str(self._call(self._client(node)[1], GetState.Request(), None, 10.0)
                   .current_state.label)

    def change(self, node: str, transition: str, step: Any = None,
               timeout_s: float = 60.0) -> tuple[bool, float, float]:
        """Request ``transition``; ``(success, sent at, answered at)`` (monotonic)."""
        from lifecycle_msgs.srv import ChangeState

        ids = {"configure": 1, "cleanup": 2, "activate": 3, "deactivate": 4}
        request = ChangeState.Request()
        if transition == "shutdown":
            request.transition.label = "shutdown"
        else:
            request.transition.id = ids[transition]
        sent = time.monotonic()
        try:
            response = self._call(self._client(node)[0], request, step, timeout_s)
        except AssertionError as err:  # say whether the node moved (its answer was lost)
            try:
                now = self.state(node)
            except AssertionError:
                now = "unknown: get_state unanswered too"
            msg = f"{err}; {node} is now {now!r} after {transition!r}"
            raise AssertionError(msg) from err
        return bool(response.success), sent, time.monotonic()


@pytest.fixture
def env() -> dict[str, str]:
    return ros_env()


@pytest.fixture
def manager(env: dict[str, str], monkeypatch: pytest.MonkeyPatch) -> Iterator[Manager]:
    from rclpy.executors import SingleThreadedExecutor

    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(env["ROS_DOMAIN_ID"]))
    node = rclpy.create_node("lifecycle_test_manager", context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    # the SingleThreadedExecutor: it passes the message info (the source timestamp)
    m = Manager(node, executor)
    try:
        yield m
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def _node(env: dict[str, str], module: str, *params: str) -> subprocess.Popen[str]:
    remaps = {"coil_driver_node": ["coil/current_cmd:=" + CMD_TOPIC, "coil/current:=" + CUR_TOPIC],
              "controller_node": ["suspension/state:=" + STATE_TOPIC,
                                  "coil/current_cmd:=" + CMD_TOPIC]}[module]
    return start([sys.executable, "-m", f"mreseat.nodes.{module}", "--ros-args",
                  *(a for p in params for a in ("-p", p)),
                  *(a for r in remaps for a in ("-r", r))], env)


def _ramp_time_s(current_a: float) -> float:
    """Whole periods of ``S dt`` until the published step mean is 0 A (independent of
    mreseat.actuation)."""
    return math.ceil(current_a / (SLEW_A_PER_S * DT_S) - 1e-9) * DT_S


def test_driver_inactive_is_silent_active_follows_deactivate_ramps_to_0a(
        env: dict[str, str], manager: Manager) -> None:
    from std_msgs.msg import Float64

    from mreseat_msgs_py.qos import qos_profile
    from mreseat_msgs_py.topics import COIL_CURRENT_CMD

    manager.listen(currents=True)
    proc = _node(env, "coil_driver_node", "autostart:=false", "time_mode:=realtime",
                 "model:=lag")
    try:
        # the contract's QoS (a reader of it is matched only by a compatible writer)
        pub = manager.node.create_publisher(Float64, CMD_TOPIC, qos_profile(COIL_CURRENT_CMD))

        def command() -> None:
            pub.publish(Float64(data=2.0))

        manager.wait_for("/coil_driver")
        assert manager.state("/coil_driver") == "unconfigured"
        manager.spin(0.3, command)
        ok, _, _ = manager.change("/coil_driver", "configure", command)
        assert ok
        assert manager.state("/coil_driver") == "inactive"
        manager.spin(0.5, command)  # inactive: 2 A commanded for 0.5 s, matched
        assert pub.get_subscription_count() >= 1
        assert manager.currents == [], manager.currents[:5]

        ok, _, activated = manager.change("/coil_driver", "activate", command)
        assert ok
        manager.spin(0.6, command)  # the lag model settles on 2 A (tau 20 ms)
        following = [c for t, c in manager.currents if t > activated]
        assert following, "an active driver published nothing"
        assert following[-1] == pytest.approx(2.0, abs=1e-3)

        ok, sent, answered = manager.change("/coil_driver", "deactivate", command)
        assert ok
        manager.spin(0.3, command)  # commands go on: ignored
        assert manager.state("/coil_driver") == "inactive"
        before = [c for t, c in manager.currents if t <= sent]
        after = [(t, c) for t, c in manager.currents if t > sent]
        zeros = [t for t, c in after if c == 0.0]
        assert zeros, f"no 0 A after the deactivate: {after[-5:]}"
        ramp = [c for t, c in after if t <= zeros[0]]
        # the ramp at the slew limit, from the highest current after the request (the lag
        # model still rises by < 1 uA per period until the driver takes the transition):
        # never faster than S dt per period, monotone down
        values = [before[-1], *ramp]
        values = values[values.index(max(values)):]
        steps = [a - b for a, b in itertools.pairwise(values)]
        assert all(-1e-9 <= s <= SLEW_A_PER_S * DT_S + 1e-9 for s in steps), steps
        assert len([c for c in ramp if 0.0 < c < 1.999]) >= round(
            _ramp_time_s(2.0) / DT_S) - 1, ramp  # not a jump: ~10 steps from 2 A
        to_zero_s = zeros[0] - answered
        # the driver publishes every period: gaps beyond it in what arrived are scheduling
        late_s = late_beyond_period_s(
            [answered, *(t for t, _ in after if answered <= t <= zeros[0])], DT_S)
        assert to_zero_s <= _ramp_time_s(2.0) + DT_S + SCHED_TOLERANCE_S + late_s, (
            to_zero_s, late_s, ramp)
        assert all(c == 0.0 for t, c in after if t >= zeros[0])  # stays at 0 A

        ok, _, _ = manager.change("/coil_driver", "shutdown")
        assert ok
        assert proc.wait(timeout=10) == 0  # finalized: the process ends by itself
    finally:
        out = stop(proc)
    assert "fail-safe (deactivate transition)" in out, out[-3000:]


def test_controller_inactive_answers_nothing_deactivate_commands_0a(
        env: dict[str, str], manager: Manager) -> None:
    from trajectory_msgs.msg import JointTrajectory

    from mreseat_msgs_py.qos import qos_profile
    from mreseat_msgs_py.topics import SUSPENSION_STATE
    from mreseat_msgs_py.wire import state_values_to_cdr

    manager.listen(commands=True)
    proc = _node(env, "controller_node", "autostart:=false", "controller:=passive",
                 "options:='{current_a: 1.5}'")
    try:
        pub = manager.node.create_publisher(JointTrajectory, STATE_TOPIC,
                                            qos_profile(SUSPENSION_STATE))
        k = [0]

        def state() -> None:
            pub.publish(state_values_to_cdr(int(k[0] * 1e6), *([0.0] * 13)))
            k[0] += 1

        manager.wait_for("/controller")
        ok, _, _ = manager.change("/controller", "configure")
        assert ok
        manager.spin(0.5, state, rate_hz=200.0)
        assert pub.get_subscription_count() >= 1
        assert manager.commands == []  # inactive: no state answered

        ok, _, activated = manager.change("/controller", "activate")
        assert ok
        manager.spin(0.5, state, rate_hz=200.0)
        answers = [c for t, c in manager.commands if t > activated]
        assert len(answers) >= 50
        assert set(answers) == {1.5}

        ok, sent, _ = manager.change("/controller", "deactivate", state)
        assert ok
        manager.spin(0.5, state, rate_hz=200.0)  # states go on
        after = [c for t, c in manager.commands if t > sent]
        # the answers in flight at the request, then exactly the three 0 A of the
        # fail-safe, and nothing for the states after it
        assert after, "no 0 A commanded on deactivate"
        zeros_at = after.index(0.0)
        assert set(after[:zeros_at]) <= {1.5}
        assert zeros_at <= 2
        assert after[zeros_at:] == [0.0, 0.0, 0.0]
        assert manager.state("/controller") == "inactive"

        ok, _, again = manager.change("/controller", "activate")
        assert ok
        manager.spin(0.3, state, rate_hz=200.0)
        assert {c for t, c in manager.commands if t > again} == {1.5}  # answers again

        # deactivate + cleanup: its topics are gone (destroyed), nothing is answered
        assert manager.change("/controller", "deactivate")[0]
        assert manager.change("/controller", "cleanup")[0]
        assert manager.state("/controller") == "unconfigured"
        cleaned = time.monotonic()
        manager.spin(0.5, state, rate_hz=200.0)
        assert manager.node.count_publishers(CMD_TOPIC) == 0
        assert pub.get_subscription_count() == 0
        assert [c for t, c in manager.commands if t > cleaned] == []
        # configured again from scratch (read-only parameters: the same values); passive
        # configures in well under a second: 20 s, not 60, before the unanswered call is
        # reported (it went unanswered in some suite runs: docs/node_graph.md, "Known")
        assert manager.change("/controller", "configure", timeout_s=20.0)[0]
        ok, _, third = manager.change("/controller", "activate")
        assert ok
        manager.spin(0.5, state, rate_hz=200.0)
        assert {c for t, c in manager.commands if t > third} == {1.5}
    except AssertionError as err:  # the controller's own log with the failure
        raise AssertionError(f"{err}\nthe controller's log:\n{stop(proc)[-3000:]}") from err
    finally:
        out = stop(proc)
    assert "fail-safe (deactivate transition)" in out, out[-3000:]


@pytest.mark.parametrize(("module", "node", "param", "message"), [
    ("coil_driver_node", "/coil_driver", "model:=warp",
     "model='warp' is invalid; expected one of ('lag', 'ideal')"),
    ("controller_node", "/controller", "max_current_a:=2.5",
     "parameter 'max_current_a' of node 'controller' is invalid"),
])
def test_a_bad_parameter_makes_configure_fail_with_its_message(
        env: dict[str, str], manager: Manager, module: str, node: str, param: str,
        message: str) -> None:
    proc = _node(env, module, "autostart:=false", param)
    try:
        manager.wait_for(node)
        ok, _, _ = manager.change(node, "configure")
        assert not ok
        assert manager.state(node) == "unconfigured"
        assert proc.poll() is None  # refused, not crashed: a manager may retry
        ok, _, _ = manager.change(node, "configure")  # the same parameter, the same answer
        assert not ok
    finally:
        out = stop(proc)
    assert f"configure failed: {message}" in out, out[-3000:]
    assert "Traceback" not in out
    # stand-alone (autostart): the process refuses to start, status 2, as before
    alone = subprocess.run([sys.executable, "-m", f"mreseat.nodes.{module}", "--ros-args",
                            "-p", param], env=env, cwd=ROOT, capture_output=True, text=True,
                           timeout=120, check=False)
    assert alone.returncode == 2, alone.stderr[-2000:]
    assert message in alone.stderr


def _wait_for_current(manager: Manager, proc: subprocess.Popen[str], current_a: float) -> None:
    """Spin until the launched graph's measured current has stayed near ``current_a`` for
    0.3 s (at most 120 s); fail with the launcher's output if it does not."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        manager.spin(0.05)
        recent = [c for t, c in manager.currents if t > time.monotonic() - 0.3]
        if len(recent) > 200 and min(recent) > current_a - 0.1:
            return
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    pytest.fail(f"the graph did not reach {current_a} A (rc {proc.returncode}; last "
                f"currents {[c for _, c in manager.currents[-5:]]})\n{err[-3000:]}")


def _stop_and_drain(manager: Manager, proc: subprocess.Popen[str]) -> tuple[str, str]:
    """SIGINT the launcher (alone: a terminal's Ctrl-C) and spin until it has exited and
    every queued current is taken (a loaded host delays this process, not the source
    timestamps); returns its standard output and error."""
    result: list[tuple[str, str]] = []
    reader = threading.Thread(target=lambda: result.append(proc.communicate(timeout=120)))
    proc.send_signal(signal.SIGINT)
    reader.start()
    end = time.monotonic() + 120.0
    seen = -1
    while time.monotonic() < end and (reader.is_alive() or seen != len(manager.currents)):
        seen = len(manager.currents)
        manager.spin(0.3)
    reader.join(timeout=10)
    assert result, "the launcher did not exit after its SIGINT"
    return result[0]


def test_launcher_ctrl_c_deactivates_the_actuation_path_before_signalling(
        env: dict[str, str], manager: Manager, tmp_path: Any) -> None:
    cmd = [sys.executable, "-m", "mreseat", "launch", str(LAUNCH_DIR / "scenario.launch.yaml"),
           "time_mode:=realtime", "coil_model:=lag", "controller:=passive",
           "controller_options:={current_a: 1.5}", "duration_s:=600", "record:=false",
           f"coil_command_topic:={CMD_TOPIC}", f"coil_current_topic:={CUR_TOPIC}",
           "--json", "--timeout-s", "150"]
    manager.listen(currents=True)
    proc = subprocess.Popen(cmd, env=env, cwd=ROOT, start_new_session=True, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        _wait_for_current(manager, proc, 1.5)
        manager.spin(0.5)
        signalled = time.monotonic()
        signalled_ns = time.time_ns()  # the clock of the DDS source timestamps
        out, err = _stop_and_drain(manager, proc)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    summary = json.loads([line for line in out.splitlines() if line.startswith("{")][-1])
    # when the driver *published* its first 0 A (the source timestamp: this process's own
    # delay in taking 1 kHz currents off its queue is not the graph's)
    zeros = [ns for (t, c), ns in zip(manager.currents, manager.published_ns, strict=True)
             if t > signalled and c == 0.0]
    after = [c for t, c in manager.currents if t > signalled]
    assert zeros, f"the coil never reached 0 A after Ctrl-C: {after[-20:]}\n{err[-3000:]}"
    to_zero_s = 1e-9 * (zeros[0] - signalled_ns)
    assert to_zero_s <= CTRL_C_TARGET_S, to_zero_s
    assert summary["returncode"] == 0, err[-3000:]
    assert summary["lifecycle_note"] == ""
    deactivated = summary["deactivated_s"]
    assert set(deactivated) == {"controller", "coil_driver"}  # both, requested at once
    # before any process was signalled: every exit comes after both answers
    assert min(summary["stop_s"].values()) > deactivated["coil_driver"]
    for name in ("controller", "coil_driver"):
        assert f"[{name}]: fail-safe (deactivate transition)" in err, err[-3000:]
        assert f"[{name}]: fail-safe (stop requested" not in err
    print(f"Ctrl-C -> 0 A measured: {1e3 * to_zero_s:.1f} ms; deactivated "
          f"{ {k: round(1e3 * v, 1) for k, v in deactivated.items()} } ms")


def _child(launcher_pid: int, module: str) -> int | None:
    """The pid of the launcher's child running ``module``."""
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
            ppid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        if ppid == launcher_pid and module.encode() in cmdline:
            return int(pid)
    return None


def _stop_with_a_stalled_controller(env: dict[str, str], manager: Manager
                                    ) -> tuple[dict[str, Any], str, int]:
    """A real-time graph holding 1.5 A, its controller SIGSTOPped, then Ctrl-C: the launcher's
    summary, its stderr and the wall clock of the SIGINT [ns]."""
    cmd = [sys.executable, "-m", "mreseat", "launch", str(LAUNCH_DIR / "scenario.launch.yaml"),
           "time_mode:=realtime", "coil_model:=lag", "controller:=passive",
           "controller_options:={current_a: 1.5}", "duration_s:=600", "record:=false",
           f"coil_command_topic:={CMD_TOPIC}", f"coil_current_topic:={CUR_TOPIC}",
           "--json", "--timeout-s", "150"]
    proc = subprocess.Popen(cmd, env=env, cwd=ROOT, start_new_session=True, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    controller: int | None = None
    try:
        _wait_for_current(manager, proc, 1.5)
        controller = _child(proc.pid, "mreseat.nodes.controller_node")
        assert controller is not None
        os.kill(controller, signal.SIGSTOP)  # stalled: it answers no service any more
        manager.spin(0.05)
        signalled_ns = time.time_ns()
        out, err = _stop_and_drain(manager, proc)  # the stopped controller: SIGTERM, SIGKILL
    finally:
        if controller is not None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(controller, signal.SIGCONT)
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    summary = json.loads([line for line in out.splitlines() if line.startswith("{")][-1])
    return summary, err, signalled_ns


def test_launcher_falls_back_to_signals_when_the_controller_does_not_answer(
        env: dict[str, str], manager: Manager) -> None:
    """The controller SIGSTOPped, then Ctrl-C: its deactivate times out, it is signalled at
    once; the driver is deactivated all the same and without waiting for it: 0 A within the
    driver's own round trip; the summary names the controller.

    The driver's own answer within the timeout is this test's premise, not its subject: on a
    loaded machine a starved driver missed it once (then it is signalled too, as it should
    be, and the summary says so); the scenario then runs once more, and the second run must
    meet every assertion."""
    from mreseat.launcher.lifecycle_plan import DEACTIVATE_TIMEOUT_S
    from mreseat.runtime.spin import STOP_POLL_S

    manager.listen(currents=True)
    summary, err, signalled_ns = _stop_with_a_stalled_controller(env, manager)
    if "deactivate of /coil_driver not answered" in summary.get("lifecycle_note", ""):
        print(f"the driver was starved too ({summary['lifecycle_note']!r}): once more")
        summary, err, signalled_ns = _stop_with_a_stalled_controller(env, manager)
    assert summary["lifecycle_note"] == (
        f"deactivate of /controller not answered within {1e3 * DEACTIVATE_TIMEOUT_S:g} ms: "
        "signalled at once"), summary
    assert list(summary["deactivated_s"]) == ["coil_driver"]
    # the driver answered without waiting for the stalled controller's timeout
    assert summary["deactivated_s"]["coil_driver"] < DEACTIVATE_TIMEOUT_S
    assert "[coil_driver]: fail-safe (deactivate transition)" in err, err[-3000:]
    zeros = [ns for (_, c), ns in zip(manager.currents, manager.published_ns, strict=True)
             if ns > signalled_ns and c == 0.0]
    assert zeros, "the coil never reached 0 A after Ctrl-C"
    to_zero_s = 1e-9 * (zeros[0] - signalled_ns)
    # the driver's deactivate round trip, not the controller's timeout (its lock-step ramp
    # is published at once; the signal path's STOP_POLL_S as its allowance)
    bound_s = STOP_POLL_S + DT_S + SCHED_TOLERANCE_S
    assert to_zero_s <= bound_s, (to_zero_s, bound_s)
    print(f"Ctrl-C with a stalled controller -> 0 A: {1e3 * to_zero_s:.1f} ms")
