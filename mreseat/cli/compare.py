"""``mreseat compare-thesis``: thesis Tables 5.3/5.4 reproduced side by side (ch. 5).

::

    mreseat compare-thesis                       # thesis layout + comparison rows
    mreseat compare-thesis --json                # the rows as one JSON list
    mreseat compare-thesis --figures out/figures # also the section 5.6 figures (PNG)
    mreseat compare-thesis --controllers         # also every controller vs passive and bound
"""

from __future__ import annotations

import argparse
import sys

from tqdm import tqdm

from mreseat_core.comparison import write_rows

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
                        help=("also run every controller on every excitation against passive "
                              "0 A and the offline bound (slow: about a minute)"))
    parser.add_argument("--markdown", metavar="FILE", default=None,
                        help="with --controllers, also write the comparison as a markdown table")
    parser.set_defaults(func=command)


def command(args: argparse.Namespace) -> int:
    """Print Tables 5.3/5.4 (and optionally the controller comparison)."""
    from pathlib import Path

    from mreseat_control.psofnn.parameters import load_parameters
    from mreseat_control.thesis_tables import (
        comparison_rows,
        format_comparison_table,
        format_thesis_layout,
        reproduce_tables_5_3_5_4,
        run_controller_comparison,
        run_thesis_cases,
    )

    params = load_parameters(args.params)
    runs = {}
    for table in tqdm(("5.3", "5.4"), desc="Tables 5.3/5.4", file=sys.stderr, disable=None):
        runs[table] = run_thesis_cases(table, seed=args.seed, parameters=params)
    rows = reproduce_tables_5_3_5_4(seed=args.seed, parameters=params, runs=runs)
    if args.controllers:
        bar = tqdm(total=50, desc="controllers", file=sys.stderr, disable=None)

        def progress(label: str) -> None:
            bar.set_postfix_str(label)
            bar.update(1)

        comparison = run_controller_comparison(seed=args.seed, parameters=params,
                                               progress=progress)
        bar.close()
        rows = rows + comparison_rows(comparison)
        if args.markdown:
            Path(args.markdown).parent.mkdir(parents=True, exist_ok=True)
            Path(args.markdown).write_text(format_comparison_table(comparison) + "\n",
                                           encoding="utf-8")
            print(f"wrote {args.markdown}", file=sys.stderr)
    if args.figures:
        from mreseat_control.thesis_figures import write_section_5_6_figures

        paths = write_section_5_6_figures(args.figures, seed=args.seed, parameters=params)
        print(f"wrote {len(paths)} figures to {args.figures}", file=sys.stderr)
    if not args.json:
        sys.stdout.write(format_thesis_layout(rows) + "\n")
    write_rows(rows, as_json=args.json, stream=sys.stdout)
    return 0
