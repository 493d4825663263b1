"""``mreseat demo``: the main job of ``make demo``.

Runs, in order, on the embedded defaults (built-in occupant, isolator and Bell-412 profile;
simulated coil driver):

1. the main job: the default node graph (Bell-412 harmonics + noise, simulated coil driver)
   in lock-step for passive (0 A), skyhook and PSO-FNN, each recorded to ``bags/`` as a
   rosbag2 MCAP bag, read back, with the ISO 2631 summary of the head acceleration and its
   deviation from the offline simulation of the same run;
2. the chapter 2-3 reproduction: Table 3.5 side by side and the figures of ch. 2-3;
3. the chapter 4 reproduction: Tables 4.3-4.5 side by side and the figures of ch. 4;
4. the chapter 5 reproduction: Tables 5.3/5.4 side by side and the figures of section 5.6.

On the terminal it tells its story in about 25 lines: what was run, the headline numbers
(thesis vs ours for Tables 3.5, 4.5, 5.3 and 5.4; passive vs skyhook vs PSO-FNN vs the best
causal law of the controller comparison on the Table 5.3 excitation), the deviations from
the thesis one line each, and the path of the HTML report (``out/report.html``) that holds
every table, the graph runs' ISO 2631-1 evaluation, diagnostics and figures, and the
chapter 2-5 figures. ``--tables`` also prints every side-by-side table; ``--json`` prints
one JSON list of all comparison rows instead (unchanged; no report unless ``--report``).
Progress goes to stderr (tqdm, silent when stderr is not a terminal or under ``--json``).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mreseat_core.comparison import ComparisonRow, format_rows, rows_to_json

Stage = Callable[[argparse.Namespace], list[ComparisonRow]]
DEFAULT_REPORT = Path("out/report.html")


def _quiet(args: argparse.Namespace) -> bool:
    """No progress bars: under --json or when stderr is not a terminal."""
    return bool(args.json) or not sys.stderr.isatty()


def _log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _chapter_2_3(args: argparse.Namespace) -> list[ComparisonRow]:
    from tqdm import tqdm

    from mreseat_design.passive_figures import write_chapter_2_3_figures
    from mreseat_design.passive_table_3_5 import optimise_table_3_5, table_3_5_rows

    with tqdm(total=8, desc="Table 3.5", unit="case", file=sys.stderr, leave=False,
              disable=_quiet(args)) as bar:

        def tick(label: str) -> None:
            bar.set_postfix_str(label)
            bar.update(1)

        designs = optimise_table_3_5(n_starts=args.starts, seed=args.seed, progress=tick)
    if args.figures:
        for path in write_chapter_2_3_figures(args.figures, designs):
            args.figure_paths.append(Path(path))
    return table_3_5_rows(designs)


def _chapter_4(args: argparse.Namespace) -> list[ComparisonRow]:
    from mreseat_design.mre_figures import write_chapter_4_figures
    from mreseat_design.mre_tables import reproduce_tables_4_3_to_4_5

    rows = reproduce_tables_4_3_to_4_5(seed=args.seed, progress=not _quiet(args))
    if args.figures:
        for path in write_chapter_4_figures(args.figures):
            args.figure_paths.append(Path(path))
    return rows


def _chapter_5(args: argparse.Namespace) -> list[ComparisonRow]:
    from mreseat_control.thesis_figures import write_section_5_6_figures
    from mreseat_control.thesis_tables import format_thesis_layout, reproduce_tables_5_3_5_4

    rows = reproduce_tables_5_3_5_4(seed=args.seed)
    if args.tables:
        print(format_thesis_layout(rows) + "\n", flush=True)
    if args.figures:
        for path in write_section_5_6_figures(args.figures, seed=args.seed):
            args.figure_paths.append(Path(path))
    return rows


# Thesis Table 5.3 (harmonics + noise) weighted rms of the head [m/s^2]: the graph scenario.
_TABLE_5_3_AW_M_S2 = {"passive": 0.1743, "skyhook": 0.0880, "psofnn": 0.0652}
GRAPH_CONTROLLERS = ("passive", "skyhook", "psofnn")


def _graph(args: argparse.Namespace) -> list[ComparisonRow]:
    """Run the default graph per controller in lock-step, record, read back, evaluate."""
    import numpy as np
    from tqdm import tqdm

    from mreseat.launcher.demo import read_demo_bag, run_default_graph
    from mreseat.plant_loop.progress import RunProgress
    from mreseat_control.registry import make_controller
    from mreseat_iso2631 import evaluate
    from mreseat_plant.excitation import make_excitation
    from mreseat_plant.simulation import SimulationConfig, simulate

    rows: list[ComparisonRow] = []
    summary: list[str] = []
    bar = tqdm(GRAPH_CONTROLLERS, desc="graph runs", unit="run", file=sys.stderr, leave=False,
               disable=_quiet(args), bar_format="{desc}: {percentage:3.0f}%|{bar}| "
               "{n:.2f}/{total_fmt} runs [{elapsed}<{remaining}{postfix}]")
    for done, name in enumerate(bar):
        bar.set_postfix_str(name)

        def shown(progress: RunProgress, done: int = done) -> None:
            """The bar moves with the plant's steps (its ETA too), not per run only."""
            if progress.fraction is not None:
                bar.n = done + progress.fraction
                bar.refresh()

        bag = run_default_graph(args.bags, controller=name, duration_s=args.duration,
                                seed=args.seed, on_progress=shown, domain_id=args.domain_id)
        recording = read_demo_bag(bag)
        args.recordings.append((bag, recording))
        iso = evaluate(recording.head_accel_m_per_s2, recording.fs_hz, "Wk")
        offline = simulate(make_excitation("bell412-noise", args.duration, recording.fs_hz,
                                           args.seed),
                           make_controller(name), SimulationConfig(), engine="step")
        deviation = float(np.max(np.abs(recording.head_accel_m_per_s2
                                        - offline.head_accel_m_per_s2)))
        case = f"graph, {name}, bell412-noise {args.duration:g} s"
        rows += [
            ComparisonRow("5.3", case, "head_aw_m_s2", "m/s^2", _TABLE_5_3_AW_M_S2[name],
                          iso.aw_m_s2),
            ComparisonRow("5.3", case, "head_mtvv_m_s2", "m/s^2", None, iso.mtvv_m_s2),
            ComparisonRow("5.3", case, "head_vdv_m_s175", "m/s^1.75", None, iso.vdv_m_s175),
            ComparisonRow("5.3", case, "crest_factor", "-", None, iso.crest_factor),
            ComparisonRow("5.3", case, "mean_current_a", "A", None,
                          float(np.mean(recording.coil_current_a))),
            ComparisonRow("5.3", case, "graph_vs_offline_head_max_abs_m_s2", "m/s^2", None,
                          deviation),
        ]
        summary.append(f"  {name:8s} aw {iso.aw_m_s2:.4f} m/s^2  MTVV {iso.mtvv_m_s2:.4f} m/s^2"
                       f"  VDV {iso.vdv_m_s175:.4f} m/s^1.75  crest {iso.crest_factor:.2f}  "
                       f"{iso.comfort}  (bag {bag})")
    if args.tables:
        print("ISO 2631-1 summary of the head acceleration, recorded by the graph:\n"
              + "\n".join(summary) + "\n", flush=True)
    return rows


STAGES: tuple[tuple[str, str, Stage], ...] = (
    ("graph", "Node graph: Bell-412 harmonics + noise, simulated coil driver, lock-step, "
     "recorded to MCAP", _graph),
    ("ch2-3", "Chapters 2-3: seated human and passive seat (Table 3.5)", _chapter_2_3),
    ("ch4", "Chapter 4: MRE isolator and parallel-series springs (Tables 4.3-4.5)", _chapter_4),
    ("ch5", "Chapter 5: controllers under harmonics + noise and bump (Tables 5.3/5.4)",
     _chapter_5),
)


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``demo`` subcommand."""
    parser = subparsers.add_parser(
        "demo",
        help="reproduce the thesis tables and figures and run the default graph (make demo)",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--figures", type=Path, default=Path("out/figures"), metavar="DIR",
                        help="directory for PNG figures (default: %(default)s)")
    parser.add_argument("--no-figures", dest="figures", action="store_const", const=None,
                        help="skip the figures")
    parser.add_argument("--only", choices=[name for name, _, _ in STAGES], action="append",
                        help="run only this stage (repeatable)")
    parser.add_argument("--starts", type=int, default=12, help="multi-start count (Table 3.5)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every random choice")
    parser.add_argument("--bags", type=Path, default=Path("bags"), metavar="DIR",
                        help="where the graph stage records its bags (default: %(default)s)")
    parser.add_argument("--duration", type=float, default=10.0, metavar="S",
                        help="simulated seconds of each graph run (default: %(default)s)")
    parser.add_argument("--domain-id", type=_domain_id, default=None, metavar="N",
                        help="ROS_DOMAIN_ID of the graph runs (default: a random one in "
                             "1..200, so the demo never meets another graph; a domain that "
                             "another mreseat launch holds is drawn again)")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON list of all comparison rows")
    parser.add_argument("--tables", action="store_true",
                        help="also print every side-by-side table on the terminal")
    parser.add_argument("--report", type=Path, default=None, metavar="FILE.html",
                        help=(f"write the HTML report here (default: {DEFAULT_REPORT}; "
                              "under --json only when given)"))
    parser.add_argument("--no-report", dest="report", action="store_const", const=False,
                        help="write no report")
    parser.set_defaults(func=command)


def _domain_id(text: str) -> int:
    """``--domain-id``: an integer in 0..232 (the ROS 2 range), else a usage error."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= 232:
        msg = f"--domain-id {text!r} is invalid; expected an integer in 0..232"
        raise argparse.ArgumentTypeError(msg)
    return value


def command(args: argparse.Namespace) -> int:
    """Run the selected stages; print the story (or the JSON rows) and write the report."""
    from mreseat.cli.demo_report import best_causal_law, write_demo_report
    from mreseat.cli.demo_story import deviation_lines, headline_lines

    args.recordings = []
    args.figure_paths = []
    report: Path | None = (DEFAULT_REPORT if args.report is None and not args.json
                           else args.report or None)
    all_rows: list[ComparisonRow] = []
    ran: list[str] = []
    start_all = time.perf_counter()
    for name, title, stage in STAGES:
        if args.only and name not in args.only:
            continue
        if args.tables:
            print(f"\n## {title}\n", flush=True)
        start = time.perf_counter()
        rows = stage(args)
        _log(f"== {title} ({time.perf_counter() - start:.1f} s)")
        ran.append(title)
        all_rows.extend(rows)
        if args.tables:
            print(format_rows(rows), flush=True)
    if args.json and report is None:
        print(rows_to_json(all_rows))
        return 0
    best = None
    if not args.only or {"graph", "ch5"} & set(args.only):
        start = time.perf_counter()
        best = best_causal_law(args.seed, quiet=_quiet(args))
        _log(f"== Causal controllers on {best.excitation} "
             f"({time.perf_counter() - start:.1f} s)")
        ran.append(f"Causal controllers on {best.excitation} (10 s): the best law")
    figures = list(args.figure_paths)
    written: Any = None
    if report is not None:
        start = time.perf_counter()
        written = write_demo_report(report, all_rows, args.recordings, figures, best,
                                    ran=ran, seed=args.seed)
        _log(f"== Report: {written.html}, {written.markdown}, "
             f"{len(figures)} figures from {args.figures} ({time.perf_counter() - start:.1f} s)")
    if args.json:
        print(rows_to_json(all_rows))
        return 0
    out = sys.stdout
    out.write(f"mreseat demo (seed {args.seed}, {time.perf_counter() - start_all:.0f} s), "
              "on the embedded defaults (built-in occupant, isolator, Bell-412 profile):\n")
    for title in ran:
        out.write(f"  ran: {title}\n")
    if args.recordings:
        out.write(f"  bags: {', '.join(str(bag) for bag, _ in args.recordings)}\n")
    out.write("\nHeadline numbers (thesis vs ours):\n")
    out.writelines(f"  {line}\n" for line in headline_lines(all_rows, best))
    deviations = deviation_lines(all_rows)
    if deviations:
        out.write("\nDeviations from the thesis:\n")
        out.writelines(f"  - {line}\n" for line in deviations)
    if written is not None:
        bad = [f for f in written.content.flags if f.level != "NOTE"]
        state = ("" if not written.content.runs else
                 f"; {len(bad)} abnormal finding(s) flagged" if bad
                 else "; no abnormal findings in the graph runs")
        out.write(f"\nEvery table and figure{state}: {written.html}\n")
    out.flush()
    return 0

