"""The lifecycle logic without ROS: the state machine's paths and the launcher's plan."""

from __future__ import annotations

import sys

import pytest

from mreseat.launcher.lifecycle_plan import (
    ACTIVATE_TIMEOUT_S,
    AUTOSTART_OFF,
    CONFIGURE_TIMEOUT_S,
    SERVICE_WAIT_S,
    ManagedNode,
    Startup,
    stop_stages,
)
from mreseat.runtime.lifecycle_states import (
    PRIMARY_STATES,
    TRANSITIONS,
    energised,
    goal_of,
    path,
)

DRIVER = ManagedNode("coil_driver", "coil_driver", "/coil_driver")
CONTROLLER = ManagedNode("controller", "controller", "/controller")
PLANT = ManagedNode("plant", "plant", "/plant")


def _walk(start: str, transitions: tuple[str, ...]) -> str:
    """Apply ``transitions`` with the table (an independent check of ``path``)."""
    state = start
    for name in transitions:
        starts, goal = TRANSITIONS[name]  # type: ignore[index]
        assert state in starts, (state, name)
        state = goal
    return state


@pytest.mark.parametrize("start", PRIMARY_STATES)
@pytest.mark.parametrize("goal", PRIMARY_STATES)
def test_path_reaches_the_goal_and_leaves_active_by_deactivate(start: str, goal: str) -> None:
    if start == "finalized" and goal != "finalized":
        with pytest.raises(ValueError, match="finalized"):
            path(start, goal)
        return
    steps = path(start, goal)
    assert _walk(start, steps) == goal
    if start == "active" and goal != "active":
        assert steps[0] == "deactivate"  # 0 A first, whatever comes next


def test_paths_a_manager_walks() -> None:
    assert path("unconfigured", "active") == ("configure", "activate")
    assert path("active", "finalized") == ("deactivate", "shutdown")
    assert path("inactive", "finalized") == ("shutdown",)
    assert path("active", "unconfigured") == ("deactivate", "cleanup")
    assert path("active", "active") == ()
    with pytest.raises(ValueError, match="unknown"):
        path("running", "active")


def test_only_active_energises_and_goal_of_refuses_bad_transitions() -> None:
    assert [s for s in PRIMARY_STATES if energised(s)] == ["active"]
    assert goal_of("deactivate", "active") == "inactive"
    assert goal_of("shutdown", "unconfigured") == "finalized"
    with pytest.raises(ValueError, match="not available in state 'unconfigured'"):
        goal_of("activate", "unconfigured")


def test_startup_configures_each_node_when_its_service_appears_then_activates_in_order() -> None:
    startup = Startup([PLANT, CONTROLLER, DRIVER], 0.0)
    ready = {"plant": False, "controller": False, "coil_driver": False}

    def is_ready(node: ManagedNode) -> bool:
        return ready[node.key]

    assert startup.due(is_ready, 0.1) == []
    ready["plant"] = True
    assert startup.due(is_ready, 0.2) == [(PLANT, "configure")]  # no wait for the others
    assert startup.due(is_ready, 0.3) == []  # sent once
    ready["controller"] = ready["coil_driver"] = True
    sent = startup.due(is_ready, 0.4)
    assert sorted(n.key for n, t in sent) == ["coil_driver", "controller"]
    assert {t for _, t in sent} == {"configure"}
    assert startup.answered(PLANT, True, 0.5) == []
    assert startup.answered(DRIVER, True, 0.6) == []
    # all configured: the actuation path is activated first, one stage at a time
    assert startup.answered(CONTROLLER, True, 0.7) == [(DRIVER, "activate")]
    assert startup.answered(DRIVER, True, 0.8) == [(CONTROLLER, "activate")]
    assert startup.answered(CONTROLLER, True, 0.9) == [(PLANT, "activate")]
    assert not startup.done
    assert startup.answered(PLANT, True, 1.0) == []
    assert startup.done
    assert not startup.error
    assert startup.active == ["coil_driver", "controller", "plant"]


def test_a_failed_configure_ends_the_startup_naming_the_node() -> None:
    startup = Startup([PLANT, DRIVER], 0.0)
    startup.due(lambda n: True, 0.0)
    assert startup.answered(DRIVER, False, 0.1) == []
    assert startup.error == "lifecycle: configure of /coil_driver failed (the node's log says why)"
    assert not startup.done
    assert startup.answered(PLANT, True, 0.2) == []  # nothing more is sent
    assert startup.due(lambda n: True, 0.3) == []
    assert startup.active == []


def test_startup_timeouts_name_the_missing_or_silent_node() -> None:
    startup = Startup([PLANT, DRIVER], 0.0)
    startup.due(lambda n: n is DRIVER, 0.0)
    assert startup.due(lambda n: n is DRIVER, SERVICE_WAIT_S + 0.1) == []
    assert startup.error == (f"lifecycle: no change_state service of ['/plant'] after "
                             f"{SERVICE_WAIT_S:g} s")
    late = Startup([PLANT], 0.0)
    late.due(lambda n: True, 0.0)
    late.due(lambda n: True, SERVICE_WAIT_S + CONFIGURE_TIMEOUT_S + 1.0)
    assert "configure of ['/plant'] not answered" in late.error
    stalled = Startup([DRIVER], 0.0)
    stalled.due(lambda n: True, 0.0)
    assert stalled.answered(DRIVER, True, 1.0) == [(DRIVER, "activate")]
    stalled.due(lambda n: True, 1.0 + ACTIVATE_TIMEOUT_S + 0.1)
    assert "activate of ['/coil_driver'] not answered" in stalled.error
    assert stalled.active == []


def test_stop_deactivates_controllers_then_drivers_never_the_plant() -> None:
    second = ManagedNode("controller_", "controller", "/b/controller")
    assert stop_stages([PLANT, DRIVER, CONTROLLER, second]) == [[CONTROLLER, second], [DRIVER]]
    assert stop_stages([PLANT]) == []
    assert stop_stages([DRIVER]) == [[DRIVER]]


def test_full_names_and_autostart_off() -> None:
    assert ManagedNode.full_name("", "plant") == "/plant"
    assert ManagedNode.full_name("/rig1", "plant") == "/rig1/plant"
    assert AUTOSTART_OFF == ("--ros-args", "-p", "autostart:=false")


def test_the_plan_and_the_state_table_load_no_ros() -> None:
    import subprocess

    code = ("import sys, mreseat.launcher.lifecycle_plan, mreseat.runtime.lifecycle_states;"
            "bad=[m for m in sys.modules if m.split('.')[0] in ('rclpy','lifecycle_msgs')];"
            "print(bad); raise SystemExit(1 if bad else 0)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=False)
    assert result.returncode == 0, result.stdout + result.stderr


def test_a_parent_whose_main_thread_has_exited_counts_as_dead() -> None:
    """The launcher is multi-threaded since it is a lifecycle client: when it is killed, its
    children can get the parent-death signal while ``getppid`` still names it (re-parented to
    one of its dying threads); its zombie main thread must count as dead (else an orphaned
    recorder drained a whole second: tests/test_process_faults.py)."""
    import os
    import time

    from mreseat.runtime.parent_watch import ParentWatch, process_exiting

    assert not process_exiting(os.getpid())
    assert not ParentWatch(os.getppid()).died()
    assert ParentWatch(os.getppid() + 1 if os.getppid() > 1 else 2).died()
    pid = os.fork()
    if pid == 0:  # the child exits at once and stays a zombie until reaped below
        os._exit(0)
    try:
        deadline = time.monotonic() + 5.0
        while not process_exiting(pid) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert process_exiting(pid)  # a zombie: exited, not yet reaped
    finally:
        os.waitpid(pid, 0)
    assert process_exiting(pid)  # gone
