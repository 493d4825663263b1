"""Sampled acceleration records for evaluation, kept apart from the evaluation itself.

A reader turns some input (a CSV file here; a bag topic can be added by another reader
returning the same :class:`SampledSignal`) into uniformly sampled acceleration and its
sample rate; :func:`mreseat_iso2631.evaluation.evaluate` then works on the arrays.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_positive

__all__ = ["TIME_COLUMNS", "SampledSignal", "read_csv_signal", "sample_rate_from_time"]

#: Column names recognised as the time axis [s] when no ``time_column`` is given.
TIME_COLUMNS: tuple[str, ...] = ("time_s", "t_s", "time", "t")

# Relative tolerance on the sample spacing for a time column to count as uniform.
_UNIFORM_RTOL = 1e-3


@dataclass(frozen=True, slots=True)
class SampledSignal:
    """Uniformly sampled acceleration.

    Attributes
    ----------
    accel_m_per_s2 : ndarray, shape (n,)
        Samples [m/s^2].
    fs_hz : float
        Sample rate [Hz].
    source : str
        Where the samples came from (e.g. ``"run.csv:accel_m_per_s2"``).
    """

    accel_m_per_s2: NDArray[np.float64]
    fs_hz: float
    source: str

    def __post_init__(self) -> None:
        require_finite_array("accel_m_per_s2", self.accel_m_per_s2)
        require_positive("fs_hz", self.fs_hz, "Hz")


def sample_rate_from_time(time_s: NDArray[np.float64]) -> float:
    """Sample rate [Hz] of a uniformly spaced, increasing time axis [s]."""
    time = require_finite_array("time_s", time_s)
    if time.size < 2:
        msg = f"time column has {time.size} samples; expected at least 2 to infer fs_hz"
        raise ParameterError(msg)
    dt = np.diff(time)
    dt_mean = float((time[-1] - time[0]) / (time.size - 1))
    if dt_mean <= 0.0 or np.any(dt <= 0.0):
        index = int(np.flatnonzero(dt <= 0.0)[0]) if np.any(dt <= 0.0) else 0
        msg = (f"time column is not strictly increasing (step {float(dt[index])!r} s after sample "
               f"{index}); expected increasing times [s]")
        raise ParameterError(msg)
    worst = float(np.max(np.abs(dt - dt_mean)) / dt_mean)
    if worst > _UNIFORM_RTOL:
        msg = (f"time column is not uniformly sampled (step deviates by {100 * worst:.3g} % "
               f"from the mean {dt_mean:g} s); expected a deviation <= {100 * _UNIFORM_RTOL:g} "
               "% (resample first or pass fs_hz)")
        raise ParameterError(msg)
    return 1.0 / dt_mean


def read_csv_signal(path: str | Path, *, column: str | None = None, fs_hz: float | None = None,
                    time_column: str | None = None) -> SampledSignal:
    """Read one acceleration column [m/s^2] of a CSV file with a header row.

    Parameters
    ----------
    path : str or Path
        Comma-separated file; the first non-comment line (``#`` starts a comment) is the
        header.
    column : str, optional
        Acceleration column; default the only column that is not a time column.
    fs_hz : float, optional
        Sample rate [Hz]; default inferred from the time column (``time_column`` or the first
        of :data:`TIME_COLUMNS` present), which must be uniform within 0.1 %.
    time_column : str, optional
        Name of the time column [s].

    Raises
    ------
    ParameterError
        Missing file or column, non-numeric cells, no way to know the sample rate.
    """
    file_path = Path(path)
    try:
        with file_path.open(newline="") as handle:
            lines = [line for line in handle if line.strip() and not line.lstrip().startswith("#")]
    except OSError as err:
        msg = f"cannot read CSV file {str(file_path)!r}: {err.strerror}"
        raise ParameterError(msg) from err
    rows = list(csv.reader(lines))
    if len(rows) < 2:
        msg = f"CSV file {str(file_path)!r} has no data rows; expected a header and samples"
        raise ParameterError(msg)
    header = [name.strip() for name in rows[0]]
    if time_column is not None and time_column not in header:
        msg = (f"time_column={time_column!r} is not in {str(file_path)!r}; columns are "
               f"{', '.join(header)}")
        raise ParameterError(msg)
    time_name = time_column or next((name for name in TIME_COLUMNS if name in header), None)
    if column is None:
        candidates = [name for name in header if name != time_name]
        if len(candidates) != 1:
            msg = (f"{str(file_path)!r} has columns {', '.join(header)}; pass column= (--column)"
                   " to choose the acceleration column")
            raise ParameterError(msg)
        column = candidates[0]
    if column not in header:
        msg = f"column={column!r} is not in {str(file_path)!r}; columns are {', '.join(header)}"
        raise ParameterError(msg)

    def values(name: str) -> NDArray[np.float64]:
        index = header.index(name)
        out = np.empty(len(rows) - 1)
        for i, row in enumerate(rows[1:]):
            try:
                out[i] = float(row[index])
            except (ValueError, IndexError):
                cell = row[index] if index < len(row) else "<missing>"
                msg = (f"{str(file_path)!r} row {i + 2}, column {name!r}: {cell!r} is not a "
                       "number")
                raise ParameterError(msg) from None
        return out

    accel = values(column)
    if fs_hz is not None:
        fs = require_positive("fs_hz", fs_hz, "Hz")
    elif time_name is not None:
        fs = sample_rate_from_time(values(time_name))
    else:
        msg = (f"{str(file_path)!r} has no time column ({', '.join(TIME_COLUMNS)}); pass fs_hz "
               "(--fs) or time_column (--time-column)")
        raise ParameterError(msg)
    if not math.isfinite(fs):
        msg = f"inferred fs_hz={fs!r} is not finite"
        raise ParameterError(msg)
    return SampledSignal(accel_m_per_s2=accel, fs_hz=fs, source=f"{file_path}:{column}")
