"""Helpers of the ROS end-to-end tests: isolated DDS domain, bounded runs, no stray processes."""

from __future__ import annotations

import contextlib
import json
import os
import random
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
LAUNCH_DIR = ROOT / "ros_ws" / "src" / "mreseat" / "launch"


def random_domain_id() -> int:
    """A random ``ROS_DOMAIN_ID`` of this test process's own range: under pytest-xdist each
    worker draws from its own 100 ids (gw0: 1-100, gw1: 101-200), so two tests running at
    once on two workers never share a domain (with one range, a pair of concurrent graphs
    met in the same domain once in 200, and both runs broke)."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    index = int(worker[2:]) if worker[2:].isdigit() else 0
    first = 1 + 100 * (index % 2)
    return random.SystemRandom().randint(first, first + 99)


def ros_env() -> dict[str, str]:
    """The environment of one test: a random domain, discovery limited to this host."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(random_domain_id())
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_LOCALHOST_ONLY", None)
    env["PYTHONUNBUFFERED"] = "1"
    return env


def _kill_group(proc: subprocess.Popen[Any]) -> None:
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            break
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            continue
    # also reap any child the process left in its group
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


def start(cmd: list[str], env: dict[str, str]) -> subprocess.Popen[str]:
    """Start a process in its own session (so the whole group can be stopped)."""
    return subprocess.Popen(cmd, env=env, cwd=ROOT, start_new_session=True, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)


def stop(proc: subprocess.Popen[str]) -> str:
    """Stop a process started by :func:`start` and its group; return its output."""
    _kill_group(proc)
    out = proc.stdout.read() if proc.stdout else ""
    return out


def launch(launch_file: str, args: dict[str, Any], env: dict[str, str], *,
           single_process: bool = False, timeout_s: float = 90.0) -> tuple[dict[str, Any], str]:
    """Run ``mreseat launch`` to completion; return its JSON summary and output.

    The run is bounded: after ``timeout_s`` the process group is killed and the test fails.
    """
    cmd = [sys.executable, "-m", "mreseat", "launch", str(LAUNCH_DIR / launch_file),
           *(f"{k}:={v}" for k, v in args.items()), "--json", "--timeout-s", str(timeout_s - 10)]
    if single_process:
        cmd.append("--single-process")
    proc = subprocess.Popen(cmd, env=env, cwd=ROOT, start_new_session=True, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        _kill_group(proc)
        out, err = proc.communicate()
        msg = f"launch {launch_file} timed out after {timeout_s} s\n{err[-4000:]}"
        raise AssertionError(msg) from None
    finally:
        _kill_group(proc)
    lines = [line for line in out.splitlines() if line.startswith("{")]
    if not lines:
        msg = f"launch {launch_file} printed no JSON (rc {proc.returncode})\n{err[-4000:]}"
        raise AssertionError(msg)
    return json.loads(lines[-1]), err


def late_beyond_period_s(times_s: Any, period_s: float) -> float:
    """The sum of the gaps between successive ``times_s`` beyond ``period_s`` [s]: how much
    later a process that acts every period acted than it would have on time (the scheduling
    of a loaded machine), the allowance a wall-clock bound counted in periods needs."""
    import itertools

    return sum(max(0.0, b - a - period_s) for a, b in itertools.pairwise(times_s))


def wait_for(predicate: Any, timeout_s: float) -> bool:
    """Poll ``predicate`` every 50 ms for up to ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def silence_in(message: str, node: str = "coil_driver",
               rate_hz: float = 1000.0) -> tuple[float, int, float]:
    """The plant's description of ``node``'s silence, ``"coil_driver silent: no message on
    /coil/current for 1170.0 ms (50 ticks; last message ..."`` (``SilenceWatch.describe``;
    a status joins several with ``"; "``) as ``(silent_s, ticks, tick_lateness_s)``: how long
    the run of missed ticks lasted, how many ticks, and how much longer than ``ticks`` periods
    they took (0 when the plant's own ticks were on time; its stall under CPU load otherwise).

    The silence rule counts ticks, not wall time (``mreseat/plant_loop/silence.py``: "with late
    ticks it takes longer, never less"), so a wall-clock bound on the detection holds on top of
    the lateness the plant itself measured."""
    found = re.search(rf"{re.escape(node)} silent: [^;]*? for ([0-9.]+) ms \((\d+) ticks;",
                      message)
    assert found, f"no silence of {node} described in {message!r}"
    silent_s, ticks = float(found.group(1)) / 1e3, int(found.group(2))
    return silent_s, ticks, max(0.0, silent_s - ticks / rate_hz)


def state_stream_ends_with_the_marker(bag: Path) -> bool:
    """True when the bag's ``/suspension/state`` has exactly one end-of-run marker (no
    point) and it is the stream's last message (the plant's end of run)."""
    from mreseat.bags import iter_messages

    empty = [len(msg.points) == 0 and msg.header.frame_id == "end_of_run"
             for _, _, msg in iter_messages(bag, "/suspension/state")]
    return bool(empty) and empty[-1] and sum(empty) == 1


class LineProcess:
    """A process (:func:`start`: its own session) whose output is read line by line as it
    comes, by a thread, so a test can wait for a log line while the process runs."""

    def __init__(self, name: str, cmd: list[str], env: dict[str, str]) -> None:
        self.name = name
        self.proc = start(cmd, env)
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.append(line)

    def saw(self, text: str) -> bool:
        return any(text in line for line in self.lines)

    def signal(self, sig: int) -> None:
        os.killpg(self.proc.pid, sig)

    def stop(self) -> str:
        """Stop the process group (a SIGSTOPped one is continued first); its output."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.proc.pid, signal.SIGCONT)
        stop(self.proc)
        self._reader.join(timeout=5)
        return "".join(self.lines)
