"""A graph run's progress on stderr: steps, simulated time, speed and the time left (no ROS).

The launcher gives the (first) plant node a ``progress_path`` parameter in its temporary
directory (:func:`with_progress_file`; a ``progress_path`` the launch file sets itself is
kept and read). The plant rewrites that small JSON document four times a second from a
timer, off its per-step path (:mod:`mreseat.plant_loop.progress`); a
:class:`ProgressMonitor` thread of the launcher reads it as often and drives a
:class:`ProgressBar`::

    graph run:  42%|████▏     | 4200/10000 steps [00:03, sim 4.2 s, 4.6x real time, ETA 00:04]

The time left is the steps left divided by the step rate *measured from the plant's own
clock* over the last :data:`RATE_WINDOW_S` seconds (:class:`StepRate`): the same rule in
lock-step (as fast as the graph goes) and in real time (the rate is ``rate_hz``), and the
launcher's own polling delays do not enter it. With neither ``duration_s`` nor a floor
record's end known yet (``duration_s:=0`` with a replayed bag) the bar shows the steps and
the rate without a total or an ETA.

The bar follows the project's other progress bars (tqdm on stderr, ``disable=None``): it is
drawn only when stderr is a terminal, never under ``--json``, and only once the run has
stepped for :data:`SHOW_AFTER_S` seconds (a short run stays silent); it is cleared when the
run ends. The last document read is the launch's :attr:`~mreseat.launcher.run.LaunchResult.
progress` (``"progress"`` in ``mreseat launch --json``).
"""

from __future__ import annotations

import dataclasses
import os
import sys
import threading
from collections import deque
from pathlib import Path
from typing import IO, Any

from mreseat.launcher.description import PACKAGE_NAME, LaunchDescription, NodeAction
from mreseat.plant_loop.progress import PROGRESS_PERIOD_S, RunProgress, read_progress

__all__ = ["NO_PROGRESS_ENV", "PROGRESS_FILE", "PROGRESS_PATH_ENV", "RATE_WINDOW_S",
           "SHOW_AFTER_S", "ProgressBar", "ProgressMonitor", "StepRate", "format_eta",
           "with_progress_file"]

NO_PROGRESS_ENV = "MRESEAT_LAUNCH_NO_PROGRESS"
"""Set (non-empty) in the launcher's environment: give the plant no progress file (no bar,
``"progress": null``; the side-by-side benchmark, bench/bench_progress.py, and an escape
hatch)."""

PROGRESS_PATH_ENV = "MRESEAT_LAUNCH_PROGRESS_PATH"
"""Set in the launcher's environment: the plant's progress file goes there instead of the
launcher's temporary directory (a parent process watches it: ``mreseat demo``)."""

PROGRESS_FILE = "plant_progress.json"
"""The progress file's name in the launcher's temporary directory."""

RATE_WINDOW_S = 5.0
"""The step rate of the ETA is measured over this much of the plant's recent wall time [s]
(recent enough to follow a change of pace, long enough to smooth the 4 Hz samples)."""

MIN_RATE_SPAN_S = 0.5
"""No rate (and no ETA) before the samples span this long [s] of the plant's wall time."""

SHOW_AFTER_S = 2.0
"""The bar appears once the run has stepped this long [s of the launcher's wall time]."""

_FINAL_STATES = ("finished", "stopped", "failed")


class StepRate:
    """The plant's step rate over a sliding window of its own wall time, and the time left.

    Fed with ``(step, wall_s)`` pairs of the progress documents; ``wall_s`` is the plant's
    clock, so the estimate does not depend on when the documents are read. A pair earlier
    than the last (a new run, a restarted plant) starts the window afresh.
    """

    def __init__(self, window_s: float = RATE_WINDOW_S,
                 min_span_s: float = MIN_RATE_SPAN_S) -> None:
        if not window_s >= min_span_s > 0.0:
            msg = (f"window_s={window_s}, min_span_s={min_span_s}; expected "
                   "window_s >= min_span_s > 0")
            raise ValueError(msg)
        self.window_s = window_s
        self.min_span_s = min_span_s
        self._samples: deque[tuple[int, float]] = deque()

    def add(self, step: int, wall_s: float) -> None:
        samples = self._samples
        if samples and (wall_s < samples[-1][1] or step < samples[-1][0]):
            samples.clear()
        if samples and wall_s == samples[-1][1]:
            return  # the same document read twice
        samples.append((step, wall_s))
        # keep one sample at or beyond the window's start, so the span reaches the window
        while len(samples) > 2 and wall_s - samples[1][1] >= self.window_s:
            samples.popleft()

    def steps_per_s(self) -> float | None:
        """Steps per second of the plant's wall time over the window; None before the
        samples span :data:`MIN_RATE_SPAN_S`."""
        if len(self._samples) < 2:
            return None
        (step0, t0), (step1, t1) = self._samples[0], self._samples[-1]
        if t1 - t0 < self.min_span_s:
            return None
        return (step1 - step0) / (t1 - t0)

    def eta_s(self, step: int, steps: int | None) -> float | None:
        """Seconds left: ``(steps - step) / rate``; None while ``steps`` or the rate is
        unknown, or nothing moved over the window (a stalled graph has no ETA)."""
        rate = self.steps_per_s()
        if steps is None or rate is None:
            return None
        left = max(0, steps - step)
        if left == 0:
            return 0.0
        return None if rate <= 0.0 else left / rate


def format_eta(seconds: float | None) -> str:
    """``"01:05"``, ``"1:02:03"``; ``"?"`` when unknown."""
    if seconds is None:
        return "?"
    whole = round(seconds)
    hours, rest = divmod(whole, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours:d}:{minutes:02d}:{secs:02d}" if hours else f"{minutes:02d}:{secs:02d}"


def _bar_format(steps: int | None) -> str:
    """tqdm's layout: with a total, the bar and the percentage; without, the steps alone."""
    head = ("{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} steps " if steps is not None
            else "{desc}: {n_fmt} steps ")
    return head + "[{elapsed}{postfix}]"


class ProgressBar:
    """The tqdm bar of one graph run (see the module docstring).

    Parameters
    ----------
    enabled : bool or None
        None: drawn when ``file`` is a terminal (tqdm's ``disable=None``); False: never
        (``--json``); True: always.
    file : text stream
        Default ``sys.stderr``.
    show_after_s : float
        tqdm's ``delay``: nothing is drawn before the bar is this old [s].
    rate : StepRate, optional
        The ETA's rate estimate (default a new :class:`StepRate`).
    redraw_s : float
        tqdm's ``mininterval``: at most one redraw per this many seconds.
    """

    def __init__(self, enabled: bool | None = None, file: IO[str] | None = None, *,
                 show_after_s: float = SHOW_AFTER_S, rate: StepRate | None = None,
                 redraw_s: float = 0.1) -> None:
        self.enabled = enabled
        self.file = file if file is not None else sys.stderr
        self.show_after_s = show_after_s
        self.redraw_s = redraw_s
        self.rate = rate if rate is not None else StepRate()
        self._bar: Any = None  # a tqdm, made at the first running document
        self._closed = False

    def postfix(self, progress: RunProgress) -> str:
        """``sim 4.2 s, 4.6x real time, ETA 00:04`` (the speed once the rate is known)."""
        parts = [f"sim {progress.sim_time_s:.1f} s"]
        rate = self.rate.steps_per_s()
        if rate is not None and progress.step > 0 and progress.wall_s > 0.0:
            parts.append(f"{progress.sim_time_s / progress.wall_s:.1f}x real time")
        parts.append(f"ETA {format_eta(self.rate.eta_s(progress.step, progress.steps))}")
        return ", ".join(parts)

    def update(self, progress: RunProgress) -> None:
        """Show ``progress``; a final document (finished, stopped, failed) closes the bar."""
        if self._closed:
            return
        self.rate.add(progress.step, progress.wall_s)
        if progress.state in _FINAL_STATES:
            self.close()
            return
        if progress.state != "running" or self.enabled is False:
            return
        bar = self._bar
        if bar is None:
            from tqdm import tqdm

            bar = self._bar = tqdm(
                total=progress.steps, desc="graph run", file=self.file, leave=False,
                disable=None if self.enabled is None else not self.enabled,
                delay=self.show_after_s, mininterval=self.redraw_s,
                bar_format=_bar_format(progress.steps))
        elif progress.steps is not None and bar.total != progress.steps:
            bar.total = progress.steps  # the floor record's end became known
            bar.bar_format = _bar_format(progress.steps)
        bar.set_postfix_str(self.postfix(progress), refresh=False)
        bar.update(progress.step - bar.n)

    def close(self) -> None:
        """Clear the bar (once)."""
        self._closed = True
        if self._bar is not None:
            self._bar.close()

    @property
    def drawn(self) -> bool:
        """True if a bar was made and is not disabled (it may still be within its delay)."""
        return self._bar is not None and not self._bar.disable


class ProgressMonitor:
    """Reads the plant's progress file every :data:`PROGRESS_PERIOD_S` in a daemon thread
    and feeds :class:`ProgressBar`; :attr:`last` is the latest document read.

    Use as a context manager around the run (started after the launcher's forks); leaving
    it stops the thread, reads the file a last time and closes the bar.
    """

    def __init__(self, path: Path, bar: ProgressBar,
                 period_s: float = PROGRESS_PERIOD_S) -> None:
        self.path = path
        self.bar = bar
        self.period_s = period_s
        self.last: RunProgress | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="launch_progress", daemon=True)
        self._lock = threading.Lock()

    def poll(self) -> RunProgress | None:
        """Read the file once; a new document goes to the bar."""
        progress = read_progress(self.path)
        with self._lock:
            if progress is not None and progress != self.last:
                self.last = progress
                self.bar.update(progress)
        return progress

    def _run(self) -> None:
        while not self._stop.wait(self.period_s):
            self.poll()

    def start(self) -> None:
        """Start reading (once; after the launcher's forks: a thread of its own)."""
        if not self._thread.is_alive() and not self._stop.is_set():
            self._thread.start()

    def finish(self) -> RunProgress | None:
        """Stop reading, read the file a last time, clear the bar; the last document."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        self.poll()
        self.bar.close()
        return self.last

    def __enter__(self) -> ProgressMonitor:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.finish()


def _plant(action: object) -> bool:
    return isinstance(action, NodeAction) and action.package == PACKAGE_NAME and (
        action.executable == "plant")


def with_progress_file(description: LaunchDescription,
                       tmp: Path) -> tuple[LaunchDescription, Path | None]:
    """``description`` with the first plant node writing its progress, and the file's path.

    A ``progress_path`` set in one of the plant's inline parameter blocks is kept (and is
    the path returned); otherwise ``tmp / PROGRESS_FILE`` (or :data:`PROGRESS_PATH_ENV`'s
    path) is added as the plant's first
    parameter block (a parameter file of the launch file setting ``progress_path`` then
    wins, and the launcher reads no progress). No plant, or :data:`NO_PROGRESS_ENV` set:
    unchanged, None.
    """
    if os.environ.get(NO_PROGRESS_ENV):
        return description, None
    actions = list(description.actions)
    for index, action in enumerate(actions):
        if not _plant(action):
            continue
        assert isinstance(action, NodeAction)
        for block in reversed(action.parameters):
            if isinstance(block, dict) and "progress_path" in block:
                own = str(block["progress_path"])
                return description, (Path(own) if own else None)
        path = Path(os.environ.get(PROGRESS_PATH_ENV) or tmp / PROGRESS_FILE)
        actions[index] = dataclasses.replace(
            action, parameters=({"progress_path": str(path)}, *action.parameters))
        return dataclasses.replace(description, actions=tuple(actions)), path
    return description, None
