"""A process whose parent (the launcher) dies stops itself (no rclpy import: the launcher uses it).

Two mechanisms, because each alone has a hole:

- Linux's parent-death signal: :func:`set_parent_death_signal` asks the kernel to send
  ``SIGTERM`` to this process when the thread that created it exits (``prctl(PR_SET_PDEATHSIG)``,
  kept across ``execve``). The launcher sets it in every child between ``fork`` and ``exec``
  (:func:`child_preexec`, for ``Popen(preexec_fn=...)``), so also an ``executable`` entity of
  a launch file that knows nothing of mreseat stops; a node process sets it again itself
  (:meth:`ParentWatch.start`, e.g. under ``ros2 launch``).
- The race: a parent that died *before* the signal was armed sends nothing. The child then
  compares :func:`os.getppid` with the parent it was started by (the launcher passes its pid
  in ``MRESEAT_PARENT_PID``): an orphan has been re-parented to init or a subreaper.
  :meth:`ParentWatch.died` is that test; :func:`mreseat.runtime.spin.spin_nodes` polls it
  with every stop check (at least every :data:`~mreseat.runtime.spin.STOP_POLL_S`), which also
  covers a system without ``prctl``.

Either way the node process turns it into a normal stop (its fail-safe 0 A first).
"""

from __future__ import annotations

import ctypes
import functools
import os
import signal
from collections.abc import Callable
from pathlib import Path

__all__ = ["PARENT_PID_ENV", "ParentWatch", "child_preexec", "process_exiting",
           "set_parent_death_signal"]

PARENT_PID_ENV = "MRESEAT_PARENT_PID"
"""The launcher's pid, passed to its children: the parent a node process must have."""

_PR_SET_PDEATHSIG = 1


@functools.cache
def _prctl() -> Callable[..., int] | None:
    """libc's ``prctl`` (looked up once, before any ``fork``), None if absent."""
    try:
        return ctypes.CDLL(None, use_errno=True).prctl  # the process's own libc symbols
    except (OSError, AttributeError):  # not Linux
        return None


def set_parent_death_signal(signum: int = signal.SIGTERM) -> bool:
    """Have the kernel send ``signum`` to this process when its parent thread exits.

    Returns False where ``prctl`` is missing (not Linux) or refuses.
    """
    prctl = _prctl()
    if prctl is None:
        return False
    return bool(prctl(_PR_SET_PDEATHSIG, ctypes.c_ulong(int(signum)), 0, 0, 0) == 0)


def child_preexec(parent_pid: int | None = None) -> Callable[[], None]:
    """A ``preexec_fn`` for ``subprocess.Popen``: the child gets ``SIGTERM`` when its parent dies.

    It runs in the child between ``fork`` and ``exec``: it arms the parent-death signal and,
    if the parent (``parent_pid``, default the calling process) is already gone, exits at
    once with status 1 instead of starting the program. It calls only ``prctl`` and
    ``getppid`` (``preexec_fn`` code should do as little as possible).
    """
    expected = os.getpid() if parent_pid is None else parent_pid
    _prctl()  # the lookup happens here, in the parent

    def preexec() -> None:
        set_parent_death_signal(signal.SIGTERM)
        if os.getppid() != expected:
            os._exit(1)

    return preexec


def process_exiting(pid: int) -> bool:
    """True when process ``pid`` is a zombie or dead (its main thread has exited), or gone;
    one read of ``/proc/<pid>/stat``."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True
    state = stat.rsplit(")", 1)[1].split()[0] if ")" in stat else ""
    return state in ("Z", "X", "x")


class ParentWatch:
    """The parent this process must have; :meth:`died` once it has been re-parented."""

    def __init__(self, parent_pid: int) -> None:
        self.parent_pid = parent_pid
        """The pid of the parent the process was started by."""
        self.armed = False
        """True when the parent-death signal is set (Linux)."""

    @classmethod
    def start(cls, signum: int = signal.SIGTERM) -> ParentWatch:
        """Arm the parent-death signal and note the expected parent.

        The expected parent is ``MRESEAT_PARENT_PID`` when the launcher set it (removed from
        the environment, so no grandchild inherits a pid that is not its parent), else the
        parent at this moment. A parent that already died shows at once in :meth:`died`.
        """
        raw = os.environ.pop(PARENT_PID_ENV, "")
        try:
            parent = int(raw) if raw else os.getppid()
        except ValueError:
            parent = os.getppid()
        watch = cls(parent)
        watch.armed = set_parent_death_signal(signum)
        return watch

    def died(self) -> bool:
        """True once the process is no longer the child of :attr:`parent_pid`, or that
        parent is exiting (:func:`process_exiting`).

        The second test matters for a multi-threaded parent (the launcher with its lifecycle
        client's DDS threads): when its main thread, the one that forked the child, exits
        first, the kernel re-parents the child to one of its still-running threads (the same
        pid) and sends the parent-death signal at once, so ``getppid`` has not changed yet
        when the child handles that signal; its zombie main thread shows the exit.
        """
        ppid = os.getppid()
        return ppid != self.parent_pid or process_exiting(ppid)

    def describe(self) -> str:
        """The stop reason for a fail-safe: the dead parent's pid."""
        return f"the parent process (pid {self.parent_pid}, the launcher) died"
