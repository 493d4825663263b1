"""The controller node goes to 0 A on every stop and when its state input goes stale (issue 11).

Faults injected for real, in separate processes: the controller node runs as
``python -m mreseat.nodes.controller_node`` (real time, skyhook), a state source runs as a
process of its own (this file run as a script: ``suspension/state`` at 1 kHz through a raw
publisher of ``mreseat_msgs_py.wire.state_values_to_cdr`` bytes, a state skyhook answers
with 2.0 A), and the test listens to ``coil/current_cmd`` and ``/diagnostics``:

- the state source is SIGSTOPped (silent, but still matched: the hard case) -> a 0 A
  command within ``state_timeout_s`` + one check period, ERROR in ``/diagnostics``; it is
  SIGCONTed -> commands resume (2.0 A again), WARN with the trip counted;
- the controller gets SIGINT or SIGTERM while states flow -> the last command it published
  is 0 A (every one of its fail-safe commands reaches the listener before it exits);
- a lock-step ``mreseat launch scenario.launch.yaml controller:=skyhook duration_s:=1`` run
  ends on 0 A in its bag, and every per-step command is still the offline simulation's.

Each test runs in its own ROS domain and, since other suites may share a domain by chance,
in a namespace of its own; the controller's state input is remapped there
(``suspension/state:=plant/state_out``), so its log must name the resolved, remapped topic.
The controller, the state source and the listener run SCHED_FIFO where permitted (the documented
real-time set-up, ``config/scheduling_realtime.yaml``): on a loaded 2-vCPU machine a normal
process can be off the CPU for more than ``state_timeout_s``, which is exactly a stale input.

Timing bounds (fixed before the first run, not tuned to pass): the controller's own trip age
is within ``state_timeout_s + check_period_s`` plus :data:`SCHEDULING_ALLOWANCE_S` for the
timer's wake-up on a shared 2-vCPU machine; seen from the listener, two DDS hops more.
"""

from __future__ import annotations

import contextlib
import os
import random
import re
import resource
import signal
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

if __name__ != "__main__":
    pytest.importorskip("rclpy")

from _ros_harness import launch, ros_env, start, stop

pytestmark = [pytest.mark.ros, pytest.mark.slow]

STATE_TIMEOUT_S = 0.02  # the node's default
CHECK_PERIOD_S = 0.005  # mreseat.actuation.stale_input.check_period_s(0.02)
MARKER_STATE_TIMEOUT_S = 0.05
"""``state_timeout_s`` of the end-of-run marker's test."""
SCHEDULING_ALLOWANCE_S = 0.010
"""Wake-up delay of the controller's check timer allowed on top of the bound."""
HOP_ALLOWANCE_S = 0.005
"""Two DDS deliveries (the last 2 A command and the 0 A) seen from the listener."""
FIFO_PRIORITY = 50  # config/scheduling_realtime.yaml
SETTLE_S = 1.0  # the plant's startup_settle_s
STATE_TOPIC = "plant/state_out"  # the controller's suspension/state, remapped
ON_CURRENT_A = 2.0  # skyhook's command for a seat moving up faster than the floor
LEVEL_OK, LEVEL_WARN, LEVEL_ERROR = 0, 1, 2


# -- the state source process -----------------------------------------------------------------
def _publish_states(namespace: str, rate_hz: float, end_after: int = 0,
                    pause_s: float = 0.0) -> int:
    """Publish skyhook-"on" states on ``<namespace>/plant/state_out`` at ``rate_hz`` to
    absolute deadlines until SIGTERM/SIGINT; with ``end_after``, after that many states the
    plant's end-of-run marker, a pause of ``pause_s`` and then states again (a second run)."""
    with contextlib.suppress(PermissionError, OSError):  # before rclpy: DDS threads inherit
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(FIFO_PRIORITY))
    import rclpy
    from trajectory_msgs.msg import JointTrajectory

    from mreseat_msgs_py.qos import qos_profile
    from mreseat_msgs_py.topics import SUSPENSION_STATE
    from mreseat_msgs_py.wire import end_of_run_to_cdr, state_values_to_cdr

    stop_flag = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop_flag.set())
    signal.signal(signal.SIGINT, lambda *_: stop_flag.set())
    rclpy.init()
    node = rclpy.create_node("state_source", namespace=namespace)
    pub = node.create_publisher(JointTrajectory, STATE_TOPIC, qos_profile(SUSPENSION_STATE))
    # like the plant: start once the controller is matched, after DDS has settled
    # (the plant's startup_settle_s); samples sent while matching is under way can be held
    # back for hundreds of ms by the reliable protocol's repair
    while pub.get_subscription_count() < 1 and not stop_flag.is_set():
        time.sleep(0.01)
    time.sleep(SETTLE_S)
    period_s = 1.0 / rate_hz
    k = 0
    deadline = time.monotonic()
    try:
        while not stop_flag.is_set():
            # seat velocity 0.2 m/s up, floor at rest: vs * (vs - v0) > 0, skyhook on
            pub.publish(state_values_to_cdr(int(k * period_s * 1e9), 0.0, 0.0, 0.0, 0.0,
                                            0.0, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
            k += 1
            deadline += period_s
            if k == end_after:
                pub.publish(end_of_run_to_cdr(int(k * period_s * 1e9)))
                stop_flag.wait(pause_s)
                deadline = time.monotonic()
            now = time.monotonic()
            if deadline < now - period_s:  # resumed after a stop: no burst to catch up
                deadline = now
            time.sleep(max(0.0, deadline - now))
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


# -- the listener in the test process ---------------------------------------------------------
class Listener:
    """``coil/current_cmd`` and the controller's ``/diagnostics``, with arrival times."""

    def __init__(self, domain_id: int, namespace: str) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.experimental import EventsExecutor
        from std_msgs.msg import Float64

        from mreseat_msgs_py.qos import qos_profile
        from mreseat_msgs_py.topics import COIL_CURRENT_CMD, DIAGNOSTICS

        # SCHED_FIFO like the processes it times (its DDS threads, started by the context,
        # inherit it): a normal process's arrival times on a loaded machine are late by its
        # own scheduling, not the controller's
        self._policy = os.sched_getscheduler(0), os.sched_getparam(0)
        if _fifo_allowed():
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(FIFO_PRIORITY))
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node("failsafe_listener", context=self.context)
        self.commands: list[tuple[float, float]] = []
        self.diagnostics: list[tuple[float, int, str, dict[str, str]]] = []
        self.status_name = f"{namespace}/controller"
        self.command_sub = self.node.create_subscription(
            Float64, f"{namespace}/{COIL_CURRENT_CMD.name}",
            lambda m: self.commands.append((time.monotonic(), float(m.data))),
            qos_profile(COIL_CURRENT_CMD))
        self.node.create_subscription(DiagnosticArray, DIAGNOSTICS.name, self._on_diagnostics,
                                      qos_profile(DIAGNOSTICS))
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on_diagnostics(self, msg: Any) -> None:
        for status in msg.status:
            if status.name == self.status_name:
                values = {kv.key: kv.value for kv in status.values}
                level = status.level  # a ``byte`` field: bytes of length 1
                level = level[0] if isinstance(level, bytes) else int(level)
                self.diagnostics.append((time.monotonic(), level, status.message, values))

    def spin_until(self, predicate: Any, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.005)
            if predicate():
                return True
        return False

    def spin_for(self, duration_s: float) -> None:
        self.spin_until(lambda: False, duration_s)

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        os.sched_setscheduler(0, *self._policy)


@pytest.fixture
def ros(monkeypatch: pytest.MonkeyPatch) -> Iterator[tuple[dict[str, str], Listener]]:
    """One test's ROS domain (shared with the processes it starts), namespace
    (``env["NS"]``) and listener."""
    env = ros_env()
    env["NS"] = f"/failsafe_{os.getpid()}_{random.SystemRandom().randrange(10**6)}"
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    listener = Listener(int(env["ROS_DOMAIN_ID"]), env["NS"])
    yield env, listener
    listener.close()


def _fifo_allowed() -> bool:
    """Root, or an ``rtprio`` limit that allows :data:`FIFO_PRIORITY`."""
    return os.geteuid() == 0 or resource.getrlimit(resource.RLIMIT_RTPRIO)[0] >= FIFO_PRIORITY


def _start_controller(env: dict[str, str], *extra: str) -> Any:
    fifo = ["-p", f"thread_priority:={FIFO_PRIORITY}"] if _fifo_allowed() else []
    return start([sys.executable, "-m", "mreseat.nodes.controller_node", "--ros-args",
                  "-r", f"__ns:={env['NS']}", "-r", f"suspension/state:={STATE_TOPIC}",
                  "-p", "time_mode:=realtime", "-p", "controller:=skyhook",
                  "-p", "diagnostics_period_s:=0.1", *fifo, *extra], env)


def _start_states(env: dict[str, str], listener: Listener, *end: str) -> Any:
    """The state source, once the controller's command writer is matched at the listener:
    the source waits for the controller only, and a command sent before the listener is
    matched is lost to it (DDS matches each pair of participants on its own). A loaded CI
    run's listener saw its first 0 A after 16 of 1000 states: commands lost before the
    match, or a stale trip on a source hiccup (the marker's test now reports which)."""
    assert listener.spin_until(lambda: listener.command_sub.get_publisher_count() >= 1,
                               60.0), "the controller's command writer never matched"
    return start([sys.executable, str(Path(__file__).resolve()), "--publish-states",
                  env["NS"], *end], env)


def _on_commands(listener: Listener) -> int:
    return sum(1 for _, c in listener.commands if c == ON_CURRENT_A)


def test_stale_state_input_commands_0a_holds_it_and_resumes(
        ros: tuple[dict[str, str], Listener]) -> None:
    env, listener = ros
    controller = _start_controller(env)
    source = _start_states(env, listener)
    stopped = False
    try:
        assert listener.spin_until(lambda: _on_commands(listener) >= 500, 60.0), \
            "no skyhook commands arrived"
        # healthy: every /diagnostics of the controller so far is OK, no trip
        assert listener.spin_until(lambda: len(listener.diagnostics) >= 3, 5.0)
        healthy = list(listener.diagnostics)
        assert all(level == LEVEL_OK for _, level, _, _ in healthy), healthy
        assert all(v["stale_input_trips"] == "0" for _, _, _, v in healthy), healthy
        n_before = len(listener.commands)
        n_diag = len(listener.diagnostics)

        os.kill(source.pid, signal.SIGSTOP)  # the state publisher is frozen, still matched
        stopped = True
        assert listener.spin_until(
            lambda: any(c == 0.0 for _, c in listener.commands[n_before:]), 2.0), \
            "no 0 A command after the states stopped"
        zero_at = next(i for i in range(n_before, len(listener.commands))
                       if listener.commands[i][1] == 0.0)
        last_on_s = listener.commands[zero_at - 1][0]
        assert listener.commands[zero_at - 1][1] == ON_CURRENT_A
        gap_s = listener.commands[zero_at][0] - last_on_s
        bound_s = STATE_TIMEOUT_S + CHECK_PERIOD_S + SCHEDULING_ALLOWANCE_S
        print(f"states silent -> 0 A at the listener: {1e3 * gap_s:.1f} ms after the last 2 A")
        assert STATE_TIMEOUT_S - HOP_ALLOWANCE_S < gap_s <= bound_s + HOP_ALLOWANCE_S, gap_s
        # 0 A is held: nothing else is commanded while the states are away
        listener.spin_for(0.3)
        assert [c for _, c in listener.commands[zero_at:]] == [0.0]
        # /diagnostics: ERROR at once (published on the trip), the trip counted
        assert listener.spin_until(lambda: any(
            level == LEVEL_ERROR for _, level, _, _ in listener.diagnostics[n_diag:]), 1.0)
        error = next(d for d in listener.diagnostics[n_diag:] if d[1] == LEVEL_ERROR)
        assert error[3]["stale_input_trips"] == "1"
        assert error[3]["input_stale"] == "1"
        assert f"{env['NS']}/{STATE_TOPIC}" in error[2]
        assert error[0] - listener.commands[zero_at][0] < 0.1  # not a period later

        os.kill(source.pid, signal.SIGCONT)
        stopped = False
        n_resume = len(listener.commands)
        assert listener.spin_until(
            lambda: sum(1 for _, c in listener.commands[n_resume:] if c == ON_CURRENT_A)
            >= 100, 5.0), "commands did not resume with the states"
        n_diag = len(listener.diagnostics)
        assert listener.spin_until(lambda: len(listener.diagnostics) > n_diag + 1, 2.0)
        after = listener.diagnostics[-1]
        assert after[1] == LEVEL_WARN, after  # recovered, the trip stays counted
        assert (after[3]["input_stale"], after[3]["stale_input_trips"],
                after[3]["stale_input_resumes"]) == ("0", "1", "1")
    finally:
        if stopped:
            os.kill(source.pid, signal.SIGCONT)
        out = stop(controller)
        stop(source)
    # the controller's own log: the silent topic (resolved name) and the age of its last state
    match = re.search(rf"no valid state on '{env['NS']}/{STATE_TOPIC}' for ([0-9.]+) ms", out)
    assert match, out[-3000:]
    age_s = float(match.group(1)) * 1e-3
    print(f"the controller's trip: {1e3 * age_s:.1f} ms after its last state")
    assert STATE_TIMEOUT_S < age_s <= STATE_TIMEOUT_S + CHECK_PERIOD_S + SCHEDULING_ALLOWANCE_S, (
        age_s)
    assert "control resumes" in out


def test_end_of_run_marker_commands_0a_once_without_a_trip_and_a_new_run_resumes(
        ros: tuple[dict[str, str], Listener]) -> None:
    """The plant's end-of-run marker after 1000 states, then 1.5 s without states (30 times
    ``state_timeout_s``), then a second run: one 0 A, no stale trip, ``/diagnostics`` OK
    throughout, and 2 A again for the second run's states."""
    env, listener = ros
    # 50 ms: a hiccup of the state source on a loaded machine trips the default 20 ms (a trip
    # this test would then report as the marker's); the pause is 30 times the timeout
    controller = _start_controller(env, "-p", f"state_timeout_s:={MARKER_STATE_TIMEOUT_S}")
    source = _start_states(env, listener, "1000", f"{30 * MARKER_STATE_TIMEOUT_S:g}")
    try:
        assert listener.spin_until(lambda: any(c == 0.0 for _, c in listener.commands), 60.0), \
            "no 0 A after the end-of-run marker"
        zero_at = next(i for i, (_, c) in enumerate(listener.commands) if c == 0.0)
        if zero_at != 1000:  # the first run's states were all answered, then 0 A
            out = stop(controller)
            pytest.fail(f"0 A after {zero_at} of the 1000 states; the controller's log: "
                        f"{out[-3000:]}")
        assert {c for _, c in listener.commands[:zero_at]} == {ON_CURRENT_A}
        n_diag = len(listener.diagnostics)
        listener.spin_for(0.8 * 30 * MARKER_STATE_TIMEOUT_S)  # the pause: only that one 0 A
        assert [c for _, c in listener.commands[zero_at:]] == [0.0]
        assert listener.spin_until(
            lambda: sum(1 for _, c in listener.commands[zero_at:] if c == ON_CURRENT_A) >= 200,
            5.0), "the second run's states were not answered"
        assert [c for _, c in listener.commands[zero_at:]].count(0.0) == 1
        paused = listener.diagnostics[n_diag:]
        assert len(paused) >= 3, paused
        assert all(level == LEVEL_OK for _, level, _, _ in listener.diagnostics), [
            d for d in listener.diagnostics if d[1] != LEVEL_OK]
        last = listener.diagnostics[-1][3]
        assert (last["stale_input_trips"], last["end_of_run_commands"]) == ("0", "1"), last
    finally:
        out = stop(controller)
        stop(source)
    assert "end of run on" in out, out[-3000:]
    assert "no valid state" not in out, out[-3000:]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_stopped_controller_ends_on_0a(ros: tuple[dict[str, str], Listener],
                                         sig: signal.Signals) -> None:
    env, listener = ros
    controller = _start_controller(env)
    source = _start_states(env, listener)
    try:
        assert listener.spin_until(lambda: _on_commands(listener) >= 300, 60.0), \
            "no skyhook commands arrived"
        n_before = len(listener.commands)
        sent_s = time.monotonic()
        os.kill(controller.pid, sig)
        assert listener.spin_until(lambda: controller.poll() is not None, 5.0), \
            "the controller did not exit"
        listener.spin_for(0.2)  # anything still on its way
        assert controller.returncode == 0
        tail = [c for _, c in listener.commands[n_before:]]
        assert tail, "nothing arrived after the signal"
        assert tail[-1] == 0.0, tail[-10:]
        zeros = len(tail) - len(np.trim_zeros(np.asarray(tail), "b"))
        assert zeros == 3, tail[-10:]  # FAIL_SAFE_COMMANDS, every one delivered
        first_zero_s = next(t for t, c in listener.commands[n_before:] if c == 0.0)
        print(f"{sig.name} -> first 0 A at the listener: {1e3 * (first_zero_s - sent_s):.1f} ms")
    finally:
        out = stop(controller)
        stop(source)
    # the reason is logged (the runtime's words for it: "stop requested (SIGINT)", ...)
    assert re.search(r"fail-safe \(stop requested[^)]*\)+: commanding 0 A", out), out[-3000:]


# one process per node: tests/test_ros_graph.py checks the same 0 A tail on its recorded runs
@pytest.mark.parametrize("single_process", [True], ids=["one-process"])
def test_lockstep_run_records_0a_last(tmp_path: Path, single_process: bool) -> None:
    from mreseat.bags import read_recording
    from mreseat.launcher import run
    from mreseat_control.registry import make_controller
    from mreseat_plant.excitation.profiles import make_excitation
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.run import simulate

    if not single_process and not hasattr(run, "STOP_STAGES"):
        # the bag holds the controller's 0 A only if the launcher stops it before the recorder
        pytest.skip("this launcher stops the recorder before the actuation path")
    result, err = launch("scenario.launch.yaml", {
        "controller": "skyhook", "duration_s": 1, "bag_dir": tmp_path, "bag_name": "run",
    }, ros_env(), single_process=single_process)
    assert result["returncode"] == 0, err[-3000:]
    rec = read_recording(tmp_path / "run")
    offline = simulate(make_excitation("bell412-noise", 1.0, 1000.0, 0),
                       make_controller("skyhook"), SimulationConfig(), engine="step")
    n = offline.n_samples
    assert offline.command_current_a[-1] == ON_CURRENT_A  # without the fail-safe: ends on 2 A
    # every step's command as before; after the last step only 0 A, and at least one
    np.testing.assert_array_equal(rec.command_current_a[:n], offline.command_current_a)
    tail = rec.command_current_a[n:]
    assert tail.size >= 1, "no 0 A after the last step"
    assert np.all(tail == 0.0), tail
    assert rec.command_current_a[-1] == 0.0


if __name__ == "__main__":
    if len(sys.argv) in (3, 5) and sys.argv[1] == "--publish-states":
        end_after, pause_s = (int(sys.argv[3]), float(sys.argv[4])) if len(sys.argv) == 5 \
            else (0, 0.0)
        raise SystemExit(_publish_states(sys.argv[2], 1000.0, end_after, pause_s))
    raise SystemExit(f"usage: {sys.argv[0]} --publish-states NAMESPACE [END_AFTER PAUSE_S]")
