"""One run of a report, from a recorded bag or a saved offline run (:class:`RunData`).

A RUN argument of ``mreseat report`` is one of

* a rosbag2 directory (``metadata.yaml``, MCAP or sqlite3 storage) or a bare ``.mcap`` file
  recorded from the node graph: decoded by the topic contract
  (:func:`mreseat.bags.read_recording`), with its ``/diagnostics`` and topic counts;
* an ``.npz`` written by ``mreseat simulate --save`` (:mod:`mreseat_plant.simulation.saved`).

Readings: the MRE shear strain of a bag is ``|connector - floor| / l_MRE`` with the pad
thickness ``l_MRE`` of the packaged isolator (the thesis design, 25 mm) and the 30 % tested
range of thesis section 4.4.2; an offline run carries its own strain and limit. The coil
command of a bag is in publication order, one per plant step in lock-step mode, and is drawn
at the plant's step rate; the measured current is the one that acted during each step
(``suspension/state``'s effort).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from mreseat.bags import Recording, bag_info, is_bag_path, read_recording
from mreseat.bags.diagnostics import DiagnosticEntry, read_diagnostics
from mreseat.bags.reader import not_a_bag
from mreseat_core.errors import ConfigError

__all__ = ["RunData", "load_run", "run_from_recording", "run_from_saved"]

RunKind = Literal["bag", "offline"]


@dataclass(frozen=True, slots=True)
class RunData:
    """The time histories and the context of one run, as the report needs them."""

    label: str
    source: str
    kind: RunKind
    fs_hz: float
    time_s: NDArray[np.float64]
    floor_accel_m_per_s2: NDArray[np.float64]
    seat_accel_m_per_s2: NDArray[np.float64]
    head_accel_m_per_s2: NDArray[np.float64]
    command_current_a: NDArray[np.float64]
    """Coil command, one per control step (publication order for a bag)."""
    measured_current_a: NDArray[np.float64]
    """Coil current that acted during each plant step (on ``time_s``)."""
    mre_strain: NDArray[np.float64]
    """MRE shear strain |deflection| / pad thickness [-] (on ``time_s``)."""
    mre_strain_limit: float
    inputs: dict[str, str] = field(default_factory=dict)
    diagnostics: tuple[DiagnosticEntry, ...] = ()
    topic_counts: dict[str, int] = field(default_factory=dict)
    lost_states: int = 0

    @property
    def duration_s(self) -> float:
        """Length of the record [s]."""
        return float(self.time_s.size / self.fs_hz)

    @property
    def mean_current_a(self) -> float:
        """Time mean of the measured current over the run's steps [A] (the model's operating
        point); sample 0 is the state before the first step, as in ``RunMetrics``."""
        current = self.measured_current_a[1:]
        return float(np.mean(current)) if current.size else 0.0

    @property
    def controller(self) -> str:
        """The controller's name, as far as the run tells it ("" if unknown)."""
        return self.inputs.get("controller", "")


def _strain_limit_and_thickness() -> tuple[float, float]:
    from mreseat_plant.mre.isolator import default_isolator

    iso = default_isolator()
    return float(iso.max_shear_strain), float(iso.thickness_m)


def run_from_recording(recording: Recording, source: str | Path, *, label: str | None = None,
                       diagnostics: list[DiagnosticEntry] | None = None,
                       topic_counts: dict[str, int] | None = None,
                       lost_states: int = 0) -> RunData:
    """A :class:`RunData` of an already decoded bag (the demo reads its bags once)."""
    limit, thickness_m = _strain_limit_and_thickness()
    entries = tuple(diagnostics or ())
    inputs: dict[str, str] = {}
    for entry in entries:
        if entry.node.endswith("controller") and "controller" in entry.values:
            inputs["controller"] = entry.values["controller"]
        if entry.node.endswith("plant") and "time_mode" in entry.values:
            inputs["time_mode"] = entry.values["time_mode"]
    t = recording.time_s - recording.time_s[0]
    return RunData(
        label=label or Path(source).name, source=str(source), kind="bag",
        fs_hz=recording.fs_hz, time_s=t,
        floor_accel_m_per_s2=recording.floor_accel_m_per_s2,
        seat_accel_m_per_s2=recording.seat_accel_m_per_s2,
        head_accel_m_per_s2=recording.head_accel_m_per_s2,
        command_current_a=recording.command_current_a,
        measured_current_a=np.nan_to_num(recording.coil_current_a, nan=0.0),
        mre_strain=np.abs(recording.mre_deflection_m) / thickness_m,
        mre_strain_limit=limit, inputs=inputs, diagnostics=entries,
        topic_counts=dict(topic_counts or {}), lost_states=int(lost_states))


def _run_from_bag(path: Path, label: str | None) -> RunData:
    info = bag_info(path)
    return run_from_recording(read_recording(path), path, label=label,
                              diagnostics=read_diagnostics(path),
                              topic_counts={name: topic["count"]
                                            for name, topic in info["topics"].items()},
                              lost_states=info["lost_states"])


def run_from_saved(path: str | Path, *, label: str | None = None) -> RunData:
    """A :class:`RunData` of a file written by ``mreseat simulate --save``."""
    from mreseat_plant.simulation.saved import load_saved_run

    saved = load_saved_run(path)
    inputs = {key: str(value) for key, value in saved.inputs.items()
              if key not in ("format",) and value is not None}
    if "controller_name" in saved.inputs:
        inputs["controller"] = str(saved.inputs["controller_name"])
    t = saved.column("time_s")
    return RunData(
        label=label or Path(path).stem, source=str(path), kind="offline", fs_hz=saved.fs_hz,
        time_s=t - t[0], floor_accel_m_per_s2=saved.column("floor_accel_m_per_s2"),
        seat_accel_m_per_s2=saved.column("seat_accel_m_per_s2"),
        head_accel_m_per_s2=saved.column("head_accel_m_per_s2"),
        command_current_a=saved.column("command_current_a"),
        measured_current_a=saved.column("coil_current_a"),
        mre_strain=saved.column("mre_strain"),
        mre_strain_limit=float(saved.inputs["mre_strain_limit"]), inputs=inputs)


def load_run(path: str | Path, *, label: str | None = None) -> RunData:
    """A RUN argument: a bag directory, a bare ``.mcap`` or a saved ``.npz`` run.

    Raises
    ------
    ConfigError
        The path is missing or none of these (the message says what was expected).
    mreseat_core.errors.BagError
        A bag that cannot be read or breaks the topic contract.
    """
    p = Path(path)
    if not p.exists():
        msg = (f"RUN {str(p)!r} does not exist; expected a bag directory, a .mcap file or a "
               "saved run (.npz from `mreseat simulate --save`)")
        raise ConfigError(msg)
    if p.suffix == ".npz":
        return run_from_saved(p, label=label)
    if is_bag_path(p):
        return _run_from_bag(p, label)
    several = p.is_dir() and any(is_bag_path(d) for d in p.iterdir() if d.is_dir())
    msg = (f"RUN {not_a_bag(p)}, or a saved run (.npz from `mreseat simulate --save`)"
           + (f"; RUN... takes several: {str(p / '*')!r}" if several else ""))
    raise ConfigError(msg)
