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
reads. Each write goes to a ``.part`` file renamed over the old one (``os.replace``,
atomic on POSIX): a reader never sees half a document.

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

__all__ = ["PROGRESS_PERIOD_S", "PROGRESS_STATES", "RunProgress", "read_progress",
           "write_progress"]

PROGRESS_PERIOD_S = 0.25
"""The plant rewrites its progress file at most this often [s of wall time]."""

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
        return json.dumps(asdict(self), allow_nan=False)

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


def write_progress(path: Path, progress: RunProgress) -> None:
    """Replace ``path`` with ``progress`` atomically (a ``.part`` file renamed over it).

    OSError propagates (the caller decides whether a progress file may fail a run; the plant
    node says it once and goes on).
    """
    partial = path.with_name(path.name + ".part")
    partial.write_text(progress.to_json())
    os.replace(partial, path)


def read_progress(path: Path) -> RunProgress | None:
    """The latest document at ``path``; None when there is none (yet) or it is malformed."""
    with contextlib.suppress(OSError, ValueError, TypeError):
        return RunProgress.from_json(path.read_text())
    return None
