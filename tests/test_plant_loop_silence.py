"""The real-time plant's silence rule, fake clock, sequences written out by hand.

A :class:`~mreseat.plant_loop.silence.SilenceWatch` per input: ``silence_periods`` ticks in
a row without a measured current (coil driver), a command (controller, once one came) or a
floor sample (excitation) make it silent; reported at once, resumed when a message comes,
and a silence of ``fault_timeout_s`` ends the run naming the node. The rate is 1024 Hz so
step times are exact in binary; every tick here falls exactly on its step's deadline.
"""

from __future__ import annotations

from typing import Any

import pytest

from mreseat.plant_loop.health import (
    DEADLINE_MISSES_MIN_STEPS,
    DEADLINE_MISSES_WARN_PER_10000,
    plant_status,
)
from mreseat.plant_loop.silence import SilenceWatch
from tests.test_plant_loop_run import DT, Rig

T0 = 8.0


def realtime(floor: int = 100, **settings: Any) -> Rig:
    settings.setdefault("silence_periods", 3)
    rig = Rig(t_s=T0 - 1.0, time_mode="realtime", **settings)
    rig.floor(list(range(floor)))  # the floor stream's last message: at 7 s
    rig.start()
    assert rig.loop.pacer.t0_s == T0
    return rig


def tick(rig: Rig, k: int) -> None:
    """The tick on step k's deadline."""
    rig.clock.t_s = T0 + k * DT
    rig.loop.tick()


def answer(rig: Rig, k: int, *, command: bool = True, current: bool = True) -> None:
    """The replies to step k's state, half a period after it."""
    rig.clock.t_s = T0 + (k + 0.5) * DT
    if command:
        rig.loop.command(rig.clock.t_s)
    if current:
        rig.loop.current(0.5)


def run_healthy(rig: Rig, steps: int) -> None:
    for k in range(steps):
        tick(rig, k)
        answer(rig, k)


def test_a_silent_driver_is_detected_after_exactly_n_periods_then_resumes() -> None:
    rig = realtime()
    run_healthy(rig, 4)  # the last current: 8 + 3.5 dt, applied at step 4
    for k in (4, 5, 6):
        tick(rig, k)
        answer(rig, k, current=False)  # the controller goes on, the driver is silent
    assert rig.reports == []  # steps 5 and 6 without a new current: not yet
    assert rig.loop.watch_current.gap_ticks == 2
    assert rig.loop.status() == ("ok", "")
    tick(rig, 7)  # the third period without one (3 periods after tick 4, the last with one;
    # 3.5 after the message itself): silent now
    assert rig.reports == [
        ("error", "coil_driver silent: no message on /drv/current for 2.9 ms (3 ticks; last "
                  "message 3.4 ms ago) at step 7")]
    level, message = rig.loop.status()
    assert level == "error"
    assert message == ("coil_driver silent: no message on /drv/current for 2.9 ms (3 ticks; "
                       "last message 3.4 ms ago)")
    assert rig.loop.summary()["silences_coil_driver"] == 1
    answer(rig, 7)  # it answers again
    tick(rig, 8)
    assert rig.reports[1] == ("info", "coil_driver resumed on /drv/current at step 8")
    assert rig.loop.status() == ("warn", "1 silence(s) of an input, resumed")
    assert rig.finished == []
    summary = rig.loop.summary()
    assert summary["longest_gap_ticks_current"] == 3
    assert summary["silences_coil_driver"] == 1
    assert summary["level"] == "warn"


def test_a_silence_of_fault_timeout_s_ends_the_run_naming_the_driver() -> None:
    rig = realtime(fault_timeout_s=8 * DT)
    run_healthy(rig, 4)
    for k in range(4, 12):
        tick(rig, k)
        answer(rig, k, current=False)
    assert rig.finished == []  # tick 4 the last with a current: 7 periods at tick 11
    tick(rig, 12)  # 8 periods
    assert rig.finished == [
        "real time step 12: coil_driver silent: no message on /drv/current for 7.8 ms (8 "
        "ticks; last message 8.3 ms ago), longer than fault_timeout_s (0.0078125 s)"]
    summary = rig.loop.summary()
    assert (summary["fault_node"], summary["fault_step"], summary["fault_topic"]) == (
        "coil_driver", 12, "/drv/current")
    assert summary["level"] == "error"
    assert summary["steps"] == 13


def test_a_silent_controller_is_named_before_the_driver_it_silences() -> None:
    rig = realtime(fault_timeout_s=8 * DT)
    run_healthy(rig, 4)
    for k in range(4, 8):
        tick(rig, k)
    assert [level for level, _ in rig.reports] == ["error", "error"]
    assert rig.reports[0][1] == (
        "controller silent: no message on /drv/setpoint for 2.9 ms (3 ticks; last message "
        "3.4 ms ago) at step 7")
    assert rig.reports[1][1] == (
        "coil_driver silent: no message on /drv/current for 2.9 ms (3 ticks; last message "
        "3.4 ms ago) (the controller is silent too) at step 7")
    for k in range(8, 13):
        tick(rig, k)
    assert rig.loop.fault_node == "controller"
    assert rig.finished[0].startswith(
        "real time step 12: controller silent: no message on /drv/setpoint")


def test_the_controller_is_judged_only_once_a_command_came() -> None:
    """A command monitor that receives nothing (not remapped like the driver) is no alarm."""
    rig = realtime()
    for k in range(10):
        tick(rig, k)
        answer(rig, k, command=False)
    assert rig.reports == []
    assert rig.loop.summary()["silences_controller"] == 0


def test_a_silent_excitation_is_detected_by_underruns_in_a_row() -> None:
    rig = realtime(floor=6)  # samples 0..5, the stream's last message at 7 s
    run_healthy(rig, 6)
    for k in (6, 7):
        tick(rig, k)
        answer(rig, k)
    assert rig.reports == []
    assert rig.loop.floor.underruns == 2
    tick(rig, 8)
    assert rig.reports == [
        ("error", "excitation silent: no floor sample for the step on floor/trajectory for "
                  "2.9 ms (3 ticks; last message 1007.8 ms ago) at step 8")]
    assert rig.loop.summary()["silences_excitation"] == 1


def test_a_catch_up_tick_is_one_missed_period_not_many() -> None:
    """The plant's own stall: one late tick takes steps 5..10 back to back; no current could
    be received between them, so it counts as one period without a current, not six."""
    rig = realtime()
    run_healthy(rig, 4)
    tick(rig, 4)  # with the current of state 3
    tick(rig, 10)
    assert rig.loop.k_next == 11
    assert rig.loop.held_currents == 6  # steps 5..10
    assert rig.loop.watch_current.gap_ticks == 1
    tick(rig, 11)
    assert rig.reports == []
    tick(rig, 12)  # the third period with neither a command nor a current
    assert [message.split(":")[0] for _, message in rig.reports] == [
        "controller silent", "coil_driver silent"]


def test_late_replies_are_discarded_and_counted_never_paired_later() -> None:
    rig = realtime(pairing_horizon_s=4 * DT)
    tick(rig, 0)  # state 0 at 8 s
    rig.clock.t_s = T0 + 4.5 * DT  # state 0 expired at 8 + 4 dt; nothing else pending
    rig.loop.current(0.5)
    assert rig.loop.replies.expired == 1
    assert rig.loop.replies.late == 1
    assert not rig.loop.replies.latencies_s
    tick(rig, 5)
    rig.clock.t_s = T0 + 5.25 * DT
    rig.loop.current(0.5)  # pairs with state 5, its own
    assert list(rig.loop.replies.latencies_s) == [0.25 * DT]
    assert rig.loop.summary()["late_replies"] == 1
    assert rig.loop.status()[0] == "warn"


def test_watch_counts_ticks_and_describes_the_silence() -> None:
    watch = SilenceWatch("coil_driver", "/coil/current", periods=2)
    assert watch.describe(1.0) == (
        "coil_driver silent: no message on /coil/current for 0.0 ms (0 ticks; none yet)")
    watch.arrived(1.0)
    assert not watch.ticked(1.001)
    assert not watch.ticked(1.002)
    assert watch.ticked(1.003)  # detected once ...
    assert not watch.ticked(1.004)  # ... not again while it lasts
    assert watch.events == 1
    assert watch.silent_for_s(1.004) == pytest.approx(0.003)  # from the tick at 1.001
    assert watch.since_last_s(1.004) == pytest.approx(0.004)
    assert not watch.ticked(1.005, delivered=True)
    assert not watch.silent
    assert watch.silent_for_s(1.005) == 0.0
    assert watch.longest_gap_ticks == 3
    with pytest.raises(ValueError, match="periods=0 is invalid"):
        SilenceWatch("x", "/x", periods=0)


def test_status_levels_and_the_deadline_miss_threshold() -> None:
    base = {"fault": "", "silent": [], "silences": 0, "bad_messages": 0, "late_replies": 0,
            "deadline_misses": 0, "steps": 5000}
    assert plant_status(**base) == ("ok", "")
    assert plant_status(**{**base, "fault": "boom"}) == ("error", "boom")
    assert plant_status(**{**base, "silent": ["a", "b"]}) == ("error", "a; b")
    limit = round(DEADLINE_MISSES_WARN_PER_10000 * 5000 / 1e4)  # exactly at the threshold
    assert plant_status(**{**base, "deadline_misses": limit}) == ("ok", "")
    assert plant_status(**{**base, "deadline_misses": limit + 1}) == (
        "warn", "1502 deadline misses per 10000 steps (> 1500)")
    few = DEADLINE_MISSES_MIN_STEPS - 1
    assert plant_status(**{**base, "steps": few, "deadline_misses": few}) == ("ok", "")
    assert plant_status(**{**base, "bad_messages": 2, "late_replies": 1}) == (
        "warn", "2 bad message(s); 1 late reply(ies) discarded")


def test_a_stop_ends_the_run_without_judging_the_actuation_it_stops() -> None:
    """A stop (the launcher's SIGINT, which also stops the controller and the driver): the
    run ends at once, not as a fault; the silence that follows is not judged, the level
    stays OK and the summary says where it stopped. Without the stop the same silence is an
    ERROR (the reference case, second rig)."""
    stopped, reference = realtime(), realtime()
    for rig in (stopped, reference):
        run_healthy(rig, 4)
        tick(rig, 4)  # the controller and the driver are being stopped: no more replies
    stopped.loop.stop("stop requested (SIGINT)")
    assert stopped.finished == [""]
    for k in range(5, 30):
        for rig in (stopped, reference):
            tick(rig, k)
    assert stopped.reports == []
    assert stopped.loop.steps == 5  # nothing stepped after the stop
    assert stopped.loop.status() == ("ok", "")
    summary = stopped.loop.summary()
    assert summary["stop_reason"] == "stopped at step 5 (stop requested (SIGINT))"
    assert (summary["level"], summary["error"], summary["fault_node"]) == ("ok", "", "")
    assert reference.reports[0][0] == "error"  # the same silence, judged
    assert reference.loop.status()[0] == "error"
    stopped.loop.stop("again")  # a second stop changes nothing
    assert stopped.finished == [""]
    assert stopped.loop.summary()["stop_reason"] == summary["stop_reason"]
