"""``mreseat design mre``: the MRE isolator and parallel-series seat of thesis ch. 4.

Prints Tables 4.3-4.5 (and Eq. 4-23) side by side with the thesis, writes the chapter-4
figures and, with ``--save-isolator``, the versioned isolator YAML that the plant loads.
Readings: docs/mre_isolator.md.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

from mreseat_core.comparison import write_rows
from mreseat_design.mre_figures import write_chapter_4_figures
from mreseat_design.mre_tables import (
    ChapterFourResults,
    chapter_4_results,
    reproduce_tables_4_3_to_4_5,
    rows_from_results,
)
from mreseat_plant.models.seat import MreSeatParameters
from mreseat_plant.mre.isolator import IsolatorFile, save_isolator_file

__all__ = ["command", "register", "reproduce_tables_4_3_to_4_5", "write_chapter_4_figures"]


def register(children: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``design mre`` to the ``design`` children."""
    parser = children.add_parser(
        "mre",
        help="MRE isolator and parallel-series springs; Tables 4.3-4.5 side by side (ch. 4)",
        description=(
            "Design the C-core MRE isolator (Eqs 4-5..4-19, differential evolution + SLSQP) "
            "and the parallel/series springs (Eqs 4-30..4-35), print Tables 4.3-4.5 and Eq. "
            "4-23 beside the thesis (thesis | ours | difference), write the chapter-4 figures. "
            "Readings: docs/mre_isolator.md."
        ),
    )
    parser.add_argument("--json", action="store_true",
                        help="print the comparison rows as one JSON list")
    parser.add_argument("--figures", metavar="DIR", default="out/figures",
                        help="directory for the PNG figures (default: %(default)s)")
    parser.add_argument("--no-figures", action="store_true", help="do not write figures")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="seed of the differential evolution (default: %(default)s)")
    parser.add_argument("--maxiter", type=int, default=200, metavar="N",
                        help="generations of the isolator search (default: %(default)s)")
    parser.add_argument("--save-isolator", metavar="PATH",
                        help="write the versioned isolator YAML (thesis reading + our springs)")
    parser.add_argument("--from-optimum", action="store_true",
                        help="with --save-isolator: save our DE optimum geometry instead, "
                             "with the physical two-pad stiffness A = 2 x1 x3, l = x2")
    parser.set_defaults(func=command)


def _isolator_file(res: ChapterFourResults, from_optimum: bool) -> IsolatorFile:
    packaged = res.packaged
    seat = MreSeatParameters(
        seat_mass_kg=packaged.seat.seat_mass_kg,
        connector_mass_kg=packaged.seat.connector_mass_kg,
        parallel_stiffness_n_per_m=res.springs.parallel_stiffness_n_per_m,
        series_stiffness_n_per_m=res.springs.series_stiffness_n_per_m,
    )
    if not from_optimum:
        return replace(packaged, seat=seat, name="thesis-ch4-reading")
    opt = res.isolator_design
    isolator = replace(
        packaged.isolator,
        shear_area_m2=2.0 * opt.report.pad_area_m2,
        thickness_m=opt.report.pad_thickness_m,
        b_per_current_t_per_a=opt.report.b_per_current_t_per_a,
    )
    design = {
        "geometry_mm": opt.geometry.as_dict(),
        "turns_per_coil": round(opt.report.turns_per_coil),
        "coils": 2,
        "mass_kg": opt.report.mass_kg,
        "note": "springs designed for the thesis-reading isolator; redesign for this one",
    }
    return IsolatorFile(isolator=isolator, seat=seat, name="de-optimum-physical-pads",
                        design=design)


def command(args: argparse.Namespace) -> int:
    """Run both designs, print the rows, write figures and optionally the isolator file."""
    res = chapter_4_results(seed=args.seed, de_maxiter=args.maxiter, progress=not args.json)
    write_rows(rows_from_results(res), as_json=args.json, stream=sys.stdout)
    if not args.no_figures:
        for path in write_chapter_4_figures(args.figures):
            print(f"wrote {path}", file=sys.stderr)
    if args.save_isolator:
        path = save_isolator_file(args.save_isolator, _isolator_file(res, args.from_optimum))
        print(f"wrote {path}", file=sys.stderr)
    return 0
