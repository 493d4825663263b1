"""``mreseat launch <graph.launch.yaml> [name:=value ...]``: run a node graph.

Parses a ROS 2 YAML launch file (see :mod:`mreseat.launcher.description`) and starts
it with one process per node (default) or every node in one process (``--single-process``).
Ctrl-C, SIGTERM and SIGHUP stop every node cleanly, the actuation path first (0 A), the
recorder last (:mod:`mreseat.launcher.run`). A bare file name is looked up in the
``mreseat`` package's ``launch/`` directory (``mreseat launch demo.launch.yaml``).

``--json`` prints one JSON document on standard output (the nodes' own output goes to
standard error), strict JSON: a value that is not a finite number is ``null``; its
``progress`` is the plant's last progress document (``state``, ``step``, ``steps``,
``sim_time_s``, ``wall_s``).

**Progress**: on a terminal, a run that steps for more than 2 s shows a bar on stderr with
the steps, the simulated time, the speed and the time left (the steps left over the step
rate the plant measured over its last 5 s; :mod:`mreseat.launcher.progress`); silent under
``--json`` and when stderr is not a terminal.

**Closed to strangers by default**: the graph discovers only this host
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, :mod:`mreseat.runtime.discovery`) unless
``--discovery subnet`` (a driver on another computer) or an explicit
``ROS_AUTOMATIC_DISCOVERY_RANGE`` asks for the network. Any process in the same domain on
the reachable hosts can publish setpoints: see docs/node_graph.md, "Running on two
computers", for SROS2. A launch file's ``executable`` entities run the commands they name:
launch only files you trust.

**One graph per domain**: a second ``mreseat launch`` of nodes in the same
``ROS_DOMAIN_ID`` on this host stops before it starts anything (exit 2), naming the running
one and a free domain (:mod:`mreseat.launcher.domain_lock`): two graphs in one domain
exchange their messages and both runs break.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import sys
from typing import Any

from mreseat.launcher.description import resolve_launch_file
from mreseat.runtime.discovery import DISCOVERY_RANGES
from mreseat_core.errors import ConfigError
from mreseat_core.strict_json import strict_json

__all__ = ["command", "register"]


def _overrides(items: list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items:
        if ":=" not in item:
            msg = f"launch argument {item!r} is invalid; expected name:=value"
            raise ConfigError(msg)
        name, value = item.split(":=", 1)
        out[name] = value
    return out


def command(args: argparse.Namespace) -> int:
    """Run the launch file; return 0 when every process exited cleanly, else 1."""
    from mreseat.launcher.description import NodeAction, parse_launch_file
    from mreseat.launcher.domain_lock import DomainLock, domain_id
    from mreseat.launcher.environment import ros_import_problem
    from mreseat.launcher.run import run_launch
    from mreseat.runtime.discovery import apply_discovery_default

    # before any rclpy context (single-process mode) or node process (they inherit it)
    discovery = apply_discovery_default(requested=args.discovery)
    path = resolve_launch_file(args.launch_file)
    description = parse_launch_file(path, _overrides(args.arguments))
    if args.show_args:
        print(strict_json(dict(description.arguments), indent=2))
        return 0
    lock: contextlib.AbstractContextManager[object] = contextlib.nullcontext()
    if any(isinstance(action, NodeAction) for action in description.actions):
        problem = ros_import_problem()  # before any node process fails on it
        if problem:
            raise ConfigError(problem)
        # one graph per ROS domain on this host (mreseat.launcher.domain_lock)
        lock = DomainLock(domain_id(), f"pid {os.getpid()}: mreseat launch {path.name}")
    with lock:
        result = run_launch(
            description, single_process=args.single_process, timeout_s=args.timeout_s,
            stdout_to_stderr=args.json, progress=False if args.json else None,
        )
    summary: dict[str, Any] = {
        "launch_file": str(path),
        "discovery": discovery,
        "returncode": result.returncode,
        "exit_codes": dict(result.exit_codes),
        "timed_out": result.timed_out,
        "stop_reason": result.stop_reason,
        "failed": list(result.failed),
        "stop_s": dict(result.stop_s),
        "deactivated_s": dict(result.deactivated_s),
        "lifecycle_note": result.lifecycle_note,
        "cpu_s": dict(result.cpu_s),
        "cpu_samples": [[t, dict(c)] for t, c in result.cpu_samples],
        "paths": dict(result.paths),
        "progress": dataclasses.asdict(result.progress) if result.progress else None,
    }
    # after a SIGHUP the terminal may be gone: the exit code must still come through
    with contextlib.suppress(OSError, ValueError):
        if args.json:
            print(strict_json(summary), flush=True)
        else:
            failed = f"; failed: {', '.join(result.failed)}" if result.failed else ""
            done = result.progress
            steps = (f"; {done.step}/{done.steps if done.steps is not None else '?'} steps, "
                     f"{done.sim_time_s:g} s simulated in {done.wall_s:.1f} s"
                     if done is not None else "")
            print(f"launch finished ({result.stop_reason}{failed}{steps}): "
                  f"{summary['exit_codes']}", file=sys.stderr)
    return result.returncode


def register(subparsers: Any) -> None:
    """Add ``mreseat launch``."""
    parser = subparsers.add_parser(
        "launch",
        help="run a node graph from a ROS 2 YAML launch file",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("launch_file", help="path, or a file name in the mreseat launch/ dir")
    parser.add_argument("arguments", nargs="*", help="launch arguments name:=value")
    parser.add_argument(
        "--single-process", action="store_true", help="run every node in this process"
    )
    parser.add_argument("--timeout-s", type=float, default=None, help="stop after this many s")
    parser.add_argument(
        "--show-args", action="store_true", help="print the resolved launch arguments and exit"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON summary to stdout")
    parser.add_argument(
        "--discovery", choices=DISCOVERY_RANGES, default=None,
        help="ROS_AUTOMATIC_DISCOVERY_RANGE of every node (default: localhost, unless the "
             "environment sets it): subnet for a driver on another computer")
    parser.set_defaults(func=command)
