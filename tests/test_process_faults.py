"""Process faults injected for real: the launcher killed or hung up, a node killed, the stop order.

Every process runs separately and is found again by a marker in its environment
(``MRESEAT_FAULT_MARKER``, inherited from the launcher by every node), so a test can tell
whether any of them outlived what it should; every marked process left is SIGKILLed by pid
at the end. The references are independent of the launcher: the processes' own
``/proc/<pid>`` entries (a zombie counts as exited) and the messages a separate monitor
process receives on ``coil/current_cmd``, stamped with CLOCK_MONOTONIC (shared by every
process of the machine) as is the moment the test sends its signal.

The first tests need no ROS: the parent-death signal, the launcher's stop stages and the
whole launcher with ``executable`` entities; the ROS ones run the scenario graph.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from _ros_harness import LAUNCH_DIR, ROOT, ros_env, start, stop, wait_for

from mreseat.launcher.run import _popen, _stop_processes
from mreseat.runtime.parent_watch import PARENT_PID_ENV, child_preexec
from mreseat_core.strict_json import strict_json

MARKER_ENV = "MRESEAT_FAULT_MARKER"
ROLES = ("plant", "controller", "coil_driver", "excitation", "recorder")
ros = pytest.mark.skipif(importlib.util.find_spec("rclpy") is None, reason="needs rclpy")


# ----------------------------------------------------------------------------- helpers


def _state(pid: int) -> str:
    """The process state letter from /proc ("" = gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


def _alive(pid: int) -> bool:
    return _state(pid) not in ("", "Z")


def _marked(marker: str) -> dict[int, str]:
    """Live processes whose environment holds the marker: pid -> command line."""
    needle = f"{MARKER_ENV}={marker}".encode()
    found: dict[int, str] = {}
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            if needle not in Path(f"/proc/{entry.name}/environ").read_bytes().split(b"\0"):
                continue
            cmd = Path(f"/proc/{entry.name}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if _alive(int(entry.name)):
            found[int(entry.name)] = " ".join(c.decode(errors="replace") for c in cmd if c)
    return found


@contextlib.contextmanager
def _reaping(marker: str) -> Iterator[None]:
    """At the end, SIGKILL (by pid) every marked process still alive."""
    try:
        yield
    finally:
        for pid in _marked(marker):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)


def _role(cmdline: str) -> str:
    return next((r for r in ROLES if f"mreseat.nodes.{r}_node" in cmdline), cmdline)


def _strict_loads(text: str) -> Any:
    """json.loads that refuses NaN / Infinity (RFC 8259)."""
    def refuse(name: str) -> Any:
        msg = f"non-standard JSON constant {name}"
        raise ValueError(msg)

    return json.loads(text, parse_constant=refuse)


def _gone_within(pids: Any, timeout_s: float) -> float | None:
    """Seconds until none of ``pids`` is alive (5 ms polls), None if some outlived it."""
    start = time.monotonic()
    while time.monotonic() - start <= timeout_s:
        if not any(_alive(p) for p in pids):
            return time.monotonic() - start
        time.sleep(0.005)
    return None


def _exit_times(pids: dict[int, str], stop_event: threading.Event) -> dict[str, int]:
    """Poll every 2 ms: the CLOCK_MONOTONIC ns at which each pid was first seen exited."""
    times: dict[str, int] = {}
    while len(times) < len(pids) and not stop_event.is_set():
        for pid, name in pids.items():
            if name not in times and not _alive(pid):
                times[name] = time.monotonic_ns()
        time.sleep(0.002)
    return times


class _ExitWatcher:
    """A thread recording when each of ``pids`` exits."""

    def __init__(self, pids: dict[int, str]) -> None:
        self.stop = threading.Event()
        self.times: dict[str, int] = {}
        self.thread = threading.Thread(target=self._run, args=(pids,), daemon=True)
        self.thread.start()

    def _run(self, pids: dict[int, str]) -> None:
        self.times = _exit_times(pids, self.stop)

    def join(self, timeout_s: float) -> dict[str, int]:
        self.thread.join(timeout_s)
        self.stop.set()
        self.thread.join(1.0)
        return self.times


# ------------------------------------------------------------ parent death (no ROS)

_SLEEPER = "import time; time.sleep(60)"


def test_parent_death_signal_stops_the_child_of_a_killed_parent(tmp_path: Path) -> None:
    """A middle process starts two sleepers, one with :func:`child_preexec`, one without,
    and is SIGKILLed: the armed one is gone within 1 s, the other (the control) is not."""
    marker = uuid.uuid4().hex
    middle_code = (
        "import os, subprocess, sys, time\n"
        "from mreseat.runtime.parent_watch import child_preexec\n"
        f"armed = subprocess.Popen([sys.executable, '-c', {_SLEEPER!r}],"
        " preexec_fn=child_preexec())\n"
        f"plain = subprocess.Popen([sys.executable, '-c', {_SLEEPER!r}])\n"
        "print(armed.pid, plain.pid, flush=True)\n"
        "time.sleep(60)\n"
    )
    env = {**os.environ, MARKER_ENV: marker}
    with _reaping(marker):
        middle = subprocess.Popen([sys.executable, "-c", middle_code], env=env, cwd=ROOT,
                                  stdout=subprocess.PIPE, text=True)
        assert middle.stdout is not None
        armed, plain = (int(v) for v in middle.stdout.readline().split())
        assert _alive(armed)
        assert _alive(plain)
        middle.kill()
        gone_s = _gone_within([armed], 1.0)
        middle.wait(5)
        assert gone_s is not None, "the armed child outlived its parent by 1 s"
        time.sleep(max(0.0, 1.0 - gone_s))
        assert _alive(plain)  # control: without the signal the orphan lives on
    assert wait_for(lambda: not _alive(plain), 2.0)
    print(f"parent SIGKILL -> armed child gone: {gone_s * 1e3:.1f} ms")


def test_parent_watch_catches_a_parent_that_died_before_the_signal_was_armed() -> None:
    """The race: MRESEAT_PARENT_PID names a parent that is not (any more) the parent."""
    code = (
        "import os\n"
        "from mreseat.runtime.parent_watch import ParentWatch, PARENT_PID_ENV\n"
        "w = ParentWatch.start()\n"
        "print(w.died(), w.armed, PARENT_PID_ENV in os.environ)\n"
    )
    own = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, env={**os.environ, PARENT_PID_ENV: str(os.getpid())},
                         check=True)
    assert own.stdout.split() == ["False", "True", "False"]  # removed from the environment
    dead = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True, env={**os.environ, PARENT_PID_ENV: "1"}, check=True)
    assert dead.stdout.split()[0] == "True"


def test_child_preexec_refuses_to_start_under_a_dead_parent() -> None:
    """A child whose expected parent is not its parent exits 1 before its program runs."""
    proc = subprocess.run([sys.executable, "-c", "print('ran')"], capture_output=True,
                          text=True, preexec_fn=child_preexec(parent_pid=1))
    assert proc.returncode == 1
    assert proc.stdout == ""


# ------------------------------------------------------------- stop stages (no ROS)

_STOPPABLE = """
import os, signal, sys, time
log, ignore, delay = sys.argv[1], sys.argv[2].split(","), float(sys.argv[3])
def on(signum, frame):
    with open(log, "a") as f:
        f.write(f"{signal.Signals(signum).name} {time.monotonic_ns()}\\n")
    if signal.Signals(signum).name not in ignore:
        time.sleep(delay)
        with open(log, "a") as f:
            f.write(f"EXIT {time.monotonic_ns()}\\n")
        os._exit(0)
for s in (signal.SIGINT, signal.SIGTERM):
    signal.signal(s, on)
open(log + ".ready", "w").close()
while True:
    time.sleep(1)
"""


def _log(path: Path) -> list[tuple[str, int]]:
    return [(w, int(t)) for w, t in (line.split() for line in path.read_text().splitlines())]


def test_stop_stages_run_in_order_and_escalate(tmp_path: Path) -> None:
    """Stage 0 (two processes) is stopped and waited for before stage 1 gets its SIGINT, and
    stage 1 before stage 2; a process ignoring SIGINT gets SIGTERM after its stage's first
    grace, one ignoring both gets SIGKILL one grace later."""
    script = tmp_path / "stoppable.py"
    script.write_text(_STOPPABLE)
    specs = {"a0": ("", 0.15), "a1": ("", 0.05), "b": ("SIGINT", 0.0),
             "c": ("SIGINT,SIGTERM", 0.0)}
    procs = {k: _popen([sys.executable, str(script), str(tmp_path / k), ign, str(d)], "screen")
             for k, (ign, d) in specs.items()}
    try:
        assert wait_for(lambda: all((tmp_path / f"{k}.ready").exists() for k in procs), 20)
        start_ns = time.monotonic_ns()
        exited = _stop_processes(procs, 0.4, [["a0", "a1"], ["b"], ["c"]], (0.3,))
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    logs = {k: _log(tmp_path / k) for k in procs}
    # stage 0: both SIGINTed at once, both exit on it
    assert [w for w, _ in logs["a0"]] == ["SIGINT", "EXIT"]
    assert [w for w, _ in logs["a1"]] == ["SIGINT", "EXIT"]
    assert abs(logs["a0"][0][1] - logs["a1"][0][1]) < 20e6
    stage0_done = max(logs["a0"][1][1], logs["a1"][1][1])
    # stage 1 starts after stage 0 exited, escalates to SIGTERM after grace_s (0.4 s)
    assert [w for w, _ in logs["b"]] == ["SIGINT", "SIGTERM", "EXIT"]
    assert logs["b"][0][1] > stage0_done
    assert (logs["b"][1][1] - logs["b"][0][1]) / 1e9 == pytest.approx(0.4, abs=0.1)
    # stage 2 last; SIGKILL one grace after SIGTERM
    assert [w for w, _ in logs["c"]] == ["SIGINT", "SIGTERM"]
    assert logs["c"][0][1] > logs["b"][2][1]
    assert procs["c"].returncode == -signal.SIGKILL
    assert exited["c"] - (logs["c"][1][1] - start_ns) / 1e9 == pytest.approx(0.4, abs=0.1)
    assert list(exited) == ["a1", "a0", "b", "c"]  # the order seen by the launcher


def test_a_held_stage_lets_the_next_start_but_not_the_last(tmp_path: Path) -> None:
    """hold_s[0]: stage 1 gets SIGINT while a slow stage-0 process is still exiting; stage 2
    (the recorder's) only once stage 0 has exited too."""
    script = tmp_path / "stoppable.py"
    script.write_text(_STOPPABLE)
    specs = {"slow": 0.8, "middle": 0.0, "last": 0.0}
    procs = {k: _popen([sys.executable, str(script), str(tmp_path / k), "", str(d)], "screen")
             for k, d in specs.items()}
    try:
        assert wait_for(lambda: all((tmp_path / f"{k}.ready").exists() for k in procs), 20)
        _stop_processes(procs, 3.0, [["slow"], ["middle"], ["last"]], (), (0.2,))
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    logs = {k: dict(_log(tmp_path / k)) for k in procs}
    held = (logs["middle"]["SIGINT"] - logs["slow"]["SIGINT"]) / 1e9
    assert held == pytest.approx(0.2, abs=0.1)
    assert logs["middle"]["SIGINT"] < logs["slow"]["EXIT"]
    assert logs["last"]["SIGINT"] > logs["slow"]["EXIT"]


def test_the_first_stage_uses_its_own_grace(tmp_path: Path) -> None:
    """The actuation stage's first wait (ACTUATION_GRACE_S in a launch) is its own."""
    script = tmp_path / "stoppable.py"
    script.write_text(_STOPPABLE)
    procs = {"a": _popen([sys.executable, str(script), str(tmp_path / "a"), "SIGINT", "0"],
                         "screen")}
    try:
        assert wait_for(lambda: (tmp_path / "a.ready").exists(), 20)
        _stop_processes(procs, 2.0, [["a"]], (0.2,))
    finally:
        if procs["a"].poll() is None:
            procs["a"].kill()
            procs["a"].wait()
    (sigint, t_int), (sigterm, t_term), _ = _log(tmp_path / "a")
    assert (sigint, sigterm) == ("SIGINT", "SIGTERM")
    assert (t_term - t_int) / 1e9 == pytest.approx(0.2, abs=0.1)


# ------------------------------------------------ the launcher with executables (no ROS)


def _executables_launch(tmp_path: Path) -> Path:
    path = tmp_path / "sleepers.launch.yaml"
    code = "import pathlib, sys, time; pathlib.Path(sys.argv[1]).touch(); time.sleep(120)"
    path.write_text(yaml.safe_dump({"launch": [
        {"executable": {"cmd": f"{sys.executable} -c '{code}' {tmp_path / f'ready{i}'}",
                        "name": f"sleeper{i}"}} for i in range(2)]}))
    return path


def _start_launcher(cmd: list[str], env: dict[str, str], tmp_path: Path,
                    marker: str) -> subprocess.Popen[str]:
    """``mreseat launch`` in its own session, output to files (never a full pipe)."""
    with (tmp_path / "launch.out").open("w") as out, (tmp_path / "launch.err").open("w") as err:
        return subprocess.Popen([sys.executable, "-m", "mreseat", "launch", *cmd],
                                env={**env, MARKER_ENV: marker}, cwd=ROOT,
                                start_new_session=True, stdout=out, stderr=err, text=True)


def _children(marker: str, launcher: subprocess.Popen[str]) -> dict[int, str]:
    return {p: c for p, c in _marked(marker).items() if p != launcher.pid}


@pytest.mark.parametrize("how", ["SIGKILL", "SIGHUP"])
def test_the_launcher_s_executables_stop_with_it(tmp_path: Path, how: str) -> None:
    """SIGKILL of the launcher: its executables get SIGTERM (parent death), gone within 1 s.
    SIGHUP: a clean stop; one strict JSON document on stdout naming the signal."""
    marker = uuid.uuid4().hex
    with _reaping(marker):
        launcher = _start_launcher([str(_executables_launch(tmp_path)), "--json"],
                                   dict(os.environ), tmp_path, marker)
        assert wait_for(lambda: all((tmp_path / f"ready{i}").exists() for i in range(2)), 30)
        children = _children(marker, launcher)
        sent = time.monotonic()
        os.kill(launcher.pid, getattr(signal, how))
        if how == "SIGKILL":
            assert _gone_within(children, 1.0) is not None, children
            launcher.wait(5)
        else:
            assert launcher.wait(15) == 0, (tmp_path / "launch.err").read_text()
            assert not any(_alive(p) for p in children)
            summary = _strict_loads((tmp_path / "launch.out").read_text())
            assert summary["stop_reason"] == "signal SIGHUP"
            assert summary["failed"] == []
        print(f"launcher {how} -> executables gone: {(time.monotonic() - sent) * 1e3:.0f} ms")


def test_strict_json_turns_non_finite_numbers_into_null() -> None:
    doc = {"a": math.nan, "b": [1.0, math.inf, -math.inf], "c": {"d": (2, math.nan)},
           "e": "NaN", "f": True}
    text = strict_json(doc)
    assert _strict_loads(text) == {"a": None, "b": [1.0, None, None], "c": {"d": [2, None]},
                                   "e": "NaN", "f": True}
    assert "\n" not in text
    with pytest.raises(ValueError, match="NaN"):
        _strict_loads(json.dumps({"x": math.nan}))  # the strict parser does refuse


# ---------------------------------------------------------------- the ROS node graph

_MONITOR = """
import signal, sys, time
import rclpy
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import COIL_CURRENT, COIL_CURRENT_CMD
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
stop = []
for signum in (signal.SIGINT, signal.SIGTERM):
    signal.signal(signum, lambda *_: stop.append(True))
node = rclpy.create_node("fault_monitor")
out = open(sys.argv[1], "w")
clock = time.monotonic_ns
node.create_subscription(Float64, COIL_CURRENT_CMD.name,
                         lambda m: out.write(f"{clock()} {m.data!r}\\n"),
                         qos_profile(COIL_CURRENT_CMD))
node.create_subscription(Float64, COIL_CURRENT.name,
                         lambda m: out.write(f"{clock()} {m.data!r} current\\n"),
                         qos_profile(COIL_CURRENT))
executor = EventsExecutor()
executor.add_node(node)
last_flush = time.monotonic()
while not stop:
    executor.spin_once(timeout_sec=0.05)
    if time.monotonic() - last_flush > 0.05:
        out.flush()
        last_flush = time.monotonic()
out.close()
executor.shutdown()
rclpy.try_shutdown()
"""


def _commands(path: Path, kind: int = 2) -> list[tuple[int, float]]:
    """The monitor's ``(CLOCK_MONOTONIC ns, A)`` rows: commands (2 fields) or measured
    currents of the coil driver (``kind=3``: tagged ``current``)."""
    rows = []
    for line in path.read_text().splitlines():
        parts = line.split()
        if len(parts) == kind and (kind == 2 or parts[2] == "current"):
            rows.append((int(parts[0]), float(parts[1])))
    return rows


class _Graph:
    """The scenario graph under ``mreseat launch`` with a command monitor beside it."""

    def __init__(self, tmp_path: Path, args: dict[str, Any], launch_file: str = (
            "scenario.launch.yaml"), monitor: bool = True, single_process: bool = False) -> None:
        self.tmp = tmp_path
        self.marker = uuid.uuid4().hex
        self.env = ros_env()
        self.log = tmp_path / "commands.txt"
        self.monitor = None
        if monitor:
            self.log.write_text("")
            self.monitor = start([sys.executable, "-c", _MONITOR, str(self.log)], self.env)
        argv = [str(LAUNCH_DIR / launch_file), *(f"{k}:={v}" for k, v in args.items()),
                "--json", "--timeout-s", "150", *(["--single-process"] if single_process else [])]
        self.single_process = single_process
        self.launcher = _start_launcher(argv, self.env, tmp_path, self.marker)

    def wait_running(self, commands: int = 300) -> dict[int, str]:
        """Until the monitor has seen ``commands`` commands; the node pids by role."""
        def running() -> bool:
            assert self.launcher.poll() is None, self.stderr()
            return len(_commands(self.log)) >= commands

        assert wait_for(running, 90), self.stderr()
        nodes = {p: _role(c) for p, c in _children(self.marker, self.launcher).items()}
        assert sorted(nodes.values()) == ([] if self.single_process else sorted(ROLES)), nodes
        return nodes

    def stderr(self) -> str:
        return (self.tmp / "launch.err").read_text()[-4000:]

    def summary(self) -> Any:
        return _strict_loads((self.tmp / "launch.out").read_text())

    def close(self) -> None:
        if self.launcher.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.launcher.pid, signal.SIGKILL)
            self.launcher.wait(10)
        if self.monitor is not None:
            stop(self.monitor)
        for pid in _marked(self.marker):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)


@contextlib.contextmanager
def _graph(tmp_path: Path, args: dict[str, Any], **kwargs: Any) -> Iterator[_Graph]:
    graph = _Graph(tmp_path, args, **kwargs)
    try:
        yield graph
    finally:
        graph.close()


ORPHAN_GONE_BOUND_S = 3.0
"""Every node process of a SIGKILLed launcher is gone within this [s] (test bound; the 1 s
target holds on idle cores, see the test's docstring)."""


def _run_args(tmp_path: Path, time_mode: str, bag_name: str) -> dict[str, Any]:
    return {"controller": "skyhook", "duration_s": 600, "time_mode": time_mode,
            "bag_dir": tmp_path, "bag_name": bag_name}


@ros
@pytest.mark.ros
@pytest.mark.slow
# the parent-death signal does not depend on the time mode: real time, where the
# controller keeps commanding until it is gone
@pytest.mark.parametrize("time_mode", ["realtime"])
def test_sigkill_of_the_launcher_leaves_no_node_running(tmp_path: Path, time_mode: str) -> None:
    """SIGKILL of ``mreseat launch`` mid-run: each node gets SIGTERM from the kernel, the
    controller and the coil driver are in their fail-safe (0 A) within 1 s, every node process
    is gone within ORPHAN_GONE_BOUND_S, and the bag is closed.

    The exits themselves (DDS teardown of six processes at once) need CPU: 0.3-0.5 s on idle
    cores (the 1 s target, docs/safety.md), over 1 s twice beside the other test worker; the
    0 A does not wait for them."""
    with _graph(tmp_path, _run_args(tmp_path, time_mode, "orphaned"), monitor=True) as graph:
        nodes = graph.wait_running()
        watcher = _ExitWatcher(nodes)
        killed_ns, killed_wall_s = time.monotonic_ns(), time.time()
        os.kill(graph.launcher.pid, signal.SIGKILL)
        gone_s = _gone_within(nodes, ORPHAN_GONE_BOUND_S)
        left = {nodes[p] for p in nodes if _alive(p)}
        exits = watcher.join(2.0)
        graph.launcher.wait(5)
        log = graph.stderr()
        assert gone_s is not None, (
            f"alive {ORPHAN_GONE_BOUND_S} s after the launcher's SIGKILL: {left}\n{log}")
        print(f"{time_mode}: launcher SIGKILL -> every node gone in {gone_s * 1e3:.0f} ms: "
              + ", ".join(f"{k} {(t - killed_ns) / 1e6:.0f}" for k, t in exits.items()))
        for role in ("controller", "coil_driver"):
            stamps = [float(line.split("] [", 2)[1]) for line in log.splitlines()
                      if f"] [{role}]: fail-safe (the parent process" in line]
            assert stamps, f"{role} logged no fail-safe after the launcher's death\n{log}"
            print(f"{role}: fail-safe {1e3 * (stamps[0] - killed_wall_s):.0f} ms after the kill")
            assert stamps[0] - killed_wall_s < 1.0, (role, stamps[0] - killed_wall_s)
    # the recorder closed the bag on its way out: metadata.yaml written
    assert (tmp_path / "orphaned" / "metadata.yaml").is_file()


def _check_stop(graph: _Graph, nodes: dict[int, str], signame: str, sent_ns: int,
                exits: dict[str, int]) -> dict[str, float]:
    """The clean stop's invariants; returns the measured times [ms] from the signal."""
    assert graph.launcher.returncode == 0, graph.stderr()
    assert set(exits) == set(ROLES), exits
    summary = graph.summary()  # exactly one strict JSON document on stdout
    assert summary["stop_reason"] == f"signal {signame}"
    assert summary["failed"] == []
    assert set(summary["exit_codes"].values()) <= {0, -2}
    # the actuation path stopped before the recorder, the recorder last (the processes' own
    # exit times); the plant and the excitation get their SIGINT right after the actuation's
    # (ACTUATION_HOLD_S), so their exits may come first, but never before the coil's 0 A
    actuation = max(exits["controller"], exits["coil_driver"])
    assert actuation < exits["recorder"], exits
    assert max(exits["plant"], exits["excitation"]) < exits["recorder"], exits
    assert list(summary["stop_s"])[-1] == "recorder"
    # the commands: none but 0 A arrives later than 50 ms after the signal
    after = [(t, v) for t, v in _commands(graph.log) if t >= sent_ns]
    nonzero = [t for t, v in after if v != 0.0]
    live_currents = [t for t, v in _commands(graph.log, 3) if t >= sent_ns and v != 0.0]
    zero_by = max([*nonzero, *live_currents], default=sent_ns)
    assert zero_by < min(exits["plant"], exits["excitation"]), (zero_by, exits)
    times = {f"{k}_exit_ms": (t - sent_ns) / 1e6 for k, t in exits.items()}
    times["last_command_ms"] = (after[-1][0] - sent_ns) / 1e6 if after else 0.0
    times["last_nonzero_command_ms"] = (nonzero[-1] - sent_ns) / 1e6 if nonzero else 0.0
    times["ends_on_0A"] = float(bool(after) and after[-1][1] == 0.0)
    # the coil driver's measured current: the coil itself at 0 A
    currents = [(t, v) for t, v in _commands(graph.log, 3) if t >= sent_ns]
    live = [t for t, v in currents if v != 0.0]
    times["last_nonzero_current_ms"] = (live[-1] - sent_ns) / 1e6 if live else 0.0
    times["current_ends_on_0A"] = float(bool(currents) and currents[-1][1] == 0.0)
    return times


@ros
@pytest.mark.ros
@pytest.mark.slow
# Ctrl-C in real time: tests/test_lifecycle_nodes.py::test_launcher_ctrl_c_deactivates_...
# (its 0 A timed from the driver's own stamps, the deactivation before any signal)
@pytest.mark.parametrize(("signame", "time_mode"), [
    ("SIGTERM", "realtime"), ("SIGHUP", "realtime"), ("SIGINT", "lockstep"),
])
def test_a_stop_signal_stops_the_actuation_first_and_the_recorder_last(
        tmp_path: Path, signame: str, time_mode: str) -> None:
    """Ctrl-C (SIGINT), SIGTERM or SIGHUP to the launcher: rc 0, every node exits, the
    controller and the coil driver before the plant and the excitation, the recorder last;
    the bag is closed; in real time no command but 0 A arrives 50 ms after the signal."""
    with _graph(tmp_path, _run_args(tmp_path, time_mode, "stopped")) as graph:
        nodes = graph.wait_running()
        watcher = _ExitWatcher(nodes)
        sent_ns = time.monotonic_ns()
        os.kill(graph.launcher.pid, getattr(signal, signame))
        graph.launcher.wait(30)
        exits = watcher.join(5.0)
        if graph.monitor is not None:
            stop(graph.monitor)
            graph.monitor = None
        times = _check_stop(graph, nodes, signame, sent_ns, exits)
        print(f"{signame} {time_mode}: " + ", ".join(f"{k} {v:.1f}" for k, v in times.items()))
    assert (tmp_path / "stopped" / "metadata.yaml").is_file()
    if time_mode == "realtime":  # the target: 0 A within 50 ms of Ctrl-C
        assert times["last_nonzero_command_ms"] <= 50.0, times
        assert times["last_nonzero_current_ms"] <= 50.0, times


@ros
@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize(("victim", "time_mode"), [("controller", "realtime"),
                                                   ("coil_driver", "lockstep")])
def test_a_killed_node_stops_the_graph_with_a_status_naming_it(
        tmp_path: Path, victim: str, time_mode: str) -> None:
    """SIGKILL of one node: the launcher stops every other in bounded time and exits 1; its
    JSON summary names the node (``failed``, ``stop_reason``)."""
    with _graph(tmp_path, _run_args(tmp_path, time_mode, "failed")) as graph:
        nodes = graph.wait_running()
        pid = next(p for p, r in nodes.items() if r == victim)
        os.kill(pid, signal.SIGKILL)
        killed = time.monotonic()
        graph.launcher.wait(30)
        stop_s = time.monotonic() - killed
        assert graph.launcher.returncode == 1
        summary = graph.summary()
        assert summary["failed"] == [victim]
        assert summary["stop_reason"] == f"{victim} exited with -9 (SIGKILL)"
        assert summary["exit_codes"][victim] == -9
        assert not any(_alive(p) for p in nodes)
        # responsive nodes: the actuation's fail-safe (<= 0.5 s), the others' exit, the
        # recorder's 1 s of quiet and the bag's close; far below the escalation bounds
        assert stop_s < 8.0, (stop_s, summary["stop_s"])
        print(f"{victim} SIGKILL ({time_mode}) -> launcher exit {stop_s:.2f} s, "
              f"stop_s {summary['stop_s']}")
    assert (tmp_path / "failed" / "metadata.yaml").is_file()


@ros
@pytest.mark.ros
@pytest.mark.slow
def test_hil_real_time_with_a_real_driver_measures_the_command_latency(tmp_path: Path) -> None:
    """hil.launch.yaml in real time with the stand-in driver: the plant's command monitor
    follows the driver remap (command_latency_* are numbers, not NaN), prewarm_levels and
    scheduling are accepted, and the launcher's --json summary is one strict document."""
    env = ros_env()
    cmd_topic, cur_topic = "/standin_rt/setpoint_a", "/standin_rt/current_a"
    driver = start([sys.executable, str(ROOT / "tests" / "standin_coil_driver.py"),
                    "--command-topic", cmd_topic, "--current-topic", cur_topic], env)
    marker = uuid.uuid4().hex
    try:
        with _reaping(marker):
            launcher = _start_launcher([
                str(LAUNCH_DIR / "hil.launch.yaml"), f"driver_command_topic:={cmd_topic}",
                f"driver_current_topic:={cur_topic}", "controller:=skyhook", "duration_s:=2.0",
                "record:=false", "scheduling:=default", "prewarm_levels:=false",
                f"summary_path:={tmp_path / 's.json'}", "--json", "--timeout-s", "60",
            ], env, tmp_path, marker)
            assert launcher.wait(90) == 0, (tmp_path / "launch.err").read_text()[-4000:]
    finally:
        driver_out = stop(driver)
    result = _strict_loads((tmp_path / "launch.out").read_text())
    assert result["stop_reason"] == "plant finished", driver_out[-2000:]
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["steps"] == 2000
    for key in ("command_latency_p50_s", "command_latency_p99_s"):
        assert math.isfinite(summary[key]), summary
        assert 0.0 < summary[key] < 0.5


@ros
@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize(("signame", "time_mode"), [("SIGINT", "lockstep"),
                                                     ("SIGHUP", "realtime")])
def test_single_process_stops_on_a_signal_with_0_a_first(tmp_path: Path, signame: str,
                                                         time_mode: str) -> None:
    """--single-process: SIGINT or SIGHUP to the one process: every node's fail-safe in the
    same executor, then the recorder drains; rc 0, the bag is closed, no command but 0 A
    arrives 50 ms after the signal. In lock-step the executor never runs out of events (each
    callback publishes the next message): the signal used to be acted on only at the run's
    end (600 s here); ``spin_nodes`` now wakes on it."""
    with _graph(tmp_path, _run_args(tmp_path, time_mode, "single"),
                single_process=True) as graph:
        graph.wait_running()
        sent_ns = time.monotonic_ns()
        os.kill(graph.launcher.pid, getattr(signal, signame))
        assert graph.launcher.wait(30) == 0, graph.stderr()
        exited_ms = (time.monotonic_ns() - sent_ns) / 1e6
        if graph.monitor is not None:
            stop(graph.monitor)
            graph.monitor = None
        summary = graph.summary()
        assert summary["stop_reason"] == f"signal {signame}"
        after = [(t, v) for t, v in _commands(graph.log) if t >= sent_ns]
        nonzero = [t for t, v in after if v != 0.0]
        last_ms = (nonzero[-1] - sent_ns) / 1e6 if nonzero else 0.0
        print(f"single-process {signame}: last non-zero command {last_ms:.1f} ms, "
              f"process exit {exited_ms:.0f} ms")
    assert (tmp_path / "single" / "metadata.yaml").is_file()
    assert last_ms <= 50.0
