"""JSON that every parser reads: non-finite numbers become ``null`` (RFC 8259 has no NaN).

Python's ``json.dumps`` writes ``NaN`` and ``Infinity`` by default, which strict parsers
(``jq``, JavaScript's ``JSON.parse``, ``json.loads(..., parse_constant=...)`` raising) refuse.
Every ``--json`` output and summary file of mreseat goes through :func:`strict_json`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping

__all__ = ["finite_or_none", "strict_json"]


def finite_or_none(value: object) -> object:
    """``value`` with every non-finite float (NaN, inf) replaced by None, recursively."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {str(k): finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_or_none(v) for v in value]
    return value


def strict_json(document: object, *, indent: int | None = None) -> str:
    """``document`` as strict JSON (RFC 8259): NaN and infinities become null."""
    return json.dumps(finite_or_none(document), allow_nan=False, indent=indent)
