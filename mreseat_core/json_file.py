"""Versioned JSON documents on disk (trained controllers): write and read with clear errors.

One place for what :func:`mreseat_control.psofnn.parameters.save_parameters` and
:func:`mreseat_control.imitation.policy.save_policy` (and their loaders) share: the parent
folder made, an ``OSError`` or a parse error turned into a :class:`ConfigError` naming the
file and what it should hold.
"""

from __future__ import annotations

import json
from pathlib import Path

from mreseat_core.errors import ConfigError

__all__ = ["read_json_file", "write_json_file"]


def write_json_file(path: str | Path, text: str, what: str) -> Path:
    """Write the serialised document ``text`` (a newline added) to ``path``; ``what`` names
    it in the error (``"the imitation policy"``). Returns the path."""
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text + "\n", encoding="utf-8")
    except OSError as err:
        msg = f"cannot write {what} to {str(target)!r}: {err}"
        raise ConfigError(msg) from err
    return target


def read_json_file(path: Path, what: str) -> object:
    """The parsed JSON of ``path``; ``what`` names it in the error."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        msg = f"cannot read {what} from {str(path)!r}: {err}"
        raise ConfigError(msg) from err
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        msg = f"{path}: not valid JSON ({err})"
        raise ConfigError(msg) from err
