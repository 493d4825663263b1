"""A CSV acceleration record read in chunks (``mreseat iso2631 evaluate --stream``).

Two passes over the file, each holding one chunk: the first reads the time column only and
finds the sample rate exactly as :func:`~mreseat_iso2631.sources.sample_rate_from_time` does on
the whole column (mean step from the first and last time, every step within 0.1 % of it);
the second yields the acceleration column in chunks of ``chunk_samples``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_positive
from mreseat_iso2631.sources import TIME_COLUMNS

__all__ = ["CsvStream", "open_csv_stream"]

UNIFORM_RTOL = 1e-3
"""As :mod:`mreseat_iso2631.sources`: each step within 0.1 % of the mean."""


@dataclass(frozen=True)
class CsvStream:
    """A CSV record's rate, length and a way to read it again in chunks."""

    path: Path
    column: str
    column_index: int
    fs_hz: float
    n_samples: int
    source: str

    def chunks(self, chunk_samples: int = 65_536) -> Iterator[NDArray[np.float64]]:
        """The acceleration column [m/s^2] in chunks (the file is read once more)."""
        size = int(chunk_samples)
        buffer = np.empty(size)
        fill = 0
        for number, row in _rows(self.path):
            buffer[fill] = _number(row, self.column_index, self.column, self.path, number)
            fill += 1
            if fill == size:
                yield buffer.copy()
                fill = 0
        if fill:
            yield buffer[:fill].copy()


def _rows(path: Path) -> Iterator[tuple[int, list[str]]]:
    """(line number, cells) of the data rows (after the header; comments skipped)."""
    with path.open(newline="") as handle:
        header_seen = False
        for number, line in enumerate(handle, start=1):
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            if not header_seen:
                header_seen = True
                continue
            yield number, next(csv.reader([line]))


def _number(row: list[str], index: int, name: str, path: Path, line: int) -> float:
    try:
        return float(row[index])
    except (ValueError, IndexError):
        cell = row[index] if index < len(row) else "<missing>"
        msg = f"{str(path)!r} line {line}, column {name!r}: {cell!r} is not a number"
        raise ParameterError(msg) from None


def _header(path: Path) -> list[str]:
    try:
        with path.open(newline="") as handle:
            for line in handle:
                if line.strip() and not line.lstrip().startswith("#"):
                    return [name.strip() for name in next(csv.reader([line]))]
    except OSError as err:
        msg = f"cannot read CSV file {str(path)!r}: {err.strerror}"
        raise ParameterError(msg) from err
    msg = f"CSV file {str(path)!r} has no header; expected a header and samples"
    raise ParameterError(msg)


def open_csv_stream(path: str | Path, *, column: str | None = None, fs_hz: float | None = None,
                    time_column: str | None = None) -> CsvStream:
    """Check a CSV record and find its rate in one pass (see the module docstring)."""
    file = Path(path)
    header = _header(file)
    if time_column is not None and time_column not in header:
        msg = f"time_column={time_column!r} is not in {str(file)!r}; columns are {header}"
        raise ParameterError(msg)
    time_name = time_column or next((n for n in TIME_COLUMNS if n in header), None)
    if column is None:
        candidates = [n for n in header if n != time_name]
        if len(candidates) != 1:
            msg = f"{str(file)!r} has columns {', '.join(header)}; pass --column"
            raise ParameterError(msg)
        column = candidates[0]
    if column not in header:
        msg = f"column={column!r} is not in {str(file)!r}; columns are {', '.join(header)}"
        raise ParameterError(msg)
    n = 0
    first = last = previous = math.nan
    low, high = math.inf, -math.inf
    t_index = header.index(time_name) if time_name is not None else -1
    for number, row in _rows(file):
        n += 1
        if t_index >= 0 and fs_hz is None:
            t = _number(row, t_index, str(time_name), file, number)
            if n == 1:
                first = t
            else:
                step = t - previous
                low, high = min(low, step), max(high, step)
            previous = last = t
    if n < 2:
        msg = f"CSV file {str(file)!r} has {n} data rows; expected at least 2"
        raise ParameterError(msg)
    if fs_hz is not None:
        fs = require_positive("fs_hz", fs_hz, "Hz")
    elif time_name is None:
        msg = f"{str(file)!r} has no time column ({', '.join(TIME_COLUMNS)}); pass --fs"
        raise ParameterError(msg)
    else:
        mean = (last - first) / (n - 1)
        if mean <= 0.0 or low <= 0.0:
            msg = f"time column of {str(file)!r} is not strictly increasing"
            raise ParameterError(msg)
        worst = max(abs(high - mean), abs(low - mean)) / mean
        if worst > UNIFORM_RTOL:
            msg = (f"time column of {str(file)!r} is not uniformly sampled (step deviates by "
                   f"{100 * worst:.3g} % from the mean {mean:g} s); expected <= 0.1 %")
            raise ParameterError(msg)
        fs = 1.0 / mean
    return CsvStream(file, column, header.index(column), fs, n, f"{file}:{column}")
