"""The launcher's child processes: started in their own session, their CPU time, stopped
in stages (SIGINT, SIGTERM, SIGKILL), their exit codes in words.

:func:`popen` starts a node or an ``executable`` entity (SIGTERM when the launcher dies,
:mod:`mreseat.runtime.parent_watch`); :func:`stop_processes` is the staged stop
:mod:`mreseat.launcher.run` describes; :func:`cpu_s` reads a live process's CPU time from
``/proc``. No rclpy import.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

from mreseat.runtime.parent_watch import PARENT_PID_ENV, child_preexec

__all__ = ["cpu_s", "exit_text", "interrupt", "popen", "stop_processes"]

_TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")


def cpu_s(pid: int) -> float | None:
    """utime + stime [s] of a live process from /proc (None when it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) * _TICK_S


def exit_text(code: int) -> str:
    """``-9 (SIGKILL)`` for a process killed by a signal, else the code."""
    if code < 0:
        with contextlib.suppress(ValueError):
            return f"{code} ({signal.Signals(-code).name})"
    return str(code)


def stop_processes(procs: Mapping[str, subprocess.Popen[bytes]], grace_s: float,
                   stages: Sequence[Sequence[str]] | None = None,
                   first_grace_s: Sequence[float] = (),
                   hold_s: Sequence[float] = ()) -> dict[str, float]:
    """Stop ``procs`` stage by stage (default: all in one stage).

    When its stage starts, each live process's group gets SIGINT (in the stage's order), then
    SIGTERM ``first_grace_s[stage]`` later (default ``grace_s``), SIGKILL ``grace_s`` after
    that, and it is given up ``grace_s`` after the SIGKILL. Stage ``k + 1`` starts when every
    process of the stages up to ``k`` has exited (or was given up); or, if ``hold_s[k]`` is
    given, already ``hold_s[k]`` after stage ``k`` started, provided the stages before ``k``
    are done (stage ``k``'s processes are still waited for and escalated meanwhile).

    Returns the seconds from the start until each process it stopped was seen exited (5 ms
    polls), in that order; a process that exited before its stage began is not listed.
    """
    t0 = time.monotonic()
    order = [list(stage) for stage in (stages if stages is not None else [list(procs)])]
    exited: dict[str, float] = {}
    finished: set[str] = set()  # exited, or given up
    schedule: dict[str, list[tuple[float, signal.Signals | None]]] = {}
    started: list[float] = []

    def stage_done(index: int) -> bool:
        return all(key in finished for key in order[index])

    def may_start(index: int, now: float) -> bool:
        last = index - 1
        if not all(stage_done(j) for j in range(last)):
            return False
        hold = hold_s[last] if last < len(hold_s) else math.inf
        return stage_done(last) or now - started[last] >= hold

    while True:
        now = time.monotonic()
        for key in list(schedule):
            if procs[key].poll() is not None:
                exited[key] = now - t0
                finished.add(key)
                del schedule[key]
            elif now >= schedule[key][0][0]:
                escalate = schedule[key].pop(0)[1]
                if escalate is None:
                    finished.add(key)
                    del schedule[key]
                else:
                    with contextlib.suppress(ProcessLookupError):
                        os.killpg(procs[key].pid, escalate)
        index = len(started)
        if index < len(order) and (index == 0 or may_start(index, now)):
            started.append(now)
            first = first_grace_s[index] if index < len(first_grace_s) else grace_s
            for key in order[index]:
                if procs[key].poll() is not None:
                    finished.add(key)
                    continue
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(procs[key].pid, signal.SIGINT)
                schedule[key] = [(now + first, signal.SIGTERM),
                                 (now + first + grace_s, signal.SIGKILL),
                                 (now + first + 2 * grace_s, None)]
            continue  # a stage with nothing left to stop lets the next one start at once
        if index == len(order) and not schedule:
            return exited
        time.sleep(0.005)


def interrupt(proc: subprocess.Popen[bytes]) -> None:
    """SIGINT to ``proc``'s process group (a node that did not answer its deactivate)."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGINT)


def popen(cmd: Sequence[str], output: str, env: Mapping[str, str] | None = None,
          stdout_to_stderr: bool = False) -> subprocess.Popen[bytes]:
    """Start ``cmd`` in its own session, with SIGTERM when the launcher dies."""
    stdout: int | None = None
    if output != "screen":
        stdout = subprocess.DEVNULL
    elif stdout_to_stderr:
        with contextlib.suppress(OSError, ValueError, AttributeError):  # no real stderr
            stdout = sys.stderr.fileno()
    child_env = dict(os.environ if env is None else env)
    child_env[PARENT_PID_ENV] = str(os.getpid())
    return subprocess.Popen(list(cmd), start_new_session=True, stdout=stdout, stderr=None,
                            env=child_env, preexec_fn=child_preexec())
