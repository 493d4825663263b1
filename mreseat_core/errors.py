"""Exception classes of mreseat, shared by every package.

Each error subclasses the matching builtin where one fits, so callers may catch
either (``ParameterError`` is a ``ValueError``). Messages name the offending field,
its value, the unit and what was expected.
"""

from __future__ import annotations

__all__ = [
    "BagError",
    "ConfigError",
    "MessageError",
    "MreseatError",
    "ParameterError",
    "SimulationError",
]


class MreseatError(Exception):
    """Base class of every error raised on purpose by mreseat."""


class ParameterError(MreseatError, ValueError):
    """A parameter or input value is out of range, of the wrong shape or not finite."""


class SimulationError(MreseatError, RuntimeError):
    """A simulation could not be run or produced non-finite results."""


class BagError(MreseatError, OSError):
    """A bag could not be read or written, or lacks the requested topic or field."""


class ConfigError(MreseatError, ValueError):
    """A configuration file (YAML, launch file, parameter file) is malformed."""


class MessageError(MreseatError, ValueError):
    """A message on the graph (CDR bytes or a decoded message) is malformed or out of range.

    Nodes count and report these; they are never fatal to a node.
    """
