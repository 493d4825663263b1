"""The controller evaluation of ``mreseat compare-thesis --controllers`` for a few controllers.

    .venv/bin/python bench/evaluate_subset.py imitation clipped-optimal [--cases all]
        [--seeds 10] [--limit-seeds 3] [--jobs 2] [--json] [--markdown FILE]

The same cases, runs, statistics and table as the full evaluation
(:mod:`mreseat_control.evaluation`), restricted to the named rows of
:data:`~mreseat_control.evaluation.controllers.EVALUATED_CONTROLLERS`; passive 0 A (every
reduction's reference) and the limit (every share's reference; cached on disk) are always
run. Without the bound the B shares are empty. For a new controller this costs minutes
where the full evaluation costs 19.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tqdm import tqdm

from mreseat_control.evaluation.cases import CASE_SETS, evaluation_cases
from mreseat_control.evaluation.controllers import EVALUATED_CONTROLLERS, LIMIT, PASSIVE
from mreseat_control.evaluation.run import EvaluationTask, evaluation_tasks, run_evaluation
from mreseat_control.evaluation.summary import evaluation_rows
from mreseat_control.evaluation.table import format_evaluation_tables
from mreseat_core.strict_json import strict_json


def main(argv: list[str] | None = None) -> int:
    """Run the restricted evaluation; print its tables (or its rows with ``--json``)."""
    names = [c.name for c in EVALUATED_CONTROLLERS]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("controllers", nargs="+", choices=names, metavar="NAME",
                        help=f"rows to run, of {names}")
    parser.add_argument("--cases", choices=CASE_SETS, default="all")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--limit-seeds", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--markdown", metavar="FILE")
    args = parser.parse_args(argv)
    wanted = {PASSIVE, LIMIT, *args.controllers}
    controllers = tuple(c for c in EVALUATED_CONTROLLERS if c.name in wanted)
    cases = evaluation_cases(args.cases, args.seeds)
    n_tasks = len(evaluation_tasks(cases, limit_seeds=args.limit_seeds,
                                   controllers=controllers))
    start = time.perf_counter()
    with tqdm(total=n_tasks, desc="controllers", file=sys.stderr,
              disable=True if args.json else None) as bar:
        def progress(task: EvaluationTask) -> None:
            bar.set_postfix_str(f"{task.case.name} / seed {task.seed}")
            bar.update(1)

        runs = run_evaluation(cases, limit_seeds=args.limit_seeds, jobs=args.jobs,
                              controllers=controllers, progress=progress)
    elapsed = time.perf_counter() - start
    rows = evaluation_rows(cases, controllers, runs)
    text = format_evaluation_tables(rows)
    if args.markdown:
        Path(args.markdown).parent.mkdir(parents=True, exist_ok=True)
        Path(args.markdown).write_text(
            text + f"\n\n`bench/evaluate_subset.py {' '.join(args.controllers)} --cases "
            f"{args.cases} --seeds {args.seeds} --limit-seeds {args.limit_seeds}`: "
            f"{elapsed:.0f} s with {args.jobs} worker(s).\n", encoding="utf-8")
    if args.json:
        sys.stdout.write(strict_json(rows) + "\n")
    else:
        sys.stdout.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
