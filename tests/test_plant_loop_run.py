"""PlantLoop: the plant node's run without ROS, on a hand-set clock and a recording stepper.

Each test drives the loop as the node does (watchdog, floor chunks, measured currents,
ticks) and checks the steps taken against a sequence written out by hand: which floor
sample and which current each step gets, what is published, counted and when the run ends.
The rate is 1024 Hz, so step times k/1024 s are exact in binary.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mreseat.plant_loop.loop import NOT_CONNECTED_HINT, PlantLoop
from mreseat_core.errors import SimulationError

RATE_HZ = 1024.0
DT = 1 / 1024
WATCHDOG_S = 1 / 256  # the node's is 5 ms; this one is exact in binary


@dataclass(frozen=True)
class Settings:
    rate_hz: float = RATE_HZ
    time_mode: str = "lockstep"
    duration_s: float = 0.0
    initial_current_a: float = 0.0
    command_timeout_s: float = 2.0
    first_reply_timeout_s: float = 10.0
    startup_timeout_s: float = 60.0
    startup_settle_s: float = 1.0
    floor_timeout_s: float = 10.0
    floor_buffer_s: float = 60.0
    pairing_horizon_s: float = 0.1
    monitor_command: bool = True
    silence_periods: int = 20
    fault_timeout_s: float = 0.5


class FakeClock:
    def __init__(self, t_s: float) -> None:
        self.t_s = t_s

    def __call__(self) -> float:
        return self.t_s


class RecordingStepper:
    """Records (time_s, x0, x0', x0'', current) per step; fails at step ``fail_at``."""

    def __init__(self, fail_at: int | None = None) -> None:
        self.calls: list[tuple[float, float, float, float, float]] = []
        self.fail_at = fail_at

    def step(self, sample: Any, current_a: float) -> tuple[str, int]:
        if len(self.calls) == self.fail_at:
            msg = "the plant state became non-finite"
            raise SimulationError(msg)
        self.calls.append((sample.time_s, sample.displacement_m, sample.velocity_m_per_s,
                           sample.accel_m_per_s2, current_a))
        return ("outputs", len(self.calls) - 1)


class Rig:
    """A PlantLoop with its callbacks recorded."""

    def __init__(self, stepper: Any = None, t_s: float = 100.0, **settings: Any) -> None:
        self.clock = FakeClock(t_s)
        self.stepper = stepper or RecordingStepper()
        self.published: list[tuple[int, int, Any]] = []
        self.finished: list[str] = []
        self.reports: list[tuple[str, str]] = []
        self.loop = PlantLoop(
            self.stepper, Settings(**settings),  # type: ignore[arg-type]
            publish=lambda outputs, k, stamp_ns: self.published.append((k, stamp_ns, outputs)),
            on_finish=self.finished.append,
            report=lambda level, message: self.reports.append((level, message)),
            topics={"current": "/drv/current", "command": "/drv/setpoint"}, clock=self.clock)

    def floor(self, indices: list[int]) -> None:
        """A chunk with sample k = (k [m], 10 k [m/s], 100 k [m/s^2])."""
        self.loop.floor.arrived()
        x = np.array(indices, dtype=float)
        stamps = np.array([round(k * 1e9 / RATE_HZ) for k in indices], dtype=np.int64)
        assert self.loop.floor.add(stamps, x, 10 * x, 100 * x, self.loop.k_next), (
            self.loop.floor.last_rejection)
        self.loop.step_if_ready()

    def start(self) -> None:
        """Connect, settle, start (as the node's watchdog does)."""
        assert not self.loop.watchdog(lambda: True)
        self.clock.t_s += self.loop.settings.startup_settle_s
        assert self.loop.watchdog(lambda: False)  # connected once is enough
        self.loop.start()
        if not self.loop.realtime:
            self.loop.step_if_ready()  # lock-step: step 0 (the node's _start)

    def wait(self, seconds: float) -> None:
        """Run the node's watchdog every WATCHDOG_S (exact in binary) for ``seconds``."""
        for _ in range(round(seconds / WATCHDOG_S)):
            self.clock.t_s += WATCHDOG_S
            self.loop.watchdog(lambda: True)

    @property
    def currents(self) -> list[float]:
        return [call[4] for call in self.stepper.calls]


def test_start_up_waits_for_the_graph_then_settles() -> None:
    rig = Rig(startup_settle_s=0.5)
    assert not rig.loop.watchdog(lambda: False)
    rig.clock.t_s = 110.0
    assert not rig.loop.watchdog(lambda: True)  # connected at 110 s
    rig.clock.t_s = 110.25
    assert not rig.loop.watchdog(lambda: True)
    rig.clock.t_s = 110.5
    assert rig.loop.watchdog(lambda: True)  # settled: start now
    assert rig.finished == []


def test_start_up_gives_up_after_the_timeout() -> None:
    rig = Rig(startup_timeout_s=5.0)
    rig.clock.t_s = 105.0
    assert not rig.loop.watchdog(lambda: False)
    assert rig.finished == []
    rig.clock.t_s = 105.5
    assert not rig.loop.watchdog(lambda: False)
    error = "graph not connected after 5.0 s" + NOT_CONNECTED_HINT  # what to check
    assert rig.finished == [error]
    assert rig.loop.error == error
    rig.loop.watchdog(lambda: False)
    rig.loop.finish("again")
    assert rig.finished == [error]  # ends once
    rig = Rig(startup_timeout_s=5.0)
    rig.clock.t_s = 105.5  # what is missing, named by the node
    assert not rig.loop.watchdog(lambda: False, lambda: "no coil driver publishing /c")
    assert rig.loop.error == ("graph not connected after 5.0 s (no coil driver publishing /c)"
                              + NOT_CONNECTED_HINT)


def test_nothing_is_stepped_before_the_start() -> None:
    rig = Rig()
    rig.floor([0, 1, 2])
    rig.loop.current(1.0)
    assert rig.published == []
    assert rig.loop.replies.unmatched == 1


def test_lockstep_steps_once_per_reply_with_the_replied_current() -> None:
    rig = Rig(initial_current_a=0.125)
    rig.floor([0, 1, 2, 3])
    rig.start()
    assert [(k, s) for k, s, _ in rig.published] == [(0, 0)]
    rig.loop.step_if_ready()  # no reply yet: no step
    assert len(rig.published) == 1
    rig.clock.t_s += 0.25
    rig.loop.current(0.5)
    rig.clock.t_s += 0.5
    rig.loop.current(1.5)
    # stamps round(k * 1e9 / 1024) [ns], halves to even: 976562.5 -> 976562, 2929687.5 ->
    # 2929688
    assert [(k, s) for k, s, _ in rig.published] == [(0, 0), (1, 976562), (2, 1953125)]
    rig.loop.current(1.5)
    assert rig.published[3][:2] == (3, 2929688)
    assert rig.stepper.calls[:3] == [(0.0, 0.0, 0.0, 0.0, 0.125), (DT, 1.0, 10.0, 100.0, 0.5),
                                     (2 * DT, 2.0, 20.0, 200.0, 1.5)]
    assert list(rig.loop.replies.latencies_s) == [0.25, 0.5, 0.0]
    assert rig.loop.replies.matched == 3
    assert rig.published[2][2] == ("outputs", 2)  # the stepper's outputs are published


def test_lockstep_a_second_reply_only_updates_the_held_current() -> None:
    rig = Rig()
    rig.floor([0, 1])
    rig.start()
    rig.loop.current(0.5)   # answers step 0: step 1 taken
    rig.loop.current(0.75)  # answers step 1; sample 2 is missing
    rig.loop.current(1.0)   # nothing awaits it: held for the next step
    assert rig.loop.replies.unmatched == 1
    assert rig.loop.replies.matched == 2
    assert len(rig.published) == 2
    rig.floor([2])
    assert rig.currents == [0.0, 0.5, 1.0]


def test_lockstep_waits_for_a_floor_sample_that_comes_after_the_reply() -> None:
    rig = Rig()
    rig.floor([0])
    rig.start()
    rig.loop.current(0.5)
    assert len(rig.published) == 1  # sample 1 not here
    rig.floor([1, 2])
    assert [k for k, _, _ in rig.published] == [0, 1]
    assert rig.currents == [0.0, 0.5]


def test_lockstep_a_missing_measured_current_names_the_coil_driver_and_the_step() -> None:
    """The command for step 1's state came, its measured current did not: after exactly
    command_timeout_s the run ends naming the driver; the late reply is discarded."""
    rig = Rig(command_timeout_s=2.0, initial_current_a=0.25)
    rig.floor([0, 1, 2, 3])
    rig.start()
    rig.loop.command(rig.clock.t_s)
    rig.loop.current(0.5)  # step 0 answered: step 1 taken at 101 s
    assert len(rig.published) == 2
    rig.loop.command(rig.clock.t_s)  # the controller answered step 1's state
    rig.wait(2.0)  # exactly the timeout: still waiting, not a fault
    assert rig.clock.t_s == 103.0
    assert rig.finished == []
    rig.wait(WATCHDOG_S)
    assert rig.finished == [
        "lock-step step 1: coil_driver silent: the command for the state of step 1 came on "
        "/drv/setpoint, no measured current on /drv/current for 2.004 s (command_timeout_s "
        "2.0 s)"]
    summary = rig.loop.summary()
    assert (summary["fault_node"], summary["fault_step"], summary["fault_topic"]) == (
        "coil_driver", 1, "/drv/current")
    assert summary["late_commands"] == 1
    assert summary["level"] == "error"
    assert summary["status"] == rig.finished[0]
    rig.loop.current(1.0)  # the late reply: discarded, never paired with a later state
    rig.wait(WATCHDOG_S)
    assert rig.currents == [0.25, 0.5]
    assert len(rig.published) == 2
    assert rig.loop.summary()["late_replies"] == 1
    assert rig.loop.replies.matched == 1


def test_lockstep_a_missing_command_names_the_controller() -> None:
    rig = Rig(command_timeout_s=0.5)
    rig.floor([0, 1, 2, 3])
    rig.start()
    for _ in range(2):  # steps 0 and 1 answered (command, then current)
        rig.loop.command(rig.clock.t_s)
        rig.loop.current(0.5)
    assert rig.loop.k_next == 3  # step 2 published, no command for it
    rig.wait(0.5)  # exactly the timeout: still waiting
    assert rig.finished == []
    rig.wait(WATCHDOG_S)
    assert rig.finished == [
        "lock-step step 2: controller silent: no command on /drv/setpoint for the state of "
        "step 2 for 0.504 s (command_timeout_s 0.5 s)"]
    assert rig.loop.fault_node == "controller"
    assert rig.loop.fault_step == 2


def test_lockstep_without_a_working_command_monitor_names_both() -> None:
    """No command seen all run (monitor not remapped like the driver) or monitoring off:
    the plant cannot tell which one is silent and says so."""
    for monitor, how in ((True, "the monitor of /drv/setpoint received no command all run"),
                         (False, "monitor_command is off")):
        rig = Rig(command_timeout_s=0.5, monitor_command=monitor)
        rig.floor([0, 1, 2])
        rig.start()
        rig.loop.current(0.5)
        rig.wait(0.5 + WATCHDOG_S)
        assert rig.finished[0].startswith(
            "lock-step step 1: coil_driver or controller silent: no measured current on "
            "/drv/current for the state of step 1 for 0.504 s"), rig.finished
        assert how in rig.finished[0]
        assert rig.loop.fault_node == "coil_driver"


def test_lockstep_a_missing_first_command_names_the_controller() -> None:
    rig = Rig(command_timeout_s=0.5, first_reply_timeout_s=1.5)
    rig.floor([0, 1])
    rig.start()
    rig.wait(1.5 + WATCHDOG_S)
    assert rig.loop.fault_node == "controller"
    assert rig.loop.fault_step == 0
    assert rig.finished == [
        "lock-step step 0: controller silent: no command on /drv/setpoint for the state of "
        "step 0 for 1.504 s (first_reply_timeout_s 1.5 s)"]


def test_lockstep_step_0_waits_first_reply_timeout_s_later_steps_command_timeout_s() -> None:
    """Step 0's reply may come only once the controller and the driver have matched over
    DDS: it waits ``first_reply_timeout_s``; every later step ``command_timeout_s``."""
    rig = Rig(command_timeout_s=0.5, first_reply_timeout_s=3.0)
    rig.floor([0, 1, 2])
    rig.start()
    rig.wait(2.5)  # five times command_timeout_s: step 0 still waits
    assert rig.finished == []
    rig.loop.command(rig.clock.t_s)
    rig.loop.current(0.5)
    assert rig.loop.k_next == 2  # step 1 published
    rig.wait(0.5 + WATCHDOG_S)
    assert rig.loop.fault_step == 1
    assert rig.finished[0].endswith("(command_timeout_s 0.5 s)"), rig.finished


def test_lockstep_no_timeout_decision_after_the_plants_own_stall() -> None:
    """A watchdog call 3 s after the previous one (the plant's process was stalled) decides
    nothing; the reply received next is taken; a real silence is decided at the next call."""
    rig = Rig(command_timeout_s=2.0)
    rig.floor([0, 1, 2])
    rig.start()
    rig.loop.watchdog(lambda: True)
    rig.clock.t_s += 3.0
    rig.loop.watchdog(lambda: True)
    assert rig.finished == []
    rig.loop.current(0.5)  # queued during the stall
    assert len(rig.published) == 2
    rig.clock.t_s += 0.005
    rig.loop.watchdog(lambda: True)
    rig.clock.t_s += 2.0
    rig.loop.watchdog(lambda: True)  # 2.0 s after the previous call: a stall again
    assert rig.finished == []
    rig.clock.t_s += 0.005
    rig.loop.watchdog(lambda: True)
    assert rig.loop.fault_step == 1


def test_lockstep_ends_after_the_reply_to_the_last_state_of_the_record() -> None:
    rig = Rig()
    rig.floor([0, 1, 2])
    rig.loop.floor.mark_end(round(2 * 1e9 / RATE_HZ))
    rig.start()
    rig.loop.current(0.5)
    rig.loop.current(0.5)
    assert rig.finished == []  # the reply to step 2 has not come
    rig.loop.current(0.5)
    assert rig.finished == [""]
    assert rig.loop.steps == 3


def test_lockstep_ends_after_duration_s() -> None:
    rig = Rig(duration_s=2 * DT)
    rig.floor([0, 1, 2, 3])
    rig.start()
    assert rig.loop.max_steps == 2
    rig.loop.current(0.5)
    rig.loop.current(0.5)
    assert rig.finished == [""]
    assert [k for k, _, _ in rig.published] == [0, 1]


def test_a_failed_step_ends_the_run_with_its_reason() -> None:
    rig = Rig(stepper=RecordingStepper(fail_at=1))
    rig.floor([0, 1, 2])
    rig.start()
    rig.loop.current(0.5)
    assert rig.finished == ["plant step 1 failed: the plant state became non-finite"]
    assert len(rig.published) == 1
    assert rig.loop.summary()["error"] == rig.finished[0]


def test_a_silent_floor_stream_ends_the_run() -> None:
    rig = Rig(floor_timeout_s=10.0)
    rig.floor([0])  # the stream's last message, at 100 s
    rig.start()
    rig.loop.current(0.5)

    def watch_until(t_s: float) -> None:  # the node's 5 ms watchdog
        while rig.clock.t_s < t_s:
            rig.clock.t_s = min(t_s, rig.clock.t_s + 0.005)
            rig.loop.watchdog(lambda: True)

    watch_until(110.0)
    assert rig.finished == []
    watch_until(110.5)
    assert rig.finished == ["excitation silent: no floor sample 1 on floor/trajectory for "
                            "10.0 s"]
    assert rig.loop.fault_node == "excitation"


def realtime(floor: list[int] | None = None, **settings: Any) -> Rig:
    rig = Rig(t_s=8.0 - 1.0, time_mode="realtime", **settings)
    if floor:
        rig.floor(floor)
    rig.start()  # t0 = 8 s
    assert rig.loop.pacer.t0_s == 8.0
    return rig


def test_realtime_a_late_tick_catches_up_and_counts_misses_and_held_currents() -> None:
    rig = realtime(floor=list(range(10)))
    assert rig.published == []  # real time: the ticks take the steps
    rig.clock.t_s = 8.0 + 3.25 * DT
    rig.loop.tick()
    assert [k for k, _, _ in rig.published] == [0, 1, 2, 3]
    assert list(rig.loop.pacer.lateness_s) == [3.25 * DT, 2.25 * DT, 1.25 * DT, 0.25 * DT]
    assert rig.loop.pacer.deadline_misses == 3
    assert rig.loop.held_currents == 3  # steps 1-3 had no new current (step 0 never counts)
    assert len(rig.loop.replies.pending) == 4
    assert len(rig.loop.commands.pending) == 4
    rig.clock.t_s = 8.0 + 3.5 * DT
    rig.loop.tick()  # nothing new is due
    assert len(rig.published) == 4
    rig.loop.commands.answer(8.0 + 3.5 * DT)
    rig.loop.current(0.75)  # pairs with state 0 (published at 8 + 3.25 dt)
    assert list(rig.loop.replies.latencies_s) == [0.25 * DT]
    assert list(rig.loop.commands.latencies_s) == [0.25 * DT]
    assert len(rig.published) == 4  # a reply does not step in real time
    rig.clock.t_s = 8.0 + 4.0 * DT
    rig.loop.tick()
    assert rig.loop.held_currents == 3  # step 4 has the new current
    assert rig.currents == [0.0, 0.0, 0.0, 0.0, 0.75]
    assert rig.loop.pacer.deadline_misses == 3
    summary = rig.loop.summary()
    assert (summary["replies"], summary["awaiting_replies"], summary["awaiting_commands"]) == (
        1, 4, 4)
    assert summary["deadline_misses_per_10000"] == 1e4 * 3 / 5


def test_realtime_a_missing_floor_sample_repeats_the_last_one() -> None:
    rig = realtime(floor=[0])
    rig.clock.t_s = 8.0 + 1.5 * DT
    rig.loop.tick()  # step 1 is due, its sample is late: sample 0 again
    rig.floor([1, 2])  # the late sample comes with the next one
    rig.clock.t_s = 8.0 + 2.5 * DT
    rig.loop.tick()
    calls = rig.stepper.calls
    assert [c[:4] for c in calls] == [(0.0, 0.0, 0.0, 0.0), (DT, 0.0, 0.0, 0.0),
                                      (2 * DT, 2.0, 20.0, 200.0)]
    assert rig.loop.floor.underruns == 1


def test_realtime_no_step_before_the_first_floor_sample() -> None:
    rig = realtime()
    rig.clock.t_s = 8.0 + 0.5 * DT
    rig.loop.tick()
    assert rig.published == []
    assert list(rig.loop.pacer.lateness_s) == [0.5 * DT]  # step 0 was due and tried
    rig.floor([0, 1])
    rig.clock.t_s = 8.0 + 1.5 * DT
    rig.loop.tick()
    assert [k for k, _, _ in rig.published] == [0, 1]


def test_realtime_ends_when_the_record_is_used_up() -> None:
    rig = realtime(floor=[0, 1])
    rig.loop.floor.mark_end(round(1e9 / RATE_HZ))
    rig.clock.t_s = 8.0 + 1.5 * DT
    rig.loop.tick()
    assert rig.finished == []
    rig.clock.t_s = 8.0 + 2.0 * DT
    rig.loop.tick()
    assert rig.finished == [""]
    rig.loop.tick()
    assert rig.loop.steps == 2


def test_realtime_without_monitoring_pairs_no_commands() -> None:
    rig = realtime(floor=[0], monitor_command=False)
    rig.clock.t_s = 8.0
    rig.loop.tick()
    assert len(rig.loop.replies.pending) == 1
    assert not rig.loop.commands.pending
    assert "command_latency_p99_s" not in rig.loop.summary()


def test_idle_window() -> None:
    rig = Rig(t_s=7.0, time_mode="realtime")
    rig.floor([0, 1, 2])
    assert rig.loop.idle()  # before the start
    rig.start()
    rig.loop.pacer.schedule(0)
    rig.loop.tick()
    rig.loop.pacer.schedule(rig.loop.k_next)  # step 1 due at 8 + dt
    assert not rig.loop.idle()  # step 0's measured current has not come
    rig.loop.current(0.5)
    assert rig.loop.idle()  # loop closed, next tick one period away
    rig.clock.t_s = 8.0 + 0.75 * DT
    assert not rig.loop.idle()  # next tick 0.25 periods away
    rig.loop.finish("")
    assert rig.loop.idle()


def test_summary_of_a_lockstep_run() -> None:
    rig = Rig()
    rig.floor([0, 1])
    rig.start()
    rig.clock.t_s += 0.25
    rig.loop.current(0.5)
    summary = rig.loop.summary(bad_messages=2)
    assert list(summary) == [
        "time_mode", "steps", "simulated_s", "wall_s", "replies", "unmatched_replies",
        "unmatched_commands", "awaiting_replies", "awaiting_commands", "expired_replies",
        "expired_commands", "late_replies", "late_command_replies", "late_commands",
        "commands_seen", "held_currents", "longest_gap_ticks_current",
        "longest_gap_ticks_command", "longest_gap_ticks_floor", "silences_coil_driver",
        "silences_controller", "silences_excitation", "deadline_misses",
        "deadline_misses_per_10000", "floor_underruns", "overflow_samples",
        "rejected_floor_chunks", "rejected_floor_samples", "bad_messages",
        "level", "status", "error", "stop_reason", "fault_node", "fault_step", "fault_topic",
        "latency_p50_s", "latency_p99_s", "latency_max_s"]
    assert summary["time_mode"] == "lockstep"
    assert summary["steps"] == 2
    assert summary["simulated_s"] == 2 * DT
    assert summary["wall_s"] == 0.25
    assert summary["replies"] == 1
    assert summary["awaiting_replies"] == 0  # lock-step keeps no FIFO
    assert summary["bad_messages"] == 2
    assert summary["latency_max_s"] == 0.25
    assert (summary["level"], summary["status"]) == ("warn", "2 bad message(s)")
    assert (summary["fault_node"], summary["fault_step"]) == ("", -1)


def test_lockstep_with_the_library_stepper_equals_stepping_it_directly() -> None:
    """The loop hands the stepper floor sample k and the reply to step k-1, nothing else:
    its outputs equal a second stepper driven by hand, to the last bit."""
    from mreseat_plant.excitation.profiles import FloorSample, make_excitation
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.stepper import PlantStepper

    def stepper() -> PlantStepper:
        s = PlantStepper(config=SimulationConfig(coil=None), dt_s=1e-3)
        s.reset()
        return s

    exc = make_excitation("bell412-noise", 0.2, 1000.0, seed=3)
    n = len(exc.accel_m_per_s2)
    reference = stepper()
    rig = Rig(stepper=stepper(), rate_hz=1000.0)
    stamps = np.arange(n, dtype=np.int64) * 1_000_000
    rig.loop.floor.add(stamps, exc.displacement_m, exc.velocity_m_per_s, exc.accel_m_per_s2, 0)
    rig.loop.floor.mark_end(int(stamps[-1]))
    rig.start()
    want = []
    current = 0.0
    for k in range(n):
        sample = FloorSample(k / 1000.0, float(exc.displacement_m[k]),
                             float(exc.velocity_m_per_s[k]), float(exc.accel_m_per_s2[k]))
        want.append(reference.step(sample, current))
        current = 1.5 * abs(np.sin(0.05 * k))  # the "controller's" reply to state k
        rig.loop.current(current)
    assert rig.finished == [""]
    assert [outputs for _, _, outputs in rig.published] == want
    assert [stamp for _, stamp, _ in rig.published] == [k * 1_000_000 for k in range(n)]
