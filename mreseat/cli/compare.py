"""``mreseat compare-thesis``: thesis Tables 5.3/5.4 reproduced side by side (ch. 5).

::

    mreseat compare-thesis                       # thesis layout + comparison rows
    mreseat compare-thesis --json                # the rows as one JSON list
    mreseat compare-thesis --figures out/figures # also the section 5.6 figures (PNG)
    mreseat compare-thesis --controllers         # every controller, tuning + held-out cases
    mreseat compare-thesis --controllers --cases tuning --seeds 3 --limit-seeds 1   # quick
"""

from __future__ import annotations

import argparse
import sys

from tqdm import tqdm

from mreseat_control.evaluation.cases import CASE_SETS
from mreseat_core.comparison import write_rows
from mreseat_core.errors import ParameterError
from mreseat_core.strict_json import strict_json

__all__ = ["command", "register"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``compare-thesis`` subcommand."""
    parser = subparsers.add_parser(
        "compare-thesis",
        help="reproduce thesis Tables 5.3/5.4 (PSO-FNN, on-off, passive) side by side",
        description=(
            "Simulate the PSO-FNN, on-off skyhook and passive (0 A) seats under harmonics + "
            "noise (Table 5.3) and the bump of Eq. 5-52 (Table 5.4) and print the Wk-weighted "
            "rms head acceleration and the reduction against passive beside the thesis's "
            "numbers. Readings: docs/controllers.md."))
    parser.add_argument("--json", action="store_true",
                        help="print the comparison rows as one JSON list")
    parser.add_argument("--figures", metavar="DIR", default=None,
                        help="write the section 5.6 figures (PNG) to DIR")
    parser.add_argument("--seed", type=int, default=0, metavar="N",
                        help="noise seed (default: %(default)s)")
    parser.add_argument("--params", metavar="FILE", default=None,
                        help="PSO-FNN parameter file (default: the packaged trained file)")
    parser.add_argument("--controllers", action="store_true",
                        help=("instead of Tables 5.3/5.4: evaluate every controller on the "
                              "tuning and held-out cases over several seeds against passive "
                              "0 A and the offline limit (slow: tens of minutes with the "
                              "defaults; see --seeds, --limit-seeds, --cases)"))
    parser.add_argument("--seeds", type=int, default=10, metavar="N",
                        help="with --controllers: seeds per random case, 1-10 "
                             "(default: %(default)s)")
    parser.add_argument("--limit-seeds", type=int, default=3, metavar="N",
                        help="with --controllers: seeds per random case on which the costly "
                             "offline limit and bound run (default: %(default)s)")
    parser.add_argument("--cases", choices=CASE_SETS, default="all",
                        help="with --controllers: which cases (default: %(default)s)")
    parser.add_argument("--jobs", type=int, default=None, metavar="N",
                        help="with --controllers: worker processes (default: min(2, CPUs))")
    parser.add_argument("--markdown", metavar="FILE", default=None,
                        help="with --controllers, also write the tables as markdown")
    parser.add_argument("--only", action="append", default=None, metavar="NAME",
                        help="with --controllers: run only this row (repeatable; passive 0 A "
                             "and the limit, the references of every reduction and share, "
                             "always run; without the bound its shares B are empty)")
    parser.set_defaults(func=command)


def command(args: argparse.Namespace) -> int:
    """Print Tables 5.3/5.4, or with ``--controllers`` the controller evaluation."""
    if args.controllers:
        return _evaluate(args)
    from mreseat_control.psofnn.parameters import load_parameters
    from mreseat_control.thesis_tables import (
        format_thesis_layout,
        reproduce_tables_5_3_5_4,
        run_thesis_cases,
    )

    params = load_parameters(args.params)
    runs = {}
    for table in tqdm(("5.3", "5.4"), desc="Tables 5.3/5.4", file=sys.stderr, disable=None):
        runs[table] = run_thesis_cases(table, seed=args.seed, parameters=params)
    rows = reproduce_tables_5_3_5_4(seed=args.seed, parameters=params, runs=runs)
    if args.figures:
        from mreseat_control.thesis_figures import write_section_5_6_figures

        paths = write_section_5_6_figures(args.figures, seed=args.seed, parameters=params)
        print(f"wrote {len(paths)} figures to {args.figures}", file=sys.stderr)
    if not args.json:
        sys.stdout.write(format_thesis_layout(rows) + "\n")
    write_rows(rows, as_json=args.json, stream=sys.stdout)
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    """``--controllers``: every controller on the tuning and held-out cases (issue 13)."""
    import os
    import time
    from pathlib import Path

    from mreseat_control.evaluation.cases import evaluation_cases
    from mreseat_control.evaluation.controllers import (
        PASSIVE,
        limit_reference,
        selected_controllers,
    )
    from mreseat_control.evaluation.run import EvaluationTask, evaluation_tasks, run_evaluation
    from mreseat_control.evaluation.summary import evaluation_rows
    from mreseat_control.evaluation.table import format_evaluation_tables

    if args.params is not None:
        msg = "--params applies to Tables 5.3/5.4; --controllers runs the packaged PSO-FNN"
        raise ParameterError(msg)
    if not 1 <= args.seeds <= 10:
        msg = f"--seeds={args.seeds!r} is out of range; expected 1-10 seeds per random case"
        raise ParameterError(msg)
    if not 1 <= args.limit_seeds <= args.seeds:
        msg = (f"--limit-seeds={args.limit_seeds!r} is out of range; expected 1 to --seeds "
               f"({args.seeds})")
        raise ParameterError(msg)
    jobs = args.jobs if args.jobs is not None else min(2, os.cpu_count() or 1)
    if jobs < 1:
        msg = f"--jobs={jobs!r} is out of range; expected >= 1 worker process"
        raise ParameterError(msg)
    cases = evaluation_cases(args.cases, args.seeds)
    controllers = selected_controllers()
    only = ""
    if args.only:
        names = [c.name for c in controllers]
        unknown = [name for name in args.only if name not in names]
        if unknown:
            msg = f"--only {unknown[0]!r} is not an evaluated controller; expected one of {names}"
            raise ParameterError(msg)
        wanted = {PASSIVE, limit_reference(), *args.only}
        controllers = tuple(c for c in controllers if c.name in wanted)
        only = "".join(f" --only {name}" for name in args.only)
    n_tasks = len(evaluation_tasks(cases, limit_seeds=args.limit_seeds,
                                   controllers=controllers))
    start = time.perf_counter()
    with tqdm(total=n_tasks, desc="controllers", file=sys.stderr,
              disable=True if args.json else None) as bar:
        def progress(task: EvaluationTask) -> None:
            bar.set_postfix_str(f"{task.case.name} / seed {task.seed}")
            bar.update(1)

        runs = run_evaluation(cases, limit_seeds=args.limit_seeds, jobs=jobs,
                              controllers=controllers, progress=progress)
    elapsed = time.perf_counter() - start
    rows = evaluation_rows(cases, controllers, runs)
    limit = limit_reference()
    command_line = (f"mreseat compare-thesis --controllers --cases {args.cases} --seeds "
                    f"{args.seeds} --limit-seeds {args.limit_seeds}{only}")
    if args.markdown:
        Path(args.markdown).parent.mkdir(parents=True, exist_ok=True)
        Path(args.markdown).write_text(
            format_evaluation_tables(rows) + f"\n\n`{command_line}`: {elapsed:.0f} s with "
            f"{jobs} worker(s).\n", encoding="utf-8")
        print(f"wrote {args.markdown}", file=sys.stderr)
    if args.figures:
        from mreseat_control.evaluation.figures import write_evaluation_figures

        paths = write_evaluation_figures(rows, args.figures)
        print(f"wrote {len(paths)} figures to {args.figures}", file=sys.stderr)
    if args.json:
        sys.stdout.write(strict_json(rows) + "\n")
        return 0
    sys.stdout.write(format_evaluation_tables(rows) + "\n")
    if limit != "limit":
        print("note: no controller named 'limit' is registered; the 50-segment bound stands in "
              "for the limit", file=sys.stderr)
    print(f"{command_line}: {len(runs)} runs in {elapsed:.0f} s ({jobs} worker(s))",
          file=sys.stderr)
    return 0
