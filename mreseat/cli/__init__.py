"""The ``mreseat`` command line: ``mreseat <subcommand> ...``.

Each subcommand lives in its own module of this package with a
``register(subparsers)`` function that adds its parser and sets ``func`` to a
typed ``command(args) -> int``. ``--json`` output goes to stdout as exactly one
JSON document; logs and progress go to stderr.

Exit codes: 0 success, 1 a run failed (:class:`~mreseat_core.errors.MreseatError`),
2 usage errors or invalid parameters.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from mreseat_core.errors import ConfigError, MreseatError, ParameterError

__all__ = ["build_parser", "main"]

# Subcommand modules, in the order ``mreseat --help`` lists them.
SUBCOMMAND_MODULES: tuple[str, ...] = (
    "mreseat.cli.demo",  # the main job first
    "mreseat.cli.human",  # ch. 2
    "mreseat.cli.iso2631",  # ch. 3
    "mreseat.cli.design",  # ch. 3-4
    "mreseat.cli.simulate",  # ch. 5
    "mreseat.cli.train",
    "mreseat.cli.compare",
    "mreseat.cli.sweep",  # studies over occupants, flights and designs
    "mreseat.cli.launch",  # the node graph
    "mreseat.cli.bag",
    "mreseat.cli.report",
)


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="mreseat",
        description=(
            "Design, simulate and test MRE semi-active seat suspensions against whole-body "
            "vibration (ISO 2631-1). Each subcommand has its own --help."
        ),
    )
    subparsers = parser.add_subparsers(dest="command", metavar="<command>")
    for module_name in SUBCOMMAND_MODULES:
        importlib.import_module(module_name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``mreseat`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code.

    A Python older than 3.11, or one without mreseat's dependencies (outside the ``.venv``),
    is exit 2 with what to do (:mod:`mreseat.launcher.environment`), not a traceback."""
    from mreseat.launcher.environment import MIN_PYTHON, missing_module_message

    if sys.version_info < MIN_PYTHON:  # run from the source tree by an older python3
        print(f"ERROR: mreseat needs Python 3.11 (this is {sys.version.split()[0]} at "
              f"{sys.executable}); run `make demo`, which uses python3.11", file=sys.stderr)
        return 2
    try:
        parser = build_parser()
    except ModuleNotFoundError as err:
        print(f"ERROR: {missing_module_message(err.name or str(err))}", file=sys.stderr)
        return 2
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args))
    except (ParameterError, ConfigError) as err:  # invalid input: the usage exit code
        print(f"ERROR: {err}", file=sys.stderr)
        return 2
    except MreseatError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 1
