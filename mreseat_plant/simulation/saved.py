"""An offline run saved to one file (``mreseat simulate --save RUN.npz``) and read back.

Format (``SAVED_RUN_FORMAT``): one NumPy ``.npz`` archive, readable with
``numpy.load(path, allow_pickle=False)`` and no mreseat, holding

* one 1-D float64 array per time history of :meth:`SimulationResult.columns`, named as
  the CSV columns of ``mreseat simulate --csv`` (units in the names: ``time_s``,
  ``floor_accel_m_per_s2``, ``seat_accel_m_per_s2``, ``head_accel_m_per_s2``,
  ``command_current_a``, ``coil_current_a``, ``mre_strain``, ...), all of one length;
* ``inputs_json``: a 0-d unicode array holding a JSON object of the run's inputs (the
  command line's excitation, controller, duration, rate, seed, discretisation, delay, coil,
  MRE frequency mode), the engine that ran, ``mre_strain_limit`` and
  ``format`` = ``SAVED_RUN_FORMAT``.

No pickled objects: a saved run is data only, safe to open from anyone.
"""

from __future__ import annotations

import json
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ConfigError, SimulationError
from mreseat_plant.simulation.results import SimulationResult

__all__ = ["REQUIRED_COLUMNS", "SAVED_RUN_FORMAT", "SavedRun", "load_saved_run", "save_run"]

SAVED_RUN_FORMAT = "mreseat-saved-run/1"
"""The ``format`` entry of ``inputs_json``; a reader refuses any other."""

REQUIRED_COLUMNS = ("time_s", "floor_accel_m_per_s2", "seat_accel_m_per_s2",
                    "head_accel_m_per_s2", "command_current_a", "coil_current_a", "mre_strain")
"""The time histories a saved run must hold (what ``mreseat report`` reads)."""


@dataclass(frozen=True, slots=True)
class SavedRun:
    """A saved offline run: its time histories by column name and its inputs."""

    path: Path
    columns: dict[str, NDArray[np.float64]]
    inputs: dict[str, Any]

    @property
    def fs_hz(self) -> float:
        """Sample rate [Hz] from the median time step."""
        return float(1.0 / np.median(np.diff(self.columns["time_s"])))

    def column(self, name: str) -> NDArray[np.float64]:
        """One time history (raises :class:`ConfigError` naming the file if absent)."""
        try:
            return self.columns[name]
        except KeyError:
            msg = (f"saved run {str(self.path)!r} has no column {name!r}; it has "
                   f"{sorted(self.columns)}")
            raise ConfigError(msg) from None


def save_run(result: SimulationResult, path: str | Path, inputs: dict[str, Any]) -> Path:
    """Write ``result`` and the run's ``inputs`` (JSON-able values) to ``path`` (``.npz``).

    Raises
    ------
    SimulationError
        The file cannot be written.
    """
    p = Path(path)
    if p.suffix != ".npz":
        p = p.with_name(p.name + ".npz")
    document = {**inputs, "engine": result.engine, "excitation_name": result.excitation,
                "controller_name": result.controller,
                "mre_strain_limit": result.mre_strain_limit, "format": SAVED_RUN_FORMAT}
    arrays: dict[str, Any] = {name: np.asarray(values, dtype=np.float64)
              for name, values in result.columns().items()}
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        arrays["inputs_json"] = np.array(json.dumps(document, allow_nan=False))
        np.savez_compressed(p, allow_pickle=False, **arrays)
    except OSError as err:
        msg = f"cannot write saved run {str(p)!r}: {err.strerror}"
        raise SimulationError(msg) from err
    return p


def _bad(p: Path, problem: str) -> ConfigError:
    return ConfigError(f"{str(p)!r} is not a saved mreseat run ({problem}); expected a .npz "
                       "written by `mreseat simulate --save`")


def load_saved_run(path: str | Path) -> SavedRun:
    """Read a file written by :func:`save_run`.

    Raises
    ------
    ConfigError
        Missing or unreadable file, not an ``.npz`` archive, another ``format``, a missing
        required column, columns of different lengths, non-finite time or acceleration.
    """
    p = Path(path)
    if not p.is_file():
        kind = "a directory" if p.is_dir() else "missing"
        raise _bad(p, f"the path is {kind}")
    try:
        with np.load(p, allow_pickle=False) as archive:
            data = {name: archive[name] for name in archive.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        raise _bad(p, f"cannot read it as .npz: {err}") from err
    if "inputs_json" not in data:
        raise _bad(p, "no inputs_json entry")
    try:
        inputs = json.loads(str(data.pop("inputs_json")))
    except json.JSONDecodeError as err:
        raise _bad(p, f"inputs_json is not JSON: {err}") from err
    if not isinstance(inputs, dict) or inputs.get("format") != SAVED_RUN_FORMAT:
        got = inputs.get("format") if isinstance(inputs, dict) else inputs
        raise _bad(p, f"format {got!r}, expected {SAVED_RUN_FORMAT!r}")
    columns: dict[str, NDArray[np.float64]] = {}
    for name, values in data.items():
        if values.ndim != 1 or values.dtype.kind not in "fiu":
            raise _bad(p, f"column {name!r} is not a 1-D numeric array")
        columns[name] = values.astype(np.float64)
    missing = [name for name in REQUIRED_COLUMNS if name not in columns]
    if missing:
        raise _bad(p, f"missing columns {missing}")
    lengths = {values.size for values in columns.values()}
    if len(lengths) != 1 or min(lengths) < 2:
        raise _bad(p, f"columns of lengths {sorted(lengths)}; expected one length >= 2")
    for name in REQUIRED_COLUMNS:
        if not np.isfinite(columns[name]).all():
            raise _bad(p, f"column {name!r} holds NaN or inf")
    if not (np.diff(columns["time_s"]) > 0).all():
        raise _bad(p, "time_s is not increasing")
    limit = inputs.get("mre_strain_limit")
    if not isinstance(limit, float | int) or not math.isfinite(limit) or limit <= 0:
        raise _bad(p, f"mre_strain_limit {limit!r}, expected a positive number")
    return SavedRun(p, columns, inputs)
