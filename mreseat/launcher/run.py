"""Run a parsed launch description: one process per node, or every node in one process.

Multi-process mode starts ``python -m <node module> --ros-args ...`` per node (the same
arguments ``ros2 run`` would pass) in its own session, so a closed terminal's SIGHUP reaches
only the launcher. When a node marked ``on_exit: shutdown`` exits, every other process is
stopped (``ros2 launch`` semantics); unlike ``ros2 launch``, so does any process exiting with
a non-zero code (a failed node). Each node process writes the implementation paths its node
took into a directory the launcher names (:mod:`mreseat.runtime.path_report`);
:attr:`LaunchResult.paths` merges them.

**Managed nodes** (the ``mreseat`` plant, coil driver and controller are lifecycle nodes,
:mod:`mreseat.runtime.managed_node`): the launcher starts them with ``autostart:=false`` and,
once every process is started, is their lifecycle manager
(:mod:`mreseat.launcher.lifecycle_plan`, the rclpy client
:mod:`mreseat.launcher.lifecycle_client`): each is configured as soon as its
``change_state`` service appears, then the driver, the controller and the plant are
activated in that order; a refused or unanswered transition stops the graph (status 1,
the node in ``failed``). ``MRESEAT_LAUNCH_NO_LIFECYCLE=1`` manages nothing (the nodes
autostart, a stop is signals alone).

Stopping (Ctrl-C, SIGTERM, SIGHUP, a finished or failed node, the timeout), in stages, each
waited for before the next (:data:`STOP_STAGES`):

0. the active controller and the active coil driver are *deactivated* through their
   lifecycle services (the requests at once, the controller's first: it commands 0 A and
   answers no more, the driver ramps to 0 A), the answers awaited at most
   :data:`~mreseat.launcher.lifecycle_plan.DEACTIVATE_TIMEOUT_S` (0.1 s): a node that
   refuses or does not answer in time gets its SIGINT at once (its own fail-safe) and is
   named in :attr:`LaunchResult.lifecycle_note`;
1. the actuation path: the controller, then the coil driver get SIGINT within 1 ms of each
   other; each commands or ramps to 0 A (its fail-safe, at most
   :data:`~mreseat.runtime.spin.FAIL_SAFE_MAX_S` = 0.5 s) and exits. SIGTERM after
   :data:`ACTUATION_GRACE_S` (2 s), SIGKILL ``sigterm_timeout_s`` (5 s) later;
2. the plant, the excitation and every ``executable`` entity, once the actuation exited or
   :data:`ACTUATION_HOLD_S` (0 s: the next 5 ms poll) after its SIGINT, whichever is
   first: SIGINT, ``sigterm_timeout_s``, SIGTERM, ``sigterm_timeout_s``, SIGKILL;
3. the recorder, once every other process exited (or was killed), so it records the
   fail-safe: SIGINT; it drains until the graph has been quiet for 0.3 s (at most 4 s) and
   closes the bag; then as stage 2.

A signal wakes the launcher at once (``signal.set_wakeup_fd``; otherwise it polls its
processes every 20 ms), and a node sees its SIGINT within
:data:`~mreseat.runtime.spin.STOP_POLL_S` (10 ms). Every child gets SIGTERM when the launcher
dies, however it dies (``PR_SET_PDEATHSIG``, :mod:`mreseat.runtime.parent_watch`), and
checks that its parent is the launcher (``MRESEAT_PARENT_PID``).

The child processes are started, measured and stopped by :mod:`mreseat.launcher.processes`.
**Progress**: the (first) plant node gets a ``progress_path`` in the launcher's temporary
directory and rewrites its progress there four times a second; a thread of the launcher
reads it and shows the steps and the time left on stderr (a terminal only, never under
``--json``; :mod:`mreseat.launcher.progress`); the last document read is
:attr:`LaunchResult.progress`.

Single-process mode builds every node in one rclpy context and spins them on one
``EventsExecutor`` (intra-process DDS, faster than the hops between processes); a stop calls
every node's fail-safe at once in that process, then drains the recorder
(:func:`~mreseat.runtime.spin.spin_nodes`). ``executable`` entities and the live view's
bridge (:data:`OWN_PROCESS_EXECUTABLES`: its callbacks off the loop's executor) still run as
their own processes, started before the nodes and stopped after them.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import os
import resource
import select
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from mreseat.launcher.description import (
    PACKAGE_NAME,
    ExecutableAction,
    LaunchDescription,
    NodeAction,
)
from mreseat.launcher.lifecycle_plan import AUTOSTART_OFF, MANAGED_EXECUTABLES, ManagedNode
from mreseat.launcher.processes import cpu_s as _cpu_s
from mreseat.launcher.processes import exit_text as _exit_text
from mreseat.launcher.processes import interrupt as _interrupt
from mreseat.launcher.processes import popen as _popen
from mreseat.launcher.processes import stop_processes as _stop_processes
from mreseat.launcher.progress import ProgressBar, ProgressMonitor, with_progress_file
from mreseat.plant_loop.progress import RunProgress
from mreseat.runtime.path_report import (
    PATH_REPORT_DIR_ENV,
    merge_paths,
    read_path_reports,
)
from mreseat.runtime.timer_slack import reduce_timer_slack
from mreseat_core.errors import ConfigError

__all__ = ["ACTUATION_GRACE_S", "ACTUATION_HOLD_S", "EXECUTABLES", "OWN_PROCESS_EXECUTABLES",
           "STOP_STAGES", "LaunchResult", "run_launch"]

EXECUTABLES: dict[str, str] = {
    "plant": "mreseat.nodes.plant_node",
    "coil_driver": "mreseat.nodes.coil_driver_node",
    "excitation": "mreseat.nodes.excitation_node",
    "recorder": "mreseat.nodes.recorder_node",
    "controller": "mreseat.nodes.controller_node",
    "foxglove_bridge": "mreseat.nodes.foxglove_bridge_node",
}
"""``exec`` names of package ``mreseat`` and their modules (the setup.py entry points)."""

OWN_PROCESS_EXECUTABLES = ("foxglove_bridge",)  # own process with --single-process too

STOP_STAGES: tuple[tuple[str, ...], ...] = (("controller", "coil_driver"), (), ("recorder",))
"""The stop order by ``exec`` name: the actuation path (in this order), then every other
process (the plant, the excitation, ``executable`` entities: the empty stage), the recorder
last."""

ACTUATION_GRACE_S = 2.0
"""How long [s] the launcher waits for the controller and the coil driver to reach 0 A and
exit after its SIGINT (their fail-safe takes at most 0.5 s) before SIGTERM."""

ACTUATION_HOLD_S = 0.0
"""The plant and the excitation get their SIGINT when the actuation path has exited, or this
long [s] after its SIGINT, whichever is first (the actuation is still waited for and
escalated; the recorder still waits for every other process). 0: at the launcher's next
poll (5 ms) after the actuation's SIGINT, so the plant stops stepping (not a fault, with its
end-of-run marker) long before its real-time silence rule (50 control periods without a
command: ERROR) could report the controller it is stopping; it waited 0.25 s before, and a
healthy Ctrl-C was reported as a silent controller."""

_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
"""Each stops the launch cleanly; SIGHUP: the terminal or ssh session closed."""

_POLL_S = 0.02
"""The launcher checks its processes this often [s] while the graph runs."""

_LIFECYCLE_POLL_S = 0.005
"""... and this often [s] while it brings its managed nodes up (their services, answers)."""


@dataclass(frozen=True, slots=True)
class LaunchResult:
    """Exit codes by node/process name and the overall code (0 = every process exited 0)."""

    returncode: int
    exit_codes: Mapping[str, int]
    timed_out: bool
    cpu_s: Mapping[str, float] = field(default_factory=dict)
    """CPU time (user + system) [s] per process (last sample before it exited); in
    single-process mode one entry ``"all_nodes"``."""
    cpu_samples: tuple[tuple[float, Mapping[str, float]], ...] = ()
    """``(wall s since start, {process: CPU s})`` every 0.25 s (multi-process mode), for
    steady-state CPU shares without the start-up."""
    paths: Mapping[str, str] = field(default_factory=dict)
    """Implementation per fast-path kind over the nodes, e.g. ``{"wire": "struct",
    "recorder": "mcap-append"}`` (:meth:`mreseat.runtime.graph_node.GraphNode.record_path`;
    nodes that differ give ``"a,b"``)."""
    stop_reason: str = ""
    """Why the graph was stopped: ``"plant finished"``, ``"signal SIGINT"``, ``"timeout
    (60 s)"``, ``"controller exited with -9 (SIGKILL)"``, ..."""
    failed: tuple[str, ...] = ()
    """The processes whose failure stopped the graph (exited non-zero before the stop)."""
    stop_s: Mapping[str, float] = field(default_factory=dict)
    """Seconds from the start of the stop to each process's exit as the launcher saw it
    (multi-process mode; polled every 5 ms), in stop order; processes that exited before
    the stop are not listed."""
    deactivated_s: Mapping[str, float] = field(default_factory=dict)
    """Seconds from the start of the stop to each managed node's answer to its
    ``deactivate`` (multi-process mode), in stop order: the controller, then the driver."""
    lifecycle_note: str = ""
    """The nodes whose deactivate was refused or not answered in time, signalled at once
    ('' if none)."""
    progress: RunProgress | None = None
    """The plant's last progress document (:mod:`mreseat.launcher.progress`): how far the
    run got; None without a plant (or when it wrote none)."""


def _module(action: NodeAction) -> str:
    if action.package != PACKAGE_NAME or action.executable not in EXECUTABLES:
        msg = (
            f"node {action.name!r}: executable {action.package}/{action.executable} is unknown; "
            f"expected package {PACKAGE_NAME!r} with exec in {sorted(EXECUTABLES)}"
        )
        raise ConfigError(msg)
    return EXECUTABLES[action.executable]


def _params_files(action: NodeAction, tmpdir: Path) -> list[Path]:
    files: list[Path] = []
    for i, block in enumerate(action.parameters):
        if isinstance(block, Path):
            files.append(block)
        else:
            path = tmpdir / f"{action.name}_{i}.yaml"
            path.write_text(yaml.safe_dump({"/**": {"ros__parameters": block}}))
            files.append(path)
    return files


class _Stop:
    """The launcher's stop request: the first stop signal's name, and its wake-up socket."""

    reason = ""
    wakeup: socket.socket | None = None


def _handler(signum: int, frame: Any) -> None:
    if not _Stop.reason:
        _Stop.reason = f"signal {signal.Signals(signum).name}"


def _pause(seconds: float) -> None:
    """Sleep ``seconds``, or less: a signal's byte on the wake-up socket ends it at once."""
    wakeup = _Stop.wakeup
    if wakeup is None:
        time.sleep(seconds)
        return
    readable, _, _ = select.select([wakeup], [], [], seconds)
    if readable:
        with contextlib.suppress(BlockingIOError):
            wakeup.recv(512)


def _say(text: str) -> None:
    """A line on stderr; a terminal that hung up (SIGHUP) must not stop the stop."""
    with contextlib.suppress(OSError, ValueError):
        print(text, file=sys.stderr, flush=True)


def _stage_of(action: NodeAction | ExecutableAction) -> int:
    """Index in :data:`STOP_STAGES` (an ``executable`` and an unlisted node: the middle)."""
    if isinstance(action, NodeAction):
        for index, names in enumerate(STOP_STAGES):
            if action.executable in names:
                return index
    return next(i for i, names in enumerate(STOP_STAGES) if not names)


def run_launch(
    description: LaunchDescription,
    *,
    single_process: bool = False,
    timeout_s: float | None = None,
    sigterm_timeout_s: float = 5.0,
    stdout_to_stderr: bool = False,
    progress: bool | None = None,
) -> LaunchResult:
    """Start everything in ``description``; return when it is finished or stopped.

    Parameters
    ----------
    description : LaunchDescription
        From :func:`~mreseat.launcher.description.parse_launch_file`.
    single_process : bool
        All nodes in this process on one executor (``executable`` entities stay processes).
    timeout_s : float, optional
        Stop everything after this many wall seconds (the result is then ``timed_out``).
    sigterm_timeout_s : float
        Grace period [s] after SIGINT before SIGTERM (the actuation stage: at most
        :data:`ACTUATION_GRACE_S`), and after SIGTERM before SIGKILL, per stop stage.
    stdout_to_stderr : bool
        The nodes' standard output goes to this process's standard error (``--json``: the
        launcher's standard output holds the summary alone).
    progress : bool or None
        The plant's progress bar with the time left on stderr
        (:mod:`mreseat.launcher.progress`): None = when stderr is a terminal, False = never
        (``--json``). The plant writes its progress file either way
        (:attr:`LaunchResult.progress`).
    """
    # Child nodes inherit both; see mreseat.runtime.spin.prefer_synchronous_publishing
    # and mreseat.runtime.timer_slack.
    os.environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")
    reduce_timer_slack()
    old = {signum: signal.signal(signum, _handler) for signum in _STOP_SIGNALS}
    _Stop.reason = ""
    receive, send = socket.socketpair()
    receive.setblocking(False)
    send.setblocking(False)
    old_wakeup = signal.set_wakeup_fd(send.fileno(), warn_on_full_buffer=False)
    _Stop.wakeup = receive
    try:
        with tempfile.TemporaryDirectory(prefix="mreseat_launch_") as tmp:
            description, progress_path = with_progress_file(description, Path(tmp))
            monitor = (ProgressMonitor(progress_path, ProgressBar(progress))
                       if progress_path is not None else None)
            try:
                if single_process:
                    with contextlib.ExitStack() as stack:
                        if stdout_to_stderr:
                            stack.enter_context(contextlib.redirect_stdout(sys.stderr))
                        result = _run_single(description, Path(tmp), timeout_s,
                                             sigterm_timeout_s, monitor)
                else:
                    result = _run_multi(description, Path(tmp), timeout_s, sigterm_timeout_s,
                                        stdout_to_stderr, monitor)
            finally:
                last = monitor.finish() if monitor is not None else None
            return dataclasses.replace(result, progress=last)
    finally:
        signal.set_wakeup_fd(old_wakeup)
        _Stop.wakeup = None
        receive.close()
        send.close()
        for signum, handler in old.items():
            signal.signal(signum, handler)


def _start_command(action: NodeAction | ExecutableAction, tmp: Path) -> list[str]:
    if isinstance(action, NodeAction):
        managed = list(AUTOSTART_OFF) if _managed(action) else []
        return [sys.executable, "-m", _module(action), *action.args,
                *action.ros_arguments(_params_files(action, tmp)), *managed]
    return list(action.cmd)


def _own_process(action: NodeAction | ExecutableAction) -> bool:
    return isinstance(action, NodeAction) and action.executable in OWN_PROCESS_EXECUTABLES


NO_LIFECYCLE_ENV = "MRESEAT_LAUNCH_NO_LIFECYCLE"
"""Set (non-empty) in the launcher's environment: manage no node (they autostart and are
stopped by signals alone; for comparison and as an escape hatch)."""


def _managed(action: NodeAction | ExecutableAction) -> bool:
    """A lifecycle node the launcher drives (:mod:`mreseat.launcher.lifecycle_plan`)."""
    return isinstance(action, NodeAction) and action.package == PACKAGE_NAME and (
        action.executable in MANAGED_EXECUTABLES) and not os.environ.get(NO_LIFECYCLE_ENV)


def _run_multi(
    description: LaunchDescription, tmp: Path, timeout_s: float | None, grace_s: float,
    stdout_to_stderr: bool, monitor: ProgressMonitor | None = None,
) -> LaunchResult:
    procs: dict[str, subprocess.Popen[bytes]] = {}
    shutdown_on: set[str] = set()
    stages: list[list[tuple[int, str]]] = [[] for _ in STOP_STAGES]
    start = time.monotonic()
    timed_out = False
    reason = ""
    cpu: dict[str, float] = {}
    samples: list[tuple[float, dict[str, float]]] = []
    next_sample = 0.0
    reports = tmp / "paths"
    node_env = {**os.environ, PATH_REPORT_DIR_ENV: str(reports)}
    stop_s: dict[str, float] = {}
    managed: list[ManagedNode] = []
    lifecycle: Any = None  # LifecycleDriver (rclpy, imported only for managed nodes)
    lifecycle_failed: list[str] = []
    try:
        for action in description.actions:
            key = action.name
            while key in procs:
                key += "_"
            procs[key] = _popen(_start_command(action, tmp), action.output, node_env,
                                stdout_to_stderr)
            if isinstance(action, NodeAction) and _managed(action):
                managed.append(ManagedNode(key, action.executable,
                                           ManagedNode.full_name(action.namespace, action.name)))
            if action.on_exit_shutdown:
                shutdown_on.add(key)
            stage = _stage_of(action)
            names = STOP_STAGES[stage]
            order = names.index(action.executable) if isinstance(action, NodeAction) and (
                action.executable in names) else 0
            stages[stage].append((order, key))
        if monitor is not None:  # after every fork, as the threads below
            monitor.start()
        if managed:  # after every fork: rclpy's threads start here
            from mreseat.launcher.lifecycle_client import LifecycleDriver

            lifecycle = LifecycleDriver(managed, _say)
        while not _Stop.reason:
            if lifecycle is not None and lifecycle.starting and (problem := lifecycle.poll()):
                reason = problem
                lifecycle_failed = [n.key for n in managed
                                    if n.fqn in problem and procs[n.key].poll() is None]
                _say(f"ERROR: {reason}; stopping the graph")
                break
            finished = [k for k in shutdown_on if procs[k].poll() is not None]
            if finished:
                reason = f"{finished[0]} exited with {_exit_text(procs[finished[0]].returncode)}"
                if procs[finished[0]].returncode == 0:
                    reason = f"{finished[0]} finished"
                break
            # A node that fails (exit code != 0) takes the graph down: nothing downstream of
            # it can run (a lock-step plant would only wait for its startup timeout).
            failed = [k for k, p in procs.items() if p.poll() not in (None, 0)]
            if failed:
                reason = ", ".join(f"{k} exited with {_exit_text(procs[k].returncode)}"
                                   for k in failed)
                _say(f"ERROR: {reason}; stopping the graph")
                break
            if all(p.poll() is not None for p in procs.values()):
                reason = "every process exited"
                break
            if timeout_s is not None and time.monotonic() - start > timeout_s:
                timed_out = True
                reason = f"timeout ({timeout_s:g} s)"
                break
            if time.monotonic() >= next_sample:
                for key, proc in procs.items():
                    used = _cpu_s(proc.pid)
                    if used is not None:
                        cpu[key] = used
                samples.append((time.monotonic() - start, dict(cpu)))
                next_sample = time.monotonic() + 0.25
            _pause(_LIFECYCLE_POLL_S if lifecycle is not None and lifecycle.starting else _POLL_S)
    finally:
        reason = reason or _Stop.reason or "error in the launcher"
        ordered = [[k for _, k in sorted(stage)] for stage in stages]
        stop_t0 = time.monotonic()
        try:
            if lifecycle is not None:  # the actuation path to 0 A first, then the signals
                lifecycle.deactivate_actuation(lambda k: procs[k].poll() is None, stop_t0,
                                               lambda k: _interrupt(procs[k]))
            stop_s = _stop_processes(procs, grace_s, ordered,
                                     (min(grace_s, ACTUATION_GRACE_S),), (ACTUATION_HOLD_S,))
        finally:
            if lifecycle is not None:
                lifecycle.close()
    codes = {k: int(p.returncode) if p.returncode is not None else -9 for k, p in procs.items()}
    # A process stopped by our SIGINT that exits -2 (no handler) counts as a clean stop.
    bad = {k: c for k, c in codes.items() if c not in (0, -signal.SIGINT)}
    # failed: exited non-zero on its own, not when the launcher stopped it; or refused a
    # lifecycle transition
    failed = [k for k in bad if k not in stop_s] + [
        k for k in lifecycle_failed if k not in bad]
    paths = merge_paths(read_path_reports(reports).values()) if reports.is_dir() else {}
    return LaunchResult(
        1 if (bad or timed_out or lifecycle_failed) else 0, codes, timed_out, cpu,
        tuple(samples), paths, reason, tuple(failed),
        dict(sorted(stop_s.items(), key=lambda item: item[1])),
        dict(lifecycle.deactivated_s) if lifecycle is not None else {},
        lifecycle.stop_note if lifecycle is not None else "",
    )


def _run_single(
    description: LaunchDescription, tmp: Path, timeout_s: float | None, grace_s: float,
    monitor: ProgressMonitor | None = None,
) -> LaunchResult:
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from mreseat.runtime.graph_node import GraphNode
    from mreseat.runtime.spin import spin_nodes

    procs: dict[str, subprocess.Popen[bytes]] = {}
    samples: list[tuple[float, dict[str, float]]] = []
    sampling = threading.Event()
    nodes: list[GraphNode] = []
    stop_nodes: list[GraphNode] = []
    stop_names: list[str] = []
    codes: dict[str, int] = {}
    paths: dict[str, str] = {}
    context_ok = False
    try:
        # The executables first, before rclpy starts any thread (their preexec_fn runs
        # between fork and exec); they are stopped after the nodes.
        for action in description.actions:
            if isinstance(action, ExecutableAction):
                procs[action.name] = _popen(action.cmd, action.output)
            elif _own_process(action):
                procs[action.name] = _popen(_start_command(action, tmp), action.output)
        if monitor is not None:  # after the forks above
            monitor.start()
        rclpy.init(args=["mreseat_launch"], signal_handler_options=SignalHandlerOptions.NO)
        context_ok = True
        for action in description.actions:
            if isinstance(action, ExecutableAction) or _own_process(action):
                continue
            module = importlib.import_module(_module(action))
            cli_args = action.ros_arguments(_params_files(action, tmp))
            node = module.create_node(cli_args=cli_args, use_global_arguments=False)
            nodes.append(node)
            if action.on_exit_shutdown:
                stop_nodes.append(node)
                stop_names.append(node.get_name())
        names = [node.get_name() for node in nodes]
        sampler = threading.Thread(target=_sample_self, args=(samples, sampling), daemon=True)
        sampler.start()
        # every node's fail-safe (0 A) at once when spinning stops, then the recorder drains
        spin_nodes(
            nodes,
            stop_nodes=stop_nodes,
            timeout_s=timeout_s,
            should_stop=lambda: _Stop.reason,
        )
        for name, node in zip(names, nodes, strict=True):
            codes[name] = 1 if getattr(node, "failed", "") else 0
        paths = merge_paths(node.paths for node in nodes)
    finally:
        sampling.set()
        stop_s = _stop_processes(procs, grace_s)
        codes.update({k: int(p.returncode or 0) for k, p in procs.items()})
        if context_ok:
            rclpy.try_shutdown()
    timed_out = bool(stop_nodes) and not all(n.done.done() for n in stop_nodes) and (
        not _Stop.reason
    )
    if _Stop.reason:
        reason = _Stop.reason
    elif timed_out:
        reason = f"timeout ({timeout_s:g} s)" if timeout_s is not None else "timeout"
    else:
        reason = ", ".join(f"{name} finished" for name in stop_names) or "finished"
    bad = any(c not in (0, -signal.SIGINT) for c in codes.values())
    usage = resource.getrusage(resource.RUSAGE_SELF)
    cpu = {"all_nodes": usage.ru_utime + usage.ru_stime}
    failed = tuple(k for k, c in codes.items() if c not in (0, -signal.SIGINT))
    return LaunchResult(1 if (bad or timed_out) else 0, codes, timed_out, cpu, tuple(samples),
                        paths, reason, failed, stop_s)


def _sample_self(samples: list[tuple[float, dict[str, float]]], stop: threading.Event) -> None:
    """Every 0.25 s: this process's CPU time (the nodes of a single-process launch)."""
    start = time.monotonic()
    while not stop.wait(0.25):
        usage = resource.getrusage(resource.RUSAGE_SELF)
        samples.append((time.monotonic() - start, {"all_nodes": usage.ru_utime + usage.ru_stime}))
