"""``mreseat sweep``: run a study (occupants x flights x controllers x designs) into one table.

::

    mreseat sweep studies/smoke.yaml --out out/smoke             # every local core
    mreseat sweep studies/population.yaml --out out/pop --workers 2      # Dask LocalCluster
    mreseat sweep studies/population.yaml --out out/pop --scheduler tcp://host:8786
    mreseat sweep studies/population.yaml --out out/pop --resume --report

The study file is validated before anything runs (exit 2 naming the key). Writes
``DIR/results.parquet`` (or ``.csv``), ``DIR/summary.md`` and with ``--report`` the figures
and ``DIR/report.md`` (docs/studies.md).
"""

from __future__ import annotations

import argparse
import sys

from mreseat_core.errors import ParameterError
from mreseat_core.strict_json import strict_json
from mreseat_study.schema import FORMATS, load_study

__all__ = ["command", "register"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``sweep`` subcommand."""
    parser = subparsers.add_parser(
        "sweep", help="run a study over occupants, flights, controllers and designs",
        description=("Run every case of a study file (grid, list or Latin hypercube) and write "
                     "one row per run to DIR/results.parquet, plus DIR/summary.md."))
    parser.add_argument("study", help="study YAML file (e.g. studies/smoke.yaml)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="start a Dask LocalCluster of N worker processes")
    where.add_argument("--scheduler", default=None, metavar="ADDR",
                       help="run on an existing Dask cluster (tcp://HOST:8786)")
    where.add_argument("--processes", type=int, default=None, metavar="N",
                       help="local process pool of N processes (default: every core; 1 = this "
                       "process)")
    parser.add_argument("--batch-size", type=int, default=None, metavar="CASES",
                        help="cases per task (default: about four tasks per worker, <= 16)")
    parser.add_argument("--no-batch", action="store_true",
                        help="run every case alone (default: the cases that can run together "
                        "run on the vectorised batch engine; the same table)")
    parser.add_argument("--resume", action="store_true",
                        help="keep the rows already in DIR and run only the missing cases")
    parser.add_argument("--format", default="parquet", choices=FORMATS,
                        help="table format (default: %(default)s)")
    parser.add_argument("--report", action="store_true",
                        help="also write the figures and DIR/report.md (worst cases with the "
                        "mreseat simulate command that reproduces each)")
    parser.add_argument("--limit", type=int, default=None, metavar="N",
                        help="run at most N of the missing cases, then stop (resumable)")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=command)


def command(args: argparse.Namespace) -> int:
    """Validate the study, run it, print where the results are."""
    for name in ("workers", "processes", "batch_size", "limit"):
        value = getattr(args, name)
        if value is not None and value < (0 if name == "limit" else 1):
            msg = f"--{name.replace('_', '-')}={value!r} is out of range; expected an integer >= 1"
            raise ParameterError(msg)
    # pyarrow (45 MB) is loaded by the sweep only, not by every mreseat command
    from mreseat_study.engine import progress_enabled
    from mreseat_study.sweep import run_study

    study = load_study(args.study)
    if args.workers is not None or args.scheduler is not None:
        executor, workers = "dask", args.workers or 1
    else:
        executor, workers = "pool", args.processes
    outcome = run_study(study, args.out, executor=executor, workers=workers,
                        scheduler=args.scheduler, resume=args.resume, fmt=args.format,
                        batch_size=args.batch_size, progress=progress_enabled(args.json),
                        limit=args.limit, batched=not args.no_batch)
    report = None
    if args.report:
        from mreseat_study.report import write_report

        report = write_report(study, outcome.results_path.parent, outcome.results_path)
    doc = {"study": study.name, "results": str(outcome.results_path),
           "summary": str(outcome.summary_path), "report": str(report) if report else None,
           "cases": outcome.n_cases, "run": outcome.n_run, "kept": outcome.n_kept,
           "failed": outcome.n_failed, "wall_time_s": outcome.wall_time_s,
           "executor": outcome.executor,
           "workers": None if args.scheduler else outcome.workers, "scheduler": args.scheduler,
           "code_version": outcome.code_version}
    if args.json:
        print(strict_json(doc, indent=2))
    else:
        print(f"{study.name}: {outcome.n_cases} cases, {outcome.n_run} run, {outcome.n_kept} "
              f"kept, {outcome.n_failed} failed in {outcome.wall_time_s:.1f} s "
              f"({outcome.executor}, "
              + (f"scheduler {args.scheduler})" if args.scheduler
                 else f"{outcome.workers} worker(s))"))
        print(f"wrote {outcome.results_path} and {outcome.summary_path}"
              + (f" and {report}" if report else ""))
        sys.stdout.write(outcome.summary_path.read_text(encoding="utf-8"))
    return 1 if outcome.n_failed else 0
