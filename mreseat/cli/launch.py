"""``mreseat launch <graph.launch.yaml> [name:=value ...]``: run a node graph.

Parses a ROS 2 YAML launch file (see :mod:`mreseat.launcher.description`) and starts
it with one process per node (default) or every node in one process (``--single-process``).
Ctrl-C stops every node cleanly. A bare file name is looked up in the ``mreseat`` package's
``launch/`` directory (``mreseat launch demo.launch.yaml``).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from mreseat.launcher.description import resolve_launch_file
from mreseat_core.errors import ConfigError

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
    from mreseat.launcher.description import parse_launch_file
    from mreseat.launcher.run import run_launch

    path = resolve_launch_file(args.launch_file)
    description = parse_launch_file(path, _overrides(args.arguments))
    if args.show_args:
        print(json.dumps(dict(description.arguments), indent=2))
        return 0
    result = run_launch(
        description, single_process=args.single_process, timeout_s=args.timeout_s
    )
    summary: dict[str, Any] = {
        "launch_file": str(path),
        "returncode": result.returncode,
        "exit_codes": dict(result.exit_codes),
        "timed_out": result.timed_out,
        "cpu_s": dict(result.cpu_s),
        "cpu_samples": [[t, dict(c)] for t, c in result.cpu_samples],
        "paths": dict(result.paths),
    }
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"launch finished: {summary['exit_codes']}", file=sys.stderr)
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
    parser.set_defaults(func=command)
