"""``mreseat design <child>``: seat design commands (``passive`` here; ``mre`` added by its module).

Children are listed in :data:`DESIGN_CHILDREN` as ``"module:function"`` strings; each
function takes the ``design`` subparsers and adds its parser (setting ``func``). To add a
child, append one line to the tuple.
"""

from __future__ import annotations

import argparse
import sys

from tqdm import tqdm

from mreseat.cli.groups import add_group
from mreseat_core.comparison import write_rows

__all__ = ["DESIGN_CHILDREN", "command_passive", "register", "register_passive"]

DESIGN_CHILDREN: tuple[str, ...] = (
    "mreseat.cli.design:register_passive",
    "mreseat.cli.design_mre:register",
)


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``design`` command and its children."""
    add_group(
        subparsers, "design",
        help_text="seat suspension design: optimal passive seat (ch. 3), MRE isolator (ch. 4)",
        description="Seat suspension design and reproduction of the thesis design tables.",
        children=DESIGN_CHILDREN, metavar="<design>",
    )


def register_passive(children: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``design passive``."""
    parser = children.add_parser(
        "passive",
        help="optimal passive seat damping/stiffness; Table 3.5 side by side (ch. 3)",
        description=(
            "Minimise the 1/3-octave weighted rms seat acceleration (thesis Eq. 3-25, "
            "S = 0.2 (m/s^2)^2/Hz, m_s = 30 kg) over c_s and k_s (Eqs 3-30/3-31) for the four "
            "stiffness lower bounds, with ISO 2631-1:1997 Wk and the 1985 curve of Wan & "
            "Schimmels; print Table 3.5 side by side (thesis | ours | difference) and write "
            "the chapter 2-3 figures. Readings: docs/passive_design.md."
        ),
    )
    parser.add_argument("--json", action="store_true",
                        help="print the comparison rows as one JSON list")
    parser.add_argument("--figures", metavar="DIR", default="out/figures",
                        help="directory for the PNG figures (default: %(default)s)")
    parser.add_argument("--no-figures", action="store_true", help="do not write figures")
    parser.add_argument("--starts", type=int, default=12, metavar="N",
                        help="random starts of the local optimiser per case (default: "
                             "%(default)s)")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="seed of the start points (default: %(default)s)")
    parser.set_defaults(func=command_passive)


def command_passive(args: argparse.Namespace) -> int:
    """Optimise the eight Table 3.5 cases, print the rows, write the figures."""
    from mreseat_design.passive_table_3_5 import optimise_table_3_5, table_3_5_rows

    with tqdm(total=8, desc="Table 3.5", unit="case", file=sys.stderr,
              disable=True if args.json else None) as bar:
        designs = optimise_table_3_5(n_starts=args.starts, seed=args.seed,
                                     progress=lambda _label: bar.update())
    write_rows(table_3_5_rows(designs), as_json=args.json, stream=sys.stdout)
    if not args.no_figures:
        from mreseat_design.passive_figures import write_chapter_2_3_figures

        for path in write_chapter_2_3_figures(args.figures, designs):
            print(f"wrote {path}", file=sys.stderr)
    return 0
