"""The plant's progress file: how far a run is, for a launcher to show (no ROS).

A plant node given ``progress_path`` rewrites one small JSON document there, at most every
:data:`PROGRESS_PERIOD_S` seconds of wall time (from a timer, never from the per-step path),
and once more when the run ends::

    {"state": "running", "step": 4250, "steps": 10000, "sim_time_s": 4.25, "wall_s": 0.91}

``state`` is ``"waiting"`` (configured, the graph not yet connected), ``"running"``,
``"finished"`` (the whole ``duration_s`` or floor record was stepped), ``"stopped"`` (a
deactivate or signal ended it early) or ``"failed"``; ``step`` the steps taken; ``steps``
the steps of the whole run (``duration_s * rate_hz``, or the floor record's length once its
end marker came; ``null`` while unknown); ``sim_time_s`` the simulated time stepped;
``wall_s`` the plant's own wall time since the run started (its monotonic clock), so a
reader gets the step rate from the file alone, whatever its own clock and however late it
reads. The document is a fixed-width record (:data:`RECORD_BYTES`, padded with spaces)
rewritten in place by one ``pwrite`` at offset 0 (:class:`ProgressWriter`): no truncation,
no rename, so a write costs the plant little (bench/bench_progress.py, docs/benchmarks.md:
26 us of CPU p50 with ``PlantLoop.progress()`` on the development VM, against 250-280 us for
the write-and-rename pattern, whose open, truncate and rename are filesystem metadata work).
A read that overlaps a write could see part of each, so :func:`read_progress` reads the
record twice and takes it only when both reads agree (the write takes about a microsecond:
the next read sees it whole).

Why a file and not the plant's log lines on stderr: it works the same whether the plant is a
process of its own or one of the nodes of a single-process launch, it leaves the nodes'
output to the terminal untouched, and on a real install (``ros2 launch``) any tool can
watch it (``watch cat``); and it costs the plant four small writes a second.
"""

from __future__ import annotations

import contextlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

__all__ = ["PROGRESS_PERIOD_S", "PROGRESS_STATES", "RECORD_BYTES", "ProgressWriter",
           "RunProgress", "read_progress", "write_progress"]

PROGRESS_PERIOD_S = 0.25
"""The plant rewrites its progress file at most this often [s of wall time]."""

RECORD_BYTES = 192
"""The record's width [bytes], newline included (the longest document is about 130)."""

PROGRESS_STATES = ("waiting", "running", "finished", "stopped", "failed")

_KEYS = ("state", "step", "steps", "sim_time_s", "wall_s")


@dataclass(frozen=True, slots=True)
class RunProgress:
    """One progress document (see the module docstring for the fields)."""

    state: str
    step: int
    steps: int | None
    sim_time_s: float
    wall_s: float

    def __post_init__(self) -> None:
        if self.state not in PROGRESS_STATES:
            msg = f"progress state {self.state!r} is unknown; expected one of {PROGRESS_STATES}"
            raise ValueError(msg)
        if self.step < 0 or (self.steps is not None and self.steps < 0):
            msg = f"progress step {self.step} of {self.steps} is negative; expected >= 0"
            raise ValueError(msg)

    @property
    def fraction(self) -> float | None:
        """``step / steps`` in 0..1 (None while ``steps`` is unknown; 1 for a run of 0
        steps)."""
        if self.steps is None:
            return None
        return 1.0 if self.steps == 0 else min(1.0, self.step / self.steps)

    def to_json(self) -> str:
        """One line of JSON, the times to the microsecond."""
        fields = asdict(self)
        fields["sim_time_s"] = round(self.sim_time_s, 6)
        fields["wall_s"] = round(self.wall_s, 6)
        return json.dumps(fields, allow_nan=False)

    @classmethod
    def from_json(cls, text: str) -> RunProgress:
        """Parse one document; ValueError naming what is wrong."""
        data = json.loads(text)
        if not isinstance(data, dict):
            msg = f"progress document is a {type(data).__name__}; expected a JSON object"
            raise ValueError(msg)
        missing = [key for key in _KEYS if key not in data]
        if missing:
            msg = (f"progress document lacks {', '.join(map(repr, missing))}; expected the "
                   f"keys {', '.join(_KEYS)}")
            raise ValueError(msg)
        steps = data["steps"]
        return cls(str(data["state"]), int(data["step"]), None if steps is None else int(steps),
                   float(data["sim_time_s"]), float(data["wall_s"]))


class ProgressWriter:
    """The plant's side: the file opened once, each document written in place.

    Parameters
    ----------
    path : Path
        Created (or emptied) now; its directory must exist. OSError propagates (the plant
        node says it once and goes on without a progress file).
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd: int | None = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC
                                       | os.O_CLOEXEC, 0o644)

    def write(self, progress: RunProgress) -> None:
        """Rewrite the record (one ``pwrite``); a no-op once closed."""
        if self._fd is None:
            return
        data = progress.to_json().encode()
        if len(data) >= RECORD_BYTES:  # cannot happen with the fields' ranges
            msg = f"progress document of {len(data)} bytes; expected < {RECORD_BYTES}"
            raise ValueError(msg)
        os.pwrite(self._fd, data.ljust(RECORD_BYTES - 1) + b"\n", 0)

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def write_progress(path: Path, progress: RunProgress) -> None:
    """Write one document to ``path`` (opened, written, closed; for tests and tools)."""
    writer = ProgressWriter(path)
    try:
        writer.write(progress)
    finally:
        writer.close()


def read_progress(path: Path) -> RunProgress | None:
    """The latest document at ``path``; None when there is none (yet), it is malformed, or
    two reads in a row disagree (a write was under way: the next poll reads it)."""
    with contextlib.suppress(OSError, ValueError, TypeError):
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
        try:
            first = os.pread(fd, RECORD_BYTES, 0)
            if os.pread(fd, RECORD_BYTES, 0) != first:
                return None
        finally:
            os.close(fd)
        return RunProgress.from_json(first.decode())
    return None
