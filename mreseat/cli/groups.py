"""Command groups: ``mreseat <group> <child>`` with children registered from a list."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

__all__ = ["add_group"]


def add_group(
    subparsers: argparse._SubParsersAction,  # type: ignore[type-arg]
    name: str,
    *,
    help_text: str,
    description: str,
    children: Sequence[str],
    metavar: str,
) -> argparse.ArgumentParser:
    """Add command ``name`` whose children are ``"module:function"`` registrars.

    Each registrar takes the group's subparsers and adds its parser (setting ``func``). The
    group alone prints its help to stderr and exits with 2 (a usage error).
    """
    parser = subparsers.add_parser(name, help=help_text, description=description)
    child_parsers = parser.add_subparsers(dest=f"{name}_command", metavar=metavar)
    for entry in children:
        module_name, _, function_name = entry.partition(":")
        getattr(importlib.import_module(module_name), function_name)(child_parsers)

    def _missing_child(_args: argparse.Namespace) -> int:
        parser.print_help(sys.stderr)
        return 2

    parser.set_defaults(func=_missing_child)
    return parser
