"""Run a parsed launch description: one process per node, or every node in one process.

Multi-process mode starts ``python -m <node module> --ros-args ...`` per node (the same
arguments ``ros2 run`` would pass) in its own session, forwards Ctrl-C/SIGTERM as SIGINT,
and escalates to SIGTERM then SIGKILL after ``sigterm_timeout_s``. When a node marked
``on_exit: shutdown`` exits, every other process is stopped (``ros2 launch`` semantics);
unlike ``ros2 launch``, so does any process exiting with a non-zero code (a failed node).
Each node process writes the implementation paths its node took into a directory the
launcher names (:mod:`mreseat.runtime.path_report`); :attr:`LaunchResult.paths` merges them.

Single-process mode builds every node in one rclpy context and spins them on one
``EventsExecutor`` (intra-process DDS, faster than the hops between processes); ``executable``
entities still run as their own processes.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Mapping, Sequence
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
from mreseat.runtime.path_report import (
    PATH_REPORT_DIR_ENV,
    merge_paths,
    read_path_reports,
)
from mreseat.runtime.timer_slack import reduce_timer_slack
from mreseat_core.errors import ConfigError

__all__ = ["EXECUTABLES", "LaunchResult", "run_launch"]

EXECUTABLES: dict[str, str] = {
    "plant": "mreseat.nodes.plant_node",
    "coil_driver": "mreseat.nodes.coil_driver_node",
    "excitation": "mreseat.nodes.excitation_node",
    "recorder": "mreseat.nodes.recorder_node",
    "controller": "mreseat.nodes.controller_node",
}
"""``exec`` names of package ``mreseat`` and their modules (the setup.py entry points)."""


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


_TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")


def _cpu_s(pid: int) -> float | None:
    """utime + stime [s] of a live process from /proc (None when it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) * _TICK_S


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
    requested = False


def _handler(signum: int, frame: Any) -> None:
    _Stop.requested = True


def _stop_processes(procs: dict[str, subprocess.Popen[bytes]], timeout_s: float,
                    first: Sequence[str] = ()) -> None:
    """SIGINT, then SIGTERM, then SIGKILL; the processes named in ``first`` are stopped (and
    waited for) before the others, so a recorder drains while every writer is still alive."""
    early = {k: p for k, p in procs.items() if k in first}
    if early and len(early) < len(procs):
        _stop_processes(early, timeout_s)
    for proc in procs.values():
        if proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGINT)
    for escalate in (signal.SIGTERM, signal.SIGKILL):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and any(p.poll() is None for p in procs.values()):
            time.sleep(0.02)
        for proc in procs.values():
            if proc.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, escalate)
    for proc in procs.values():
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=timeout_s)


def _popen(cmd: Sequence[str], output: str,
           env: Mapping[str, str] | None = None) -> subprocess.Popen[bytes]:
    stdout = None if output == "screen" else subprocess.DEVNULL
    return subprocess.Popen(list(cmd), start_new_session=True, stdout=stdout, stderr=None,
                            env=None if env is None else dict(env))


def run_launch(
    description: LaunchDescription,
    *,
    single_process: bool = False,
    timeout_s: float | None = None,
    sigterm_timeout_s: float = 5.0,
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
        Grace period [s] after SIGINT before SIGTERM, and after SIGTERM before SIGKILL.
    """
    # Child nodes inherit both; see mreseat.runtime.spin.prefer_synchronous_publishing
    # and mreseat.runtime.timer_slack.
    os.environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")
    reduce_timer_slack()
    old_int = signal.signal(signal.SIGINT, _handler)
    old_term = signal.signal(signal.SIGTERM, _handler)
    _Stop.requested = False
    try:
        with tempfile.TemporaryDirectory(prefix="mreseat_launch_") as tmp:
            if single_process:
                return _run_single(description, Path(tmp), timeout_s, sigterm_timeout_s)
            return _run_multi(description, Path(tmp), timeout_s, sigterm_timeout_s)
    finally:
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)


def _run_multi(
    description: LaunchDescription, tmp: Path, timeout_s: float | None, grace_s: float
) -> LaunchResult:
    procs: dict[str, subprocess.Popen[bytes]] = {}
    shutdown_on: set[str] = set()
    recorders: list[str] = []
    start = time.monotonic()
    timed_out = False
    cpu: dict[str, float] = {}
    samples: list[tuple[float, dict[str, float]]] = []
    next_sample = 0.0
    reports = tmp / "paths"
    node_env = {**os.environ, PATH_REPORT_DIR_ENV: str(reports)}
    try:
        for action in description.actions:
            key = action.name
            while key in procs:
                key += "_"
            if isinstance(action, NodeAction):
                module = _module(action)
                cmd = [sys.executable, "-m", module, *action.args,
                       *action.ros_arguments(_params_files(action, tmp))]
            else:
                cmd = list(action.cmd)
            procs[key] = _popen(cmd, action.output, node_env)
            if action.on_exit_shutdown:
                shutdown_on.add(key)
            if isinstance(action, NodeAction) and action.executable == "recorder":
                recorders.append(key)
        while not _Stop.requested:
            if any(procs[k].poll() is not None for k in shutdown_on):
                break
            # A node that fails (exit code != 0) takes the graph down: nothing downstream of
            # it can run (a lock-step plant would only wait for its startup timeout).
            failed = [k for k, p in procs.items() if p.poll() not in (None, 0)]
            if failed:
                print(f"ERROR: {failed} exited with {[procs[k].returncode for k in failed]}; "
                      "stopping the graph", file=sys.stderr)
                break
            if all(p.poll() is not None for p in procs.values()):
                break
            if timeout_s is not None and time.monotonic() - start > timeout_s:
                timed_out = True
                break
            if time.monotonic() >= next_sample:
                for key, proc in procs.items():
                    used = _cpu_s(proc.pid)
                    if used is not None:
                        cpu[key] = used
                samples.append((time.monotonic() - start, dict(cpu)))
                next_sample = time.monotonic() + 0.25
            time.sleep(0.02)
    finally:
        _stop_processes(procs, grace_s, first=recorders)
    codes = {k: int(p.returncode) if p.returncode is not None else -9 for k, p in procs.items()}
    # A process stopped by our SIGINT that exits -2 (no handler) counts as a clean stop.
    bad = {k: c for k, c in codes.items() if c not in (0, -signal.SIGINT)}
    paths = merge_paths(read_path_reports(reports).values()) if reports.is_dir() else {}
    return LaunchResult(
        1 if (bad or timed_out) else 0, codes, timed_out, cpu, tuple(samples), paths
    )


def _run_single(
    description: LaunchDescription, tmp: Path, timeout_s: float | None, grace_s: float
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
    codes: dict[str, int] = {}
    paths: dict[str, str] = {}
    context_ok = False
    try:
        rclpy.init(args=["mreseat_launch"], signal_handler_options=SignalHandlerOptions.NO)
        context_ok = True
        for action in description.actions:
            if isinstance(action, ExecutableAction):
                procs[action.name] = _popen(action.cmd, action.output)
                continue
            module = importlib.import_module(_module(action))
            cli_args = action.ros_arguments(_params_files(action, tmp))
            node = module.create_node(cli_args=cli_args, use_global_arguments=False)
            nodes.append(node)
            if action.on_exit_shutdown:
                stop_nodes.append(node)
        names = [node.get_name() for node in nodes]
        sampler = threading.Thread(target=_sample_self, args=(samples, sampling), daemon=True)
        sampler.start()
        spin_nodes(
            nodes,
            stop_nodes=stop_nodes,
            timeout_s=timeout_s,
            should_stop=lambda: _Stop.requested,
        )
        for name, node in zip(names, nodes, strict=True):
            codes[name] = 1 if getattr(node, "failed", "") else 0
        paths = merge_paths(node.paths for node in nodes)
    finally:
        sampling.set()
        _stop_processes(procs, grace_s)
        codes.update({k: int(p.returncode or 0) for k, p in procs.items()})
        if context_ok:
            rclpy.try_shutdown()
    timed_out = bool(stop_nodes) and not all(n.done.done() for n in stop_nodes) and (
        not _Stop.requested
    )
    bad = any(c not in (0, -signal.SIGINT) for c in codes.values())
    usage = resource.getrusage(resource.RUSAGE_SELF)
    cpu = {"all_nodes": usage.ru_utime + usage.ru_stime}
    return LaunchResult(1 if (bad or timed_out) else 0, codes, timed_out, cpu, tuple(samples),
                        paths)


def _sample_self(samples: list[tuple[float, dict[str, float]]], stop: threading.Event) -> None:
    """Every 0.25 s: this process's CPU time (the nodes of a single-process launch)."""
    start = time.monotonic()
    while not stop.wait(0.25):
        usage = resource.getrusage(resource.RUSAGE_SELF)
        samples.append((time.monotonic() - start, {"all_nodes": usage.ru_utime + usage.ru_stime}))
