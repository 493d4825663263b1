"""The ROS 2 managed-node state machine as data: states, transitions, paths (no rclpy).

The primary states and transitions of a ROS 2 lifecycle node (design article "Managed
nodes", ``lifecycle_msgs``), the ones the plant, the coil driver and the controller
implement (:class:`mreseat.runtime.managed_node.ManagedGraphNode`) and the launcher drives
(:mod:`mreseat.launcher.lifecycle_plan`):

=============  ============================  ===========================================
transition     from                          to (on SUCCESS; FAILURE: back to ``from``)
=============  ============================  ===========================================
configure      unconfigured                  inactive
activate       inactive                      active
deactivate     active                        inactive
cleanup        inactive                      unconfigured
shutdown       unconfigured, inactive,       finalized
               active
=============  ============================  ===========================================

What the states mean for the coil current (the fail-safe state is 0 A): only an **active**
node energises the coil. ``deactivate`` (and ``shutdown`` from active, which deactivates
first) is the way down to 0 A: the controller commands 0 A and answers no more states, the
driver ramps the coil to 0 A at its slew limit and ignores commands. :func:`path` gives the
transitions from one state to another the way a lifecycle manager walks them (nav2's
``lifecycle_manager``: configure then activate at start-up; deactivate then cleanup or
shutdown at the end), always through ``deactivate`` when leaving ``active``.
"""

from __future__ import annotations

from typing import Literal

__all__ = ["PRIMARY_STATES", "TRANSITIONS", "PrimaryState", "TransitionName", "energised",
           "goal_of", "path"]

PrimaryState = Literal["unconfigured", "inactive", "active", "finalized"]
TransitionName = Literal["configure", "activate", "deactivate", "cleanup", "shutdown"]

PRIMARY_STATES: tuple[PrimaryState, ...] = ("unconfigured", "inactive", "active", "finalized")

TRANSITIONS: dict[TransitionName, tuple[tuple[PrimaryState, ...], PrimaryState]] = {
    "configure": (("unconfigured",), "inactive"),
    "activate": (("inactive",), "active"),
    "deactivate": (("active",), "inactive"),
    "cleanup": (("inactive",), "unconfigured"),
    "shutdown": (("unconfigured", "inactive", "active"), "finalized"),
}
"""``transition: (states it starts from, the state it reaches on SUCCESS)``."""

_UP: tuple[TransitionName, ...] = ("configure", "activate")


def energised(state: str) -> bool:
    """True in the only state in which a node may command or drive a current above 0 A."""
    return state == "active"


def goal_of(transition: TransitionName, state: str) -> PrimaryState:
    """The state ``transition`` reaches from ``state`` on SUCCESS.

    Raises
    ------
    ValueError
        ``transition`` does not start from ``state`` (the state machine refuses it).
    """
    starts, goal = TRANSITIONS[transition]
    if state not in starts:
        msg = (f"transition {transition!r} is not available in state {state!r}; it starts "
               f"from {list(starts)}")
        raise ValueError(msg)
    return goal


def path(start: str, goal: str) -> tuple[TransitionName, ...]:
    """The transitions from ``start`` to ``goal``, leaving ``active`` by ``deactivate``.

    ``path("unconfigured", "active") == ("configure", "activate")`` (autostart, a manager's
    start-up); ``path("active", "finalized") == ("deactivate", "shutdown")`` (0 A first);
    ``path("active", "unconfigured") == ("deactivate", "cleanup")``; ``()`` when
    ``start == goal``.

    Raises
    ------
    ValueError
        An unknown state, or ``goal`` cannot be reached (nothing leaves ``finalized``).
    """
    for state in (start, goal):
        if state not in PRIMARY_STATES:
            msg = f"state {state!r} is unknown; expected one of {list(PRIMARY_STATES)}"
            raise ValueError(msg)
    if start == goal:
        return ()
    if start == "finalized":
        msg = f"no transition leaves 'finalized' (wanted {goal!r})"
        raise ValueError(msg)
    if goal == "finalized":
        return ("deactivate", "shutdown") if start == "active" else ("shutdown",)
    rank = {"unconfigured": 0, "inactive": 1, "active": 2}
    here, there = rank[start], rank[goal]
    if there > here:
        return _UP[here:there]
    down: tuple[TransitionName, ...] = ("cleanup", "deactivate")
    return tuple(reversed(down[there:here]))
