"""The default graph for ``mreseat demo``: run it, get the bag, read it back.

:func:`run_default_graph` runs ``scenario.launch.yaml`` (Bell-412 harmonics + noise, PSO-FNN
by default, simulated coil driver, lock-step simulated time) through ``mreseat launch`` in a
child process and returns the recorded bag directory; :func:`read_demo_bag` reads it back
into arrays (:class:`mreseat.bags.Recording`) for the ISO 2631 summary.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from mreseat.bags import Recording, read_recording
from mreseat.launcher.progress import PROGRESS_FILE, PROGRESS_PATH_ENV
from mreseat.plant_loop.progress import PROGRESS_PERIOD_S, RunProgress, read_progress
from mreseat_core.errors import SimulationError

__all__ = ["read_demo_bag", "run_default_graph"]

_DOMAIN_TAKEN = "another graph runs on ROS_DOMAIN_ID"
"""The launcher's refusal of a domain another graph holds (mreseat.launcher.domain_lock)."""


def run_default_graph(
    output_dir: str | Path = "bags",
    *,
    controller: str = "psofnn",
    profile: str = "bell412-noise",
    duration_s: float = 10.0,
    seed: int = 0,
    bag_name: str | None = None,
    single_process: bool = True,
    timeout_s: float = 600.0,
    extra_args: Mapping[str, Any] | None = None,
    quiet: bool = True,
    domain_id: int | None = None,
    on_progress: Callable[[RunProgress], None] | None = None,
) -> Path:
    """Run the default node graph in lock-step and return the recorded bag directory.

    Parameters
    ----------
    output_dir : str or Path
        Directory receiving the bag (default ``bags/``).
    controller, profile : str
        Controller registry name and excitation profile (defaults: PSO-FNN, Bell-412 + noise).
    duration_s : float
        Simulated seconds [s].
    seed : int
        Noise seed of the excitation.
    bag_name : str, optional
        Bag directory name (default ``demo_<controller>_<UTC time>``).
    single_process : bool
        All nodes in one process (faster); False = one process per node.
    timeout_s : float
        Wall-clock bound of the run [s].
    extra_args : mapping, optional
        More ``scenario.launch.yaml`` arguments (e.g. ``{"coil_model": "lag"}``).
    quiet : bool
        Hide the nodes' log output (it goes to stderr otherwise).
    domain_id : int, optional
        ROS_DOMAIN_ID of the run. Default: a random domain in 1..200 with discovery limited
        to this host, so the simulation never talks to (or is disturbed by) another graph
        (drawn again, up to 3 times, when another ``mreseat launch`` holds it).
    on_progress : callable, optional
        Called with the plant's progress (:class:`~mreseat.plant_loop.progress.RunProgress`)
        four times a second while the graph runs (``mreseat demo``'s bar), and once at the
        end.

    Raises
    ------
    SimulationError
        The graph did not finish cleanly (the message carries the node log tail).
    """
    from mreseat.launcher.description import resolve_launch_file

    name = bag_name or _dt.datetime.now(_dt.UTC).strftime(f"demo_{controller}_%Y%m%d_%H%M%S")
    bag = Path(output_dir) / name
    args: dict[str, Any] = {
        "controller": controller,
        "profile": profile,
        "duration_s": float(duration_s),
        "seed": int(seed),
        "bag_dir": str(Path(output_dir)),
        "bag_name": name,
        **(extra_args or {}),
    }
    cmd = [
        sys.executable, "-m", "mreseat", "launch",
        str(resolve_launch_file("scenario.launch.yaml")),
        *(f"{k}:={v}" for k, v in args.items()),
        "--json", "--timeout-s", str(timeout_s),
    ]
    if single_process:
        cmd.append("--single-process")
    env = dict(os.environ)
    if domain_id is None:
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    else:
        env["ROS_DOMAIN_ID"] = str(int(domain_id))
    for _ in range(3 if domain_id is None else 1):
        if domain_id is None:
            env["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 200))
        proc = _run_watched(cmd, env, timeout_s + 30, on_progress)
        if proc.returncode != 2 or _DOMAIN_TAKEN not in proc.stderr:
            break  # a random domain another graph holds: draw again
    if not quiet and proc.stderr:
        print(proc.stderr, file=sys.stderr, end="")
    summary = next(
        (json.loads(line) for line in reversed(proc.stdout.splitlines()) if line.startswith("{")),
        None,
    )
    if proc.returncode != 0 or summary is None or summary.get("returncode") != 0:
        msg = (
            f"the demo graph failed (exit {proc.returncode}, {summary}); log tail:\n"
            f"{proc.stderr[-2000:]}"
        )
        raise SimulationError(msg)
    if not (bag / "metadata.yaml").is_file():
        msg = f"the demo graph finished but wrote no bag at {str(bag)!r}"
        raise SimulationError(msg)
    return bag


def _run_watched(cmd: list[str], env: dict[str, str], timeout_s: float,
                 on_progress: Callable[[RunProgress], None] | None
                 ) -> subprocess.CompletedProcess[str]:
    """Run ``cmd`` to its end, its output captured; its plant's progress file (a temporary
    one, :data:`~mreseat.launcher.progress.PROGRESS_PATH_ENV`) read every 0.25 s for
    ``on_progress``."""
    with tempfile.TemporaryDirectory(prefix="mreseat_demo_") as tmp:
        path = Path(tmp) / PROGRESS_FILE
        if on_progress is not None:
            env = {**env, PROGRESS_PATH_ENV: str(path)}
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=env)
        deadline = time.monotonic() + timeout_s
        last: RunProgress | None = None
        while True:
            try:
                out, err = proc.communicate(timeout=PROGRESS_PERIOD_S)
                break
            except subprocess.TimeoutExpired:
                if time.monotonic() > deadline:
                    proc.kill()
                    proc.communicate()
                    msg = f"the demo graph did not finish within {timeout_s - 30:g} s"
                    raise SimulationError(msg) from None
            progress = read_progress(path) if on_progress is not None else None
            if progress is not None and progress != last and on_progress is not None:
                last = progress
                on_progress(progress)
        final = read_progress(path) if on_progress is not None else None
        if final is not None and final != last and on_progress is not None:
            on_progress(final)
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def read_demo_bag(path: str | Path) -> Recording:
    """The recorded run as arrays (:func:`mreseat.bags.read_recording`)."""
    return read_recording(path)
