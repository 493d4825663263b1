"""``run_study``: a validated study run into ``DIR/results.parquet`` and ``DIR/summary.md``.

``DIR/study.json`` records the study's SHA-256 and name when a study starts in ``DIR``; a
later run into the same ``DIR`` must resume the same study (``resume=True``) or the call
fails before anything runs (a directory of results is never mixed with another study's).
The code version of every row is ``git describe --always --dirty`` of the source tree when
it is a git checkout, else the installed package version.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from mreseat_core.errors import ConfigError, ParameterError
from mreseat_study.cases import Case, generate_cases
from mreseat_study.engine import (
    default_batch_size,
    eta_text,
    local_cores,
    make_batches,
    run_batches,
)
from mreseat_study.schema import Study
from mreseat_study.summary import write_summary
from mreseat_study.table import FORMATS, compact, read_rows, write_part

__all__ = ["SweepOutcome", "code_version", "run_study"]


def code_version() -> str:
    """``git describe --always --dirty`` of the source tree, else ``mreseat <version>``."""
    root = Path(__file__).resolve().parents[1]
    if (root / ".git").exists():
        try:
            out = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty"],
                                 capture_output=True, text=True, timeout=10, check=True)
            return f"git {out.stdout.strip()}"
        except (OSError, subprocess.SubprocessError):
            pass
    try:
        return f"mreseat {metadata.version('mreseat')}"
    except metadata.PackageNotFoundError:
        return "mreseat unknown"


@dataclass(frozen=True)
class SweepOutcome:
    """What :func:`run_study` did."""

    results_path: Path
    summary_path: Path
    n_cases: int
    n_run: int
    n_kept: int
    n_failed: int
    wall_time_s: float
    executor: str
    workers: int
    code_version: str


def _manifest(out_dir: Path, study: Study, resume: bool) -> None:
    path = out_dir / "study.json"
    doc = {"name": study.name, "study_sha256": study.source_sha256,
           "path": str(study.path) if study.path else None}
    if path.is_file():
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as err:
            msg = f"{path} is not readable JSON: {err}"
            raise ConfigError(msg) from err
        if old.get("study_sha256") != study.source_sha256:
            msg = (f"--out {str(out_dir)!r} holds results of another study ({old.get('name')!r},"
                   f" sha256 {str(old.get('study_sha256'))[:12]}); expected an empty directory "
                   "or the same study file")
            raise ConfigError(msg)
        has_rows = any((out_dir / f"results.{f}").is_file() for f in FORMATS) or (
            out_dir / "parts").is_dir()
        if not resume and has_rows:
            msg = (f"--out {str(out_dir)!r} already holds results of this study; pass --resume "
                   "to keep them and run the rest, or choose another directory")
            raise ConfigError(msg)
    out_dir.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")


def run_study(study: Study, out_dir: str | Path, *, executor: str = "pool",
              workers: int | None = None, scheduler: str | None = None, resume: bool = False,
              fmt: str = "parquet", batch_size: int | None = None, progress: bool = False,
              limit: int | None = None, batched: bool = True) -> SweepOutcome:
    """Run ``study`` into ``out_dir`` (see the module docstring and :mod:`.engine`).

    ``limit`` runs at most that many of the missing cases (then stops, resumable).
    ``batched``: the cases that can run together run on the vectorised batch engine
    (:mod:`mreseat_study.batched`, the same rows); False: every case alone.
    """
    if fmt not in FORMATS:
        msg = f"format={fmt!r} is unknown; expected one of {FORMATS}"
        raise ParameterError(msg)
    out = Path(out_dir)
    started = time.monotonic()
    cases = generate_cases(study)
    _manifest(out, study, resume)
    kept = {str(r["case_id"]): r for r in read_rows(out) if r.get("status") == "ok"}
    valid = {c.case_id for c in cases}
    kept = {k: r for k, r in kept.items() if k in valid}
    todo: list[Case] = [c for c in cases if c.case_id not in kept]
    if limit is not None:
        todo = todo[:max(0, int(limit))]
    n_workers = workers or local_cores()
    if executor == "pool" and n_workers == 1:
        executor = "serial"
    version = code_version()
    size = batch_size or default_batch_size(len(todo), n_workers)
    batches = make_batches(todo, size, batched=batched, workers=n_workers)
    bar = None
    if progress and todo:
        from tqdm import tqdm

        tqdm.monitor_interval = 0  # no monitor thread: the pool and Dask workers are forked
        bar = tqdm(total=len(todo), file=sys.stderr, desc=f"sweep {study.name}", unit="run",
                   mininterval=0.5)
    done = [0]
    new_rows: list[dict[str, object]] = []

    def on_rows(rows: list[dict[str, object]]) -> None:
        write_part(out, rows, fmt)
        new_rows.extend(rows)
        done[0] += len(rows)
        if bar is not None:
            bar.update(len(rows))
            bar.set_postfix_str(f"ends ~{eta_text(done[0], len(todo), started)}")

    try:
        run_batches(batches, executor=executor, workers=n_workers, version=version,
                    study_sha256=study.source_sha256, scheduler=scheduler, on_rows=on_rows,
                    batched=batched)
    finally:
        if bar is not None:
            bar.close()
    rows = [*kept.values(), *new_rows]
    by_id: dict[str, dict[str, object]] = {}
    for row in rows:
        by_id[str(row["case_id"])] = row
    final = list(by_id.values())
    path = compact(out, final, fmt)
    wall = time.monotonic() - started
    summary = write_summary(out / "summary.md", study, final, n_cases=len(cases),
                            wall_time_s=wall, executor=executor, workers=n_workers,
                            code_version=version)
    return SweepOutcome(results_path=path, summary_path=summary, n_cases=len(cases),
                        n_run=len(new_rows), n_kept=len(kept),
                        n_failed=sum(1 for r in final if r.get("status") != "ok"),
                        wall_time_s=wall, executor=executor, workers=n_workers,
                        code_version=version)
