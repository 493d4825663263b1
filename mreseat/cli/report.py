"""``mreseat report``: one self-contained HTML page and a Markdown summary of runs.

::

    mreseat report bags/demo_passive_* bags/demo_psofnn_*      # recorded graph runs
    mreseat simulate --controller skyhook --save out/sky.npz
    mreseat report out/sky.npz bags/demo_passive_* --out out/cmp

RUN is a rosbag2 directory, a bare ``.mcap`` file or an offline run saved by
``mreseat simulate --save``. Writes ``DIR/report.html`` (images and styles embedded; opens
from a file with no network) and ``DIR/report.md`` (figures in ``DIR/report_figures/``):
the ISO 2631-1 table per channel, the comparison between runs, time histories, 1/3-octave
spectra with the Wk curve, transmissibility from the data beside the model's, coil command
and current, MRE strain against its 30 % tested range, the graph's ``/diagnostics``, and
anything abnormal in a box at the top.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mreseat_core.strict_json import strict_json

__all__ = ["command", "register"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``report`` subcommand."""
    parser = subparsers.add_parser(
        "report", help="HTML + Markdown report of recorded bags or saved offline runs",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", metavar="RUN",
                        help="bag directory, .mcap file or saved run (.npz)")
    parser.add_argument("--out", type=Path, default=Path("out/report"), metavar="DIR",
                        help="output directory (default: %(default)s)")
    parser.add_argument("--against", choices=("passive", "first"), default="passive",
                        help=("reference of the comparison: the first passive 0 A run (the "
                              "first run if there is none) or the first run (default: "
                              "%(default)s)"))
    parser.add_argument("--json", action="store_true",
                        help="print the paths, the findings and the head values as JSON")
    parser.set_defaults(func=command)


def command(args: argparse.Namespace) -> int:
    """Write the report; exit 0 (findings are reported, not failures)."""
    from mreseat.report import report_paths

    written = report_paths(args.runs, args.out, reference=args.against,
                           progress=not args.json)
    content = written.content
    if args.json:
        print(strict_json({
            "html": str(written.html), "markdown": str(written.markdown),
            "reference": content.reference,
            "flags": [{"level": f.level, "run": f.run, "text": f.text} for f in content.flags],
            "runs": [{"run": c.run, "head_aw_m_s2": c.head_aw_m_s2,
                      "head_aw_change_pct": c.head_aw_change_pct,
                      "mean_current_a": c.mean_current_a, "mre_strain_peak": c.strain_peak}
                     for c in content.comparison],
        }, indent=2))
        return 0
    for c in content.comparison:
        print(f"{c.run}: head a_w {c.head_aw_m_s2:.4f} m/s^2 "
              f"({c.head_aw_change_pct:+.1f} % vs {content.reference})")
    bad = [f for f in content.flags if f.level != "NOTE"]
    print(f"{len(bad)} abnormal finding(s)" + (":" if bad else ""))
    for flag in bad:
        print(f"  {flag.level} {flag.run}: {flag.text}")
    print(f"wrote {written.html}\nwrote {written.markdown}", file=sys.stderr)
    print(f"report: {written.html}")
    return 0
