"""The coil driver's watchdog and its 0 A on every stop, with the faults injected for real.

The real driver node runs as its own process (``python -m mreseat.nodes.coil_driver_node``,
its topics remapped as a HIL launch would); this test's process (or, where the commander
must be stopped, a separate commander process: this file run as a script) commands it at
1 kHz and listens to its measured current and ``/diagnostics``:

- real time, commands stopped: the current holds until the timeout (never before), then
  reaches 0 A within ``command_timeout_s`` + the ramp at the slew limit, the ramp never
  falls faster than the slew; ``/diagnostics`` is ERROR with ``watchdog_trips``; the log
  names the remapped topic; commands resume -> the current follows, the level is OK again;
  then commands only out of range: rejected, counted, and they do not feed the watchdog;
- real time, the commanding process SIGSTOPped and SIGCONTed: the same from another process;
- real time, SIGINT / SIGTERM / SIGHUP of the driver while commands keep coming: its last
  published current is 0 A, reached within the ramp, and nothing after it is above 0 A;
- lock-step: rejected commands are answered with the held command's current; a stop
  publishes the ramp's currents (hand-computed here) ending on 0 A.

**Timing tolerance** (:data:`SCHED_TOLERANCE_S`, 10 ms on top of every bound): the bound of
the driver (``command_timeout_s`` + ramp + one period) counts from the driver's own receipt
of the last command; what the test measures also contains two DDS hops, the wake-ups of two
executors and of this process's loop, on a 2-vCPU VM that runs other tests at the same time
(bench/bench_failsafe.py measures the undisturbed figures: p99 within 1 ms of the bound).
10 ms is half the timeout: a driver that trips late by a whole timeout, holds the current,
or ramps slower than its slew still fails.

**A loaded machine pauses the driver too**: the driver publishes its current every period, so
the gaps beyond a period in what the test receives between the last command and 0 A are
scheduling delays (of the driver, DDS or this process); they are added to the bound. A driver
that trips or ramps late while publishing on time gets no allowance.

**A loaded machine pauses the commanders too.** When this process (or the commander
process) is not scheduled for a timeout, the watchdog trips *rightly*; the test counts its
own sending gaps longer than ``timeout - 2 ms`` (``Probe.sender_gaps``) and allows at most
that many trips it did not inject, and it reads the trip counter relative to its value
before each injected loss (one more per loss).
"""

from __future__ import annotations

import itertools
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import pytest
from _ros_harness import ROOT, late_beyond_period_s, ros_env, start, stop

rclpy = pytest.importorskip("rclpy")

pytestmark = [pytest.mark.ros, pytest.mark.slow]

CMD_TOPIC = "/fs/setpoint_a"
CUR_TOPIC = "/fs/current_a"
TIMEOUT_S = 0.02  # the driver's default command_timeout_s
DT_S = 0.001  # the driver's default rate_hz = 1 kHz
SLEW_A_PER_S = 200.0  # the lag model's default slew_rate_a_per_s
SCHED_TOLERANCE_S = 0.010  # module docstring


def _driver(env: dict[str, str], *params: str) -> subprocess.Popen[str]:
    args = ["time_mode:=realtime", "diagnostics_period_s:=0.1", *params]
    return start([sys.executable, "-m", "mreseat.nodes.coil_driver_node", "--ros-args",
                  *(a for p in args for a in ("-p", p)),
                  "-r", f"coil/current_cmd:={CMD_TOPIC}", "-r", f"coil/current:={CUR_TOPIC}"],
                 env)


def _ramp_time_s(current_a: float, slew_a_per_s: float) -> float:
    """Independent of mreseat.actuation: whole periods of S dt until 0 A is published."""
    if math.isinf(slew_a_per_s):
        return 0.0
    return math.ceil(current_a / (slew_a_per_s * DT_S) - 1e-9) * DT_S


@dataclass
class Diag:
    t_s: float
    level: int
    message: str
    values: dict[str, str]


@dataclass
class Probe:
    """The test's node: commands out, measured currents and the driver's diagnostics in."""

    node: Any
    executor: Any
    make_pub: Any
    """Creates the command publisher on first use (a test that only listens creates none:
    the driver reports a second publisher on its command topic)."""
    currents: list[tuple[float, float]] = field(default_factory=list)
    diags: list[Diag] = field(default_factory=list)
    last_sent_s: float = math.nan
    sender_gaps: int = 0
    """Gaps of this process's own 1 kHz sending long enough to trip the watchdog rightly
    (> timeout - 2 ms: this process was not scheduled; counted, see module docstring)."""

    _pub: Any = None

    @property
    def pub(self) -> Any:
        if self._pub is None:
            self._pub = self.make_pub()
        return self._pub

    def spin(self, duration_s: float, command_a: float | None = None,
             rate_hz: float = 1000.0) -> None:
        """Spin for ``duration_s``, publishing ``command_a`` at ``rate_hz`` (None: silence)."""
        from std_msgs.msg import Float64

        period = 1.0 / rate_hz
        now = time.monotonic()
        end, next_s = now + duration_s, now
        previous = math.nan
        while (now := time.monotonic()) < end:
            if command_a is not None and now >= next_s:
                self.pub.publish(Float64(data=command_a))
                if now - previous > TIMEOUT_S - 0.002:
                    self.sender_gaps += 1
                previous = self.last_sent_s = now
                next_s = max(next_s + period, now)
            self.executor.spin_once(timeout_sec=min(max(next_s - now, 0.0), 0.0005))

    def wait_connected(self, timeout_s: float = 20.0) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.spin(0.05)
            if self.pub.get_subscription_count() >= 1 and self.currents:
                return
        pytest.fail("the driver did not connect")

    def driver_diag(self, after_s: float = -math.inf) -> Diag | None:
        return next((d for d in reversed(self.diags) if d.t_s > after_s), None)

    def wait_diag(self, predicate: Any, timeout_s: float, command_a: float | None = None,
                  after_s: float = -math.inf) -> Diag:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.spin(0.02, command_a)
            d = self.driver_diag(after_s)
            if d is not None and predicate(d):
                return d
        pytest.fail(f"no such /diagnostics of /coil_driver; last: {self.driver_diag()}")

    def currents_after(self, t_s: float) -> list[tuple[float, float]]:
        return [(t, c) for t, c in self.currents if t > t_s]


@pytest.fixture
def env() -> dict[str, str]:
    return ros_env()


@pytest.fixture
def probe(env: dict[str, str], monkeypatch: pytest.MonkeyPatch) -> Iterator[Probe]:
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(env["ROS_DOMAIN_ID"]))
    node = rclpy.create_node("failsafe_probe", context=ctx)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    executor = EventsExecutor(context=ctx)
    executor.add_node(node)
    p = Probe(node, executor, lambda: node.create_publisher(Float64, CMD_TOPIC, qos))

    def on_diag(msg: Any) -> None:
        for s in msg.status:
            if s.name == "/coil_driver":
                p.diags.append(Diag(time.monotonic(), s.level[0] if isinstance(s.level, bytes)
                                    else int(s.level), s.message,
                                    {kv.key: kv.value for kv in s.values}))

    node.create_subscription(Float64, CUR_TOPIC,
                             lambda m: p.currents.append((time.monotonic(), m.data)), qos)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    try:
        yield p
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


OK, WARN, ERROR = 0, 1, 2


def _assert_loss_to_zero(probe: Probe, t_last_s: float, held_a: float, slew_a_per_s: float,
                         *, check_not_before: bool = True) -> float:
    """The current after a loss at ``t_last_s``: held until the timeout (never before), 0 A
    within the timeout + the ramp, falling no faster than the slew. Returns the time to 0 A."""
    after = probe.currents_after(t_last_s)
    zeros = [t for t, c in after if c == 0.0]
    assert zeros, f"never reached 0 A after the loss: {after[-5:]}"
    t_zero = zeros[0] - t_last_s
    bound = TIMEOUT_S + _ramp_time_s(held_a, slew_a_per_s) + DT_S
    # the driver publishes every DT_S: gaps beyond that in what arrived are time the OS did
    # not run the driver (or this process) on a loaded machine, which stretches the bound in
    # wall time; a driver that trips late while it publishes on time gets no allowance
    arrivals = [t_last_s, *(t for t, _ in after if t <= zeros[0])]
    late_s = late_beyond_period_s(arrivals, DT_S)
    assert t_zero <= bound + SCHED_TOLERANCE_S + late_s, (t_zero, bound, late_s, [
        (round(1e3 * (t - t_last_s), 2), c) for t, c in after if t <= zeros[0]][-60:])
    if check_not_before:
        # the driver received the last command after we sent it: whatever it published
        # before t_last + timeout (received before it, at the latest) is the held current
        early = [c for t, c in after if t <= t_last_s + TIMEOUT_S]
        assert all(c == pytest.approx(held_a, abs=1e-6) for c in early), early
        assert t_zero > TIMEOUT_S
    ramp = [c for t, c in after if t <= zeros[0]]
    first_fall = next(i for i, c in enumerate(ramp) if c < held_a - 1e-6)
    ramp = [held_a, *ramp[first_fall:]]
    step = slew_a_per_s * DT_S
    assert all(0.0 <= a - b <= step + 1e-9 for a, b in itertools.pairwise(ramp)), ramp
    # and it stays at 0 A while the silence lasts
    assert all(c == 0.0 for t, c in after if t > zeros[0])
    return t_zero


@pytest.mark.parametrize("model", ["ideal", "lag"])
def test_realtime_watchdog_trips_ramps_to_zero_and_resumes(
        env: dict[str, str], probe: Probe, model: str) -> None:
    slew = math.inf if model == "ideal" else SLEW_A_PER_S
    driver = _driver(env, f"model:={model}")
    out = ""
    try:
        probe.wait_connected()
        # healthy: 1.5 A commanded at 1 kHz for 0.5 s, the current follows, level OK
        probe.spin(0.5, 1.5)
        assert probe.currents[-1][1] == pytest.approx(1.5, abs=1e-6)
        d = probe.wait_diag(lambda d: d.level == OK, 2.0, 1.5, after_s=time.monotonic())
        # no trip unless this process itself paused its sending for a timeout
        assert int(d.values["watchdog_trips"]) <= probe.sender_gaps, (d, probe.sender_gaps)
        assert d.values["watchdog_tripped"] == "0"
        trips = int(d.values["watchdog_trips"])
        # the commands stop
        t_last = probe.last_sent_s
        probe.spin(0.3)
        t_zero = _assert_loss_to_zero(probe, t_last, 1.5, slew)
        d = probe.wait_diag(lambda d: d.level == ERROR, 1.0)
        assert d.values["watchdog_trips"] == str(trips + 1)
        assert CMD_TOPIC in d.message
        # they resume: the current follows again, the level is OK again
        t_resume = time.monotonic()
        probe.spin(0.3, 0.8)
        resumed = probe.currents_after(t_resume)
        assert any(c > 0.0 for _, c in resumed)
        if model == "ideal":
            assert resumed[-1][1] == 0.8
        else:  # the lag, from the 0 A the ramp left: 0.8 (1 - exp(-t / 20 ms)), t ~ 0.3 s
            assert resumed[-1][1] == pytest.approx(0.8, abs=1e-3)
        d = probe.wait_diag(lambda d: d.level == OK, 1.0, 0.8, after_s=time.monotonic())
        assert d.values["watchdog_tripped"] == "0"
        trips = int(d.values["watchdog_trips"])
        # out-of-range commands keep arriving but do not feed the watchdog: a second trip
        t_valid = probe.last_sent_s
        probe.spin(0.3, 7.5)
        held = 0.8 if model == "ideal" else probe.currents_after(t_valid)[0][1]
        _assert_loss_to_zero(probe, t_valid, held, slew, check_not_before=model == "ideal")
        d = probe.wait_diag(lambda d: d.level == ERROR, 1.0, 7.5)
        assert d.values["watchdog_trips"] == str(trips + 1)
        assert int(d.values["out_of_range_commands"]) > 10
        assert d.values["command_a"] == "0.8"  # rejected, never obeyed
        print(f"{model}: last command -> 0 A received {1e3 * t_zero:.2f} ms")
    finally:
        out = stop(driver)
    assert f"watchdog: no valid command on '{CMD_TOPIC}' for" in out, out[-3000:]
    assert "ms (command_timeout_s=0.02)" in out
    assert "7.5 A outside 0..2.0 A" in out  # the trip after garbage names it


def test_sigstop_of_the_commanding_process_trips_and_sigcont_resumes(
        env: dict[str, str], probe: Probe) -> None:
    driver = _driver(env)
    commander = start([sys.executable, str(ROOT / "tests" / "test_coil_driver_failsafe.py"),
                       "--commander", CMD_TOPIC, "1.2"], env)
    try:
        # no probe.wait_connected(): its publisher would be a second one on the command topic
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline and not (
                probe.currents and probe.currents[-1][1] == 1.2):
            probe.spin(0.05)
        probe.spin(0.3)
        assert probe.currents[-1][1] == 1.2  # the commander's 1.2 A, followed
        before = probe.wait_diag(lambda d: d.level == OK, 2.0, after_s=time.monotonic())
        trips = int(before.values["watchdog_trips"])  # > 0 only if the commander paused
        t_stop = time.monotonic()
        os.kill(commander.pid, signal.SIGSTOP)
        probe.spin(0.3)
        # the last command left the commander at t_stop at the latest
        t_zero = _assert_loss_to_zero(probe, t_stop, 1.2, math.inf, check_not_before=False)
        d = probe.wait_diag(lambda d: d.level == ERROR, 1.0)
        assert d.values["watchdog_trips"] == str(trips + 1)
        t_cont = time.monotonic()
        os.kill(commander.pid, signal.SIGCONT)
        probe.spin(0.3)
        assert probe.currents_after(t_cont)[-1][1] == 1.2
        d = probe.wait_diag(lambda d: d.level == OK, 1.0, after_s=time.monotonic())
        assert int(d.values["watchdog_trips"]) >= trips + 1
        print(f"SIGSTOP -> 0 A received {1e3 * t_zero:.2f} ms")
    finally:
        os.kill(commander.pid, signal.SIGCONT)
        stop(commander)
        out = stop(driver)
    assert f"no valid command on '{CMD_TOPIC}'" in out


@pytest.mark.parametrize(("sig", "model"), [(signal.SIGINT, "lag"), (signal.SIGTERM, "lag"),
                                            (signal.SIGHUP, "lag"), (signal.SIGINT, "ideal")])
def test_a_stopped_driver_ends_on_zero(env: dict[str, str], probe: Probe,
                                       sig: signal.Signals, model: str) -> None:
    from mreseat.runtime import spin as spin_module

    if sig not in getattr(spin_module, "_STOP_SIGNALS", (signal.SIGINT, signal.SIGTERM)):
        pytest.skip(f"{sig.name} is not yet one of mreseat.runtime.spin's stop signals")
    slew = math.inf if model == "ideal" else SLEW_A_PER_S
    driver = _driver(env, f"model:={model}")
    try:
        probe.wait_connected()
        probe.spin(0.5, 1.5)
        assert probe.currents[-1][1] == pytest.approx(1.5, abs=1e-6)
        t_sig = time.monotonic()
        driver.send_signal(sig)
        deadline = t_sig + 10.0
        while driver.poll() is None and time.monotonic() < deadline:
            probe.spin(0.02, 1.5)  # commands keep coming: a stopping driver ignores them
        probe.spin(0.2)
        assert driver.returncode == 0
    finally:
        out = stop(driver)
    after = probe.currents_after(t_sig)
    assert after, "nothing published after the signal"
    assert after[-1][1] == 0.0, after[-5:]  # the last current the driver published
    t_zero = next(t for t, c in after if c == 0.0) - t_sig
    # the runtime sees the signal within its stop poll, then the ramp and one period
    stop_poll_s = getattr(spin_module, "STOP_POLL_S", 0.1)
    bound = stop_poll_s + _ramp_time_s(1.5, slew) + DT_S
    assert t_zero <= bound + SCHED_TOLERANCE_S, (t_zero, bound)
    first_zero = next(i for i, (_, c) in enumerate(after) if c == 0.0)
    assert all(c == 0.0 for _, c in after[first_zero:])  # nothing energised after it
    assert "fail-safe (" in out, out[-2000:]
    assert "ramping the coil from 1.500 A to 0 A" in out, out[-2000:]
    print(f"{sig.name} {model}: 0 A received {1e3 * t_zero:.2f} ms after the signal")


def test_lockstep_rejects_holds_and_ends_on_the_ramp(env: dict[str, str],
                                                      probe: Probe) -> None:
    """Lock-step: one reply per command; rejected commands answered with the held one; the
    stop's ramp published at once, equal to a hand computation."""
    from std_msgs.msg import Float64

    driver = start([sys.executable, "-m", "mreseat.nodes.coil_driver_node", "--ros-args",
                    "-p", "model:=lag", "-p", "diagnostics_period_s:=0.1",
                    "-r", f"coil/current_cmd:={CMD_TOPIC}", "-r", f"coil/current:={CUR_TOPIC}"],
                   env)
    try:
        deadline = time.monotonic() + 20.0
        while probe.pub.get_subscription_count() < 1 or probe.node.count_publishers(
                CUR_TOPIC) < 1:
            assert time.monotonic() < deadline, "the driver did not connect"
            probe.spin(0.05)
        probe.spin(0.5)
        assert probe.currents == []  # lock-step: nothing before a command
        commands = [1.0, 1.0, 7.5, math.nan, 1.0]
        for k, command in enumerate(commands):
            probe.pub.publish(Float64(data=command))
            deadline = time.monotonic() + 5.0
            while len(probe.currents) <= k:
                assert time.monotonic() < deadline, f"no reply to command {k}"
                probe.spin(0.01)
        # the first diagnostics that counts both rejected commands (one published between the
        # 7.5 A and the NaN counts only the first: seen once under load)
        d = probe.wait_diag(lambda d: d.values.get("rejected_commands") == "2", 2.0)
        assert d.level == WARN
        assert (d.values["out_of_range_commands"], d.values["non_finite_commands"]) == ("1", "1")
        assert "watchdog_trips" not in d.values  # lock-step: no watchdog
        driver.send_signal(signal.SIGINT)
        deadline = time.monotonic() + 10.0
        while driver.poll() is None and time.monotonic() < deadline:
            probe.spin(0.02)
        probe.spin(0.2)
        assert driver.returncode == 0
    finally:
        stop(driver)
    # hand computation: the lag (tau 20 ms, slew 200 A/s never reached from 0 A) holds 1 A
    # through the rejected 7.5 A and NaN; the stop ramps the end current at 0.2 A per step
    tau, dt = 0.02, 0.001
    decay = math.exp(-dt / tau)
    end, expected = 0.0, []
    for _ in commands:
        target = 1.0
        mean = target + (end - target) * (tau / dt) * (1.0 - decay)
        end = target + (end - target) * decay
        expected.append(mean)
    i5 = end  # 1 - exp(-5 ms / 20 ms) = 0.2212 A
    assert 0.2 < i5 < 0.4
    expected += [i5 - 0.1, (i5 - 0.2) ** 2 / (2 * 0.2), 0.0]  # full step, part step, 0 A
    got = [c for _, c in probe.currents]
    assert got == pytest.approx(expected, abs=1e-12)
    assert got[-1] == 0.0


def _standin_log(path: Any) -> list[tuple[float, float, str]]:
    rows = []
    for line in path.read_text().splitlines():
        t, current, _, event = line.split(",")
        rows.append((float(t), float(current), event))
    return rows


def test_standin_amplifier_has_the_same_watchdog_and_logs_its_zero(
        env: dict[str, str], probe: Probe, tmp_path: Any) -> None:
    """tests/standin_coil_driver.py in real time (a lab engineer's own amplifier node): its
    own log, on the shared monotonic clock, shows the trip, the ramp at its slew and 0 A
    within the timeout + ramp; a SIGTERM while commanded ends its log on 0 A."""
    log = tmp_path / "standin.csv"
    driver = start([sys.executable, str(ROOT / "tests" / "standin_coil_driver.py"),
                    "--command-topic", CMD_TOPIC, "--current-topic", CUR_TOPIC,
                    "--time-mode", "realtime", "--tau-s", "0.005", "--log", str(log)], env)
    try:
        probe.wait_connected()
        probe.spin(0.3, 1.5)
        t_last = probe.last_sent_s
        probe.spin(0.2)
        rows = _standin_log(log)
        after = [r for r in rows if r[0] > t_last]
        trip = next(r for r in after if r[2] == "trip")
        zero = next(r for r in after if r[2] == "zero")
        assert TIMEOUT_S < trip[0] - t_last <= TIMEOUT_S + DT_S + SCHED_TOLERANCE_S
        ramp = [c for t, c, e in after if trip[0] <= t <= zero[0] and e in ("ramp", "zero")]
        assert ramp[-1] == 0.0
        assert all(0.0 <= a - b <= 0.2 + 1e-9 for a, b in itertools.pairwise(ramp))
        # the ramp is counted in the stand-in's ticks: on a loaded machine a tick the OS ran
        # late stretches it in wall time by that lateness, which its own log shows
        ticks = [t for t, _, e in rows if trip[0] <= t <= zero[0]]
        late_s = late_beyond_period_s(ticks, DT_S)
        print(f"standin: 0 A {1e3 * (zero[0] - t_last):.1f} ms after the last command, its "
              f"ticks {1e3 * late_s:.1f} ms late in the ramp")
        assert zero[0] - t_last <= (TIMEOUT_S + _ramp_time_s(1.5, SLEW_A_PER_S) + DT_S
                                    + SCHED_TOLERANCE_S + late_s)
        assert probe.currents[-1][1] == 0.0  # and what it published says so
        # resume, then SIGTERM while commanded: its last applied current is 0 A
        probe.spin(0.3, 1.0)
        assert probe.currents[-1][1] == pytest.approx(1.0, abs=1e-6)
        t_sig = time.monotonic()
        driver.send_signal(signal.SIGTERM)
        deadline = t_sig + 10.0
        while driver.poll() is None and time.monotonic() < deadline:
            probe.spin(0.02, 1.0)
        assert driver.returncode == 0
    finally:
        out = stop(driver)
    rows = _standin_log(log)
    events = [e for _, _, e in rows]
    assert "resume" in events
    assert events[-1] == "exit"
    assert rows[-1][1] == 0.0
    stop_t = next(t for t, _, e in rows if e == "stop")
    zero_t = next(t for t, _, e in rows if e == "zero" and t >= stop_t)
    # as for the trip: the stand-in's own late ticks (its log) stretch the ramp in wall time
    stop_ticks = [t for t, _, _ in rows if stop_t <= t <= zero_t]
    stop_late_s = late_beyond_period_s(stop_ticks, DT_S)
    print(f"standin: 0 A {1e3 * (zero_t - stop_t):.1f} ms after its stop, its ticks "
          f"{1e3 * stop_late_s:.1f} ms late")
    assert zero_t - stop_t <= (_ramp_time_s(1.0, SLEW_A_PER_S) + DT_S + SCHED_TOLERANCE_S
                               + stop_late_s)
    assert "standin: watchdog trip 1" in out


def _commander(topic: str, value: float) -> int:
    """A separate commanding process: ``value`` on ``topic`` at 1 kHz until stopped."""
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    rclpy.init()
    node = rclpy.create_node("failsafe_commander")
    pub = node.create_publisher(Float64, topic, QoSProfile(
        depth=100, reliability=ReliabilityPolicy.RELIABLE))
    executor = EventsExecutor()
    executor.add_node(node)
    msg, next_s = Float64(data=value), time.monotonic()
    try:
        while rclpy.ok():
            now = time.monotonic()
            if now >= next_s:
                pub.publish(msg)
                next_s = max(next_s + 0.001, now)
            executor.spin_once(timeout_sec=min(max(next_s - now, 0.0), 0.0005))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__" and len(sys.argv) == 4 and sys.argv[1] == "--commander":
    raise SystemExit(_commander(sys.argv[2], float(sys.argv[3])))
