"""OS scheduling of a node's process: CPU affinity, SCHED_FIFO priority and nice value.

The knobs of ros2_control's controller_manager and of ``taskset``/``chrt``/``nice``, for a
real-time loop. Every node declares :class:`SchedulingParameters`;
:meth:`mreseat.runtime.graph_node.GraphNode.start_scheduling` applies them with
:func:`apply_scheduling` when the node starts spinning (not at construction, so a node whose
parameters are then refused never changes the process's scheduling).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from mreseat.runtime.parameters import param
from mreseat_core.errors import ParameterError

__all__ = ["SchedulingParameters", "apply_scheduling", "thread_ids", "thread_is_fifo"]


@dataclass(frozen=True, slots=True)
class SchedulingParameters:
    """OS scheduling of a node's process (every node declares these three).

    They act on every thread of the process, DDS's receive threads included (a loop is only
    as prompt as the thread that hands it its message), and threads started later inherit
    them. In one process (``mreseat launch --single-process``) the nodes share the threads,
    so the last node's non-default values win.
    """

    cpu_affinity: tuple[int, ...] = param(
        (), "CPUs this node's process may run on (taskset); [] = unchanged"
    )
    thread_priority: int = param(
        0, "SCHED_FIFO priority of the process's threads (chrt -f; 1..99); 0 = unchanged",
        low=0, high=99,
    )
    nice: int = param(0, "Nice value of the process's threads (0 = unchanged)", low=-20, high=19)

    def __post_init__(self) -> None:
        cpus = os.cpu_count() or 1
        bad = [c for c in self.cpu_affinity if not 0 <= c < cpus]
        if bad:
            msg = (f"cpu_affinity={list(self.cpu_affinity)!r} names CPU(s) {bad}; expected "
                   f"ids 0..{cpus - 1} of this machine")
            raise ParameterError(msg)


def thread_ids() -> list[int]:
    """Ids of this process's threads (not Linux: ``[0]``, the calling thread)."""
    try:
        return [int(t) for t in os.listdir("/proc/self/task")]
    except OSError:  # not Linux: the calling thread only
        return [0]


def apply_scheduling(params: SchedulingParameters) -> list[str]:
    """Apply ``params`` to every thread of this process; returns what could not be applied.

    A refused setting (no CAP_SYS_NICE for SCHED_FIFO, a CPU outside the cgroup's set) is
    reported, not raised: the node runs on with the default scheduling and says so.
    """
    problems: list[str] = []
    for tid in thread_ids():
        try:
            if params.cpu_affinity:
                os.sched_setaffinity(tid, set(params.cpu_affinity))
            if params.thread_priority > 0:
                os.sched_setscheduler(tid, os.SCHED_FIFO,
                                      os.sched_param(params.thread_priority))
            if params.nice:
                os.setpriority(os.PRIO_PROCESS, tid, params.nice)
        except (OSError, AttributeError) as err:  # AttributeError: not Linux
            problems.append(f"thread {tid}: {err}")
    return problems


def thread_is_fifo() -> bool:
    """True if the calling thread runs under ``SCHED_FIFO``."""
    try:
        return os.sched_getscheduler(0) == os.SCHED_FIFO
    except (OSError, AttributeError):  # AttributeError: not Linux
        return False
