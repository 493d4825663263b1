"""The disk cache of the semi-active limit: one file per set of inputs that changes it.

The key is a SHA-256 over every input of :func:`~mreseat_control.optimal.limit.
semi_active_limit` that changes its result: the excitation's samples (displacement,
velocity, acceleration, rate), the :class:`~mreseat_plant.simulation.config.
SimulationConfig` (its repr: every field), the plant (its whole level table at the MRE
frequency, so a different occupant, isolator, step or discretisation is a different key,
and the measured-output rows), the objective and its weight, the starts (names and any
given trajectories), the solver options and :data:`SOLVER_VERSION` (bumped whenever the
solver's code changes what it returns). Entries are ``<key>.npz`` under
``$MRESEAT_CACHE_DIR/limit/`` or, without that variable, ``~/.cache/mreseat/limit/``; a
damaged or unreadable entry is ignored (recomputed and rewritten).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

__all__ = ["SOLVER_VERSION", "KeyBuilder", "cache_dir", "load_entry", "save_entry"]

SOLVER_VERSION = "limit-3"
"""Code version of the solver in the cache key."""


def cache_dir() -> Path:
    """``$MRESEAT_CACHE_DIR/limit`` or ``~/.cache/mreseat/limit``."""
    root = os.environ.get("MRESEAT_CACHE_DIR")
    base = Path(root) if root else Path.home() / ".cache" / "mreseat"
    return base / "limit"


class KeyBuilder:
    """A SHA-256 fed with labelled arrays and values."""

    def __init__(self) -> None:
        self._hash = hashlib.sha256(SOLVER_VERSION.encode())

    def array(self, label: str, values: NDArray[np.float64]) -> None:
        """Add an array (shape, dtype and bytes)."""
        a = np.ascontiguousarray(values)
        self._hash.update(f"{label}:{a.shape}:{a.dtype.str}".encode())
        self._hash.update(a.tobytes())

    def value(self, label: str, value: object) -> None:
        """Add a value by its repr (dataclasses, numbers, strings, tuples)."""
        self._hash.update(f"{label}={value!r};".encode())

    def hexdigest(self) -> str:
        """The key."""
        return self._hash.hexdigest()


def load_entry(key: str) -> tuple[dict[str, NDArray[np.float64]], dict[str, object]] | None:
    """Arrays and metadata of a cached result, or None when absent or unreadable."""
    path = cache_dir() / f"{key}.npz"
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: np.asarray(data[k]) for k in data.files if k != "meta"}
            meta = json.loads(str(data["meta"]))
    except (OSError, ValueError, KeyError):
        return None
    if not isinstance(meta, dict):
        return None
    return arrays, meta


def save_entry(key: str, arrays: dict[str, NDArray[np.float64]], meta: dict[str, object]
               ) -> Path | None:
    """Write an entry atomically (temporary file, then rename); None if it cannot be written."""
    directory = cache_dir()
    tmp: str | None = None
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=directory, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            np.savez(f, meta=np.array(json.dumps(meta)), **arrays)  # type: ignore[arg-type]
        final = directory / f"{key}.npz"
        os.replace(tmp, final)
    except OSError:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        return None
    return final
