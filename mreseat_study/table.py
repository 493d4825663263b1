"""The results table: its columns, part files written as tasks finish, compaction, resume.

Rows reach the disk as each task's batch finishes: one Parquet (or CSV) *part file* per
batch in ``DIR/parts/``, written to a temporary name and renamed (atomic on POSIX), so an
interrupted study loses at most the batches in flight. At the end the parts (and the
previous ``results.*`` of a resumed study) are compacted into ``DIR/results.parquet``
(or ``results.csv``), one row per case in study order, and the parts are removed.
``--resume`` reads whatever is there (results and parts) and reruns only the cases that have
no ``ok`` row.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from mreseat_core.errors import ConfigError
from mreseat_study.run_case import METRIC_COLUMNS
from mreseat_study.schema import FORMATS, PARAMETERS

__all__ = ["FORMATS", "TIMING_COLUMNS", "compact", "read_rows", "results_path", "schema",
           "write_part"]

TIMING_COLUMNS = ("run_time_s",)
"""Columns that depend on where and when a case ran (left out of the bit-for-bit checks)."""


def schema() -> pa.Schema:
    """The Arrow schema of a results table (every column, in order)."""
    fields: list[pa.Field] = [pa.field("case_index", pa.int64()), pa.field("case_id", pa.string())]
    for name, spec in PARAMETERS.items():
        kind = {"float": pa.float64(), "int": pa.int64()}.get(spec.kind, pa.string())
        fields.append(pa.field(name, kind))
    fields += [pa.field("controller_options", pa.string()),
               pa.field("controller_name", pa.string()), pa.field("engine", pa.string()),
               pa.field("status", pa.string()), pa.field("error", pa.string()),
               pa.field("attempts", pa.int64())]
    fields += [pa.field(name, pa.float64()) for name in METRIC_COLUMNS]
    fields += [pa.field("comfort", pa.string()), pa.field("run_time_s", pa.float64()),
               pa.field("code_version", pa.string()), pa.field("input_sha256", pa.string()),
               pa.field("study_sha256", pa.string())]
    return pa.schema(fields)


def _table(rows: Sequence[dict[str, object]]) -> pa.Table:
    sch = schema()
    columns = {}
    for f in sch:
        values = [row.get(f.name) for row in rows]
        if pa.types.is_floating(f.type):
            values = [None if v is None or (isinstance(v, float) and math.isnan(v)) else v
                      for v in values]
        columns[f.name] = pa.array(values, type=f.type)
    return pa.table(columns, schema=sch)


def _cell(value: object) -> object:
    """A CSV cell: empty for None and NaN, ``repr`` of a float (it reads back exactly)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return repr(value) if isinstance(value, float) else value


def _write_csv(rows: Sequence[dict[str, object]], path: Path) -> None:
    names = schema().names
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(names)
        for row in rows:
            writer.writerow([_cell(row.get(n)) for n in names])


def _read_csv(path: Path) -> list[dict[str, object]]:
    sch = schema()
    kinds = {f.name: f.type for f in sch}
    rows = []
    with path.open(newline="", encoding="utf-8") as handle:
        for raw in csv.DictReader(handle):
            row: dict[str, object] = {}
            for name, text in raw.items():
                kind = kinds.get(name)
                if kind is None:
                    continue
                if text == "":
                    row[name] = None if kind != pa.string() else ""
                elif pa.types.is_floating(kind):
                    row[name] = float(text)
                elif pa.types.is_integer(kind):
                    row[name] = int(text)
                else:
                    row[name] = text
            rows.append(row)
    return rows


def _atomic_write(rows: Sequence[dict[str, object]], path: Path, fmt: str) -> Path:
    tmp = path.with_name(f".{path.name}.tmp")
    if fmt == "parquet":
        pq.write_table(_table(rows), tmp)
    else:
        _write_csv(rows, tmp)
    os.replace(tmp, path)
    return path


def results_path(out_dir: Path, fmt: str) -> Path:
    """``DIR/results.parquet`` or ``DIR/results.csv``."""
    return out_dir / f"results.{fmt}"


def write_part(out_dir: Path, rows: Sequence[dict[str, object]], fmt: str) -> Path:
    """One finished batch as a part file ``DIR/parts/part-<first case>-<pid>.<fmt>``."""
    parts = out_dir / "parts"
    parts.mkdir(parents=True, exist_ok=True)
    first = min(int(r["case_index"]) for r in rows)  # type: ignore[call-overload]
    return _atomic_write(rows, parts / f"part-{first:08d}-{os.getpid()}.{fmt}", fmt)


def _read(path: Path) -> list[dict[str, object]]:
    try:
        if path.suffix == ".csv":
            return _read_csv(path)
        rows: list[dict[str, object]] = pq.read_table(path).to_pylist()
        return rows
    except (OSError, pa.ArrowException, ValueError) as err:
        msg = f"cannot read results part {str(path)!r}: {err}"
        raise ConfigError(msg) from err


def read_rows(out_dir: Path) -> list[dict[str, object]]:
    """Every row written in ``out_dir`` (results and parts), the last per case, ``ok`` first."""
    files: list[Path] = []
    for fmt in FORMATS:
        if results_path(out_dir, fmt).is_file():
            files.append(results_path(out_dir, fmt))
    parts = out_dir / "parts"
    if parts.is_dir():
        files += sorted(p for p in parts.iterdir()
                        if p.suffix in (".parquet", ".csv") and not p.name.startswith("."))
    best: dict[str, dict[str, object]] = {}
    for file in files:
        for row in _read(file):
            key = str(row["case_id"])
            if key not in best or best[key].get("status") != "ok":
                best[key] = row
    return list(best.values())


def compact(out_dir: Path, rows: Iterable[dict[str, object]], fmt: str) -> Path:
    """Write the final table (rows in ``case_index`` order) and remove the part files."""
    ordered = sorted(rows, key=lambda r: int(r["case_index"]))  # type: ignore[call-overload]
    path = _atomic_write(ordered, results_path(out_dir, fmt), fmt)
    other = results_path(out_dir, "csv" if fmt == "parquet" else "parquet")
    if other.is_file():
        other.unlink()
    parts = out_dir / "parts"
    if parts.is_dir():
        for p in parts.iterdir():
            p.unlink()
        parts.rmdir()
    return path
