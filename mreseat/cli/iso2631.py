"""``mreseat iso2631``: ISO 2631-1:1997 weightings and evaluation (thesis section 3.2).

Subcommands:

* ``weights``: weighting factors ``|W(f)|`` at given frequencies;
* ``evaluate FILE``: aw, MTVV, VDV, crest factor and comfort of a CSV acceleration column;
* ``filter-error``: digital (bilinear, pre-warped) vs analog weighting error per sample rate;
* ``parameters``: the thesis's Table 3.2 Wk parameters beside the ISO Table A.2 values used.

Reading the input (:func:`load_signal`) is separate from evaluating it, so another source
(e.g. a bag topic) only has to add its arguments in :func:`_add_source_arguments` and a
branch in :func:`load_signal` returning a :class:`~mreseat_iso2631.sources.SampledSignal`.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from mreseat.bags import is_bag_path, read_bag_signal
from mreseat.bags.accel_stream import BagStream, open_bag_stream
from mreseat_core.comparison import ComparisonRow, write_rows
from mreseat_core.errors import ParameterError
from mreseat_core.strict_json import strict_json
from mreseat_iso2631.csv_stream import CsvStream, open_csv_stream
from mreseat_iso2631.digital import digital_error, minimum_sample_rate_hz
from mreseat_iso2631.evaluation import Iso2631Result, evaluate
from mreseat_iso2631.sources import SampledSignal, read_csv_signal
from mreseat_iso2631.streaming import StreamingEvaluator
from mreseat_iso2631.weighting import WEIGHTINGS, weighting_magnitude

__all__ = ["load_signal", "register", "table_3_2_rows"]

# The thesis's Table 3.2 (Wk): f1, Q1, f2, Q2, f3, f4, Q4, f5, Q5, f6, Q6.
_THESIS_TABLE_3_2: dict[str, tuple[float, str]] = {
    "f1_hz": (0.4, "Hz"), "q1": (1.0 / math.sqrt(2.0), "-"), "f2_hz": (100.0, "Hz"),
    "q2": (1.0 / math.sqrt(2.0), "-"), "f3_hz": (12.5, "Hz"), "f4_hz": (12.5, "Hz"),
    "q4": (0.63, "-"), "f5_hz": (2.37, "Hz"), "q5": (0.91, "-"), "f6_hz": (3.3, "Hz"),
    "q6": (0.91, "-"),
}


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``iso2631`` with its ``weights``, ``evaluate``, ``filter-error``, ``parameters``."""
    parser = subparsers.add_parser(
        "iso2631",
        help="ISO 2631-1:1997 frequency weightings and whole-body vibration evaluation",
        description="ISO 2631-1:1997 weightings (Annex A) and evaluation (thesis section 3.2).",
    )
    children = parser.add_subparsers(dest="iso2631_command", metavar="<iso2631 command>")
    parser.set_defaults(func=lambda _args: _usage(parser))

    weights = children.add_parser("weights", help="weighting factors |W(f)| at frequencies",
                                  description="Print |W(f)| of ISO 2631-1 weightings.")
    weights.add_argument("--weighting", nargs="+", default=["Wk"], metavar="NAME",
                         help=f"weighting(s), one of {', '.join(WEIGHTINGS)} or a registered "
                              "one such as Wan1985 (default: Wk)")
    weights.add_argument("--freq", type=float, nargs="+", metavar="HZ",
                         default=[0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 63.0, 80.0],
                         help="frequencies [Hz] (default: %(default)s)")
    weights.add_argument("--json", action="store_true", help="print one JSON document")
    weights.set_defaults(func=command_weights)

    ev = children.add_parser(
        "evaluate", help="aw, MTVV, VDV, crest factor and comfort of a recorded acceleration",
        description="Weight an acceleration record [m/s^2] and evaluate it per ISO 2631-1.")
    _add_source_arguments(ev)
    ev.add_argument("--weighting", default="Wk", help="weighting (default: %(default)s)")
    ev.add_argument("--tau", type=float, default=1.0, metavar="S",
                    help="running-rms integration time [s] (default: %(default)s)")
    ev.add_argument("--running", choices=("linear", "exponential"), default="linear",
                    help="running-rms integration (default: %(default)s)")
    ev.add_argument("--discard", type=float, default=0.0, metavar="S",
                    help="initial seconds dropped after filtering (default: %(default)s)")
    ev.add_argument("--stream", action="store_true",
                    help="read and evaluate the record in chunks at flat memory (a long bag "
                    "or CSV; automatic for files over 100 MB)")
    ev.add_argument("--json", action="store_true", help="print one JSON document")
    ev.set_defaults(func=command_evaluate)

    err = children.add_parser(
        "filter-error", help="digital vs analog weighting error over a frequency band",
        description="Max magnitude/phase error of the causal digital weighting filters.")
    err.add_argument("--weighting", nargs="+", default=["Wk", "Wd", "Wc", "We", "Wj", "Wf"],
                     metavar="NAME", help="weightings (default: %(default)s)")
    err.add_argument("--fs", type=float, nargs="+", default=[1000.0, 500.0], metavar="HZ",
                     help="sample rates [Hz] (default: %(default)s)")
    err.add_argument("--band", type=float, nargs=2, default=[0.5, 80.0], metavar=("LOW", "HIGH"),
                     help="band [Hz] (default: %(default)s; Wf uses 0.1-0.5 Hz unless given)")
    err.add_argument("--json", action="store_true", help="print one JSON document")
    err.set_defaults(func=command_filter_error)

    par = children.add_parser(
        "parameters", help="thesis Table 3.2 (Wk) beside the ISO 2631-1 Table A.2 values used",
        description="Comparison rows: thesis Table 3.2 vs the ISO 2631-1 parameters of Wk.")
    par.add_argument("--json", action="store_true", help="print the rows as JSON")
    par.set_defaults(func=command_parameters)


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help(sys.stderr)
    return 2


def _add_source_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments that select the input record (CSV today; a bag source adds its own)."""
    parser.add_argument("file", metavar="FILE",
                        help="CSV file with a header row, or a bag (rosbag2 directory with MCAP "
                             "or sqlite3 storage, or a bare .mcap file; needs --topic)")
    parser.add_argument("--topic", help="bag topic of the acceleration (e.g. head/accel)")
    parser.add_argument("--field", help="bag message field (default from the type: "
                                        "accel.linear.z, linear_acceleration.z or data)")
    parser.add_argument("--column", help="acceleration column [m/s^2] (default: the only "
                                         "non-time column)")
    parser.add_argument("--fs", type=float, metavar="HZ",
                        help="sample rate [Hz] (default: from the time column)")
    parser.add_argument("--time-column", metavar="NAME",
                        help="time column [s] (default: time_s, t_s, time or t)")


def load_signal(args: argparse.Namespace) -> SampledSignal:
    """The record selected by the source arguments of ``evaluate``."""
    if is_bag_path(args.file):
        if not args.topic:
            msg = f"{args.file!r} is a bag; pass --topic (e.g. --topic head/accel)"
            raise ParameterError(msg)
        return read_bag_signal(args.file, topic=args.topic, field=args.field, fs_hz=args.fs)
    return read_csv_signal(args.file, column=args.column, fs_hz=args.fs,
                           time_column=args.time_column)


def command_weights(args: argparse.Namespace) -> int:
    """Print weighting factors; ``--json``: list of {weighting, frequency_hz, factor}."""
    freq = np.asarray(args.freq, dtype=float)
    rows = []
    for name in args.weighting:
        factors = weighting_magnitude(name, freq)
        rows.extend({"weighting": name, "frequency_hz": float(f), "factor": float(w)}
                    for f, w in zip(freq, factors, strict=True))
    if args.json:
        print(strict_json(rows, indent=2))
        return 0
    print(f"{'weighting':<10} {'f [Hz]':>10} {'factor':>10}")
    for row in rows:
        print(f"{row['weighting']:<10} {row['frequency_hz']:>10.4g} {row['factor']:>10.4f}")
    return 0


STREAM_BYTES = 100 * 2**20
"""``iso2631 evaluate`` streams on its own a record file larger than this (100 MB)."""


def _size_bytes(path: str) -> int:
    p = Path(path)
    if p.is_dir():
        return sum(f.stat().st_size for f in p.iterdir() if f.is_file())
    return p.stat().st_size if p.is_file() else 0


def _evaluate_streamed(args: argparse.Namespace) -> tuple[Iso2631Result, str, int]:
    """The record read and evaluated in chunks (mreseat_iso2631.streaming)."""
    source: CsvStream | BagStream
    if is_bag_path(args.file):
        if not args.topic:
            msg = f"{args.file!r} is a bag; pass --topic (e.g. --topic head/accel)"
            raise ParameterError(msg)
        source = open_bag_stream(args.file, topic=args.topic, field=args.field, fs_hz=args.fs)
    else:
        source = open_csv_stream(args.file, column=args.column, fs_hz=args.fs,
                                 time_column=args.time_column)
    evaluator = StreamingEvaluator(source.fs_hz, args.weighting, tau_s=args.tau,
                                   running=args.running, discard_s=args.discard)
    for chunk in source.chunks():
        evaluator.update(chunk)
    return evaluator.result(), source.source, source.n_samples


def command_evaluate(args: argparse.Namespace) -> int:
    """Evaluate the selected record; ``--json``: {aw_m_s2, mtvv_m_s2, vdv_m_s175, ...}."""
    streamed = args.stream or _size_bytes(args.file) > STREAM_BYTES
    if streamed:
        result, source, n = _evaluate_streamed(args)
    else:
        signal = load_signal(args)
        result = evaluate(signal.accel_m_per_s2, signal.fs_hz, args.weighting, tau_s=args.tau,
                          running=args.running, discard_s=args.discard)
        source, n = signal.source, signal.accel_m_per_s2.size
    if args.json:
        print(strict_json(result.summary(), indent=2))
        return 0
    print(f"source        {source} ({n} samples at {result.fs_hz:g} Hz, "
          f"{result.duration_s:g} s evaluated{', streamed' if streamed else ''})")
    _print_result(args, result)
    return 0


def _print_result(args: argparse.Namespace, result: Iso2631Result) -> None:
    print(f"weighting     {result.weighting}")
    print(f"aw            {result.aw_m_s2:.4g} m/s^2")
    print(f"MTVV          {result.mtvv_m_s2:.4g} m/s^2 (tau = {args.tau:g} s, {args.running}; "
          f"MTVV/aw = {result.mtvv_ratio:.3f})")
    print(f"VDV           {result.vdv_m_s175:.4g} m/s^1.75 (VDV/(aw T^1/4) = "
          f"{result.vdv_ratio:.3f})")
    print(f"crest factor  {result.crest_factor:.3f}")
    print(f"comfort       {result.comfort}")


def command_filter_error(args: argparse.Namespace) -> int:
    """Print the digital-vs-analog error table; ``--json``: a list of objects."""
    rows = []
    band_given = args.band != [0.5, 80.0]
    for fs in args.fs:
        for name in args.weighting:
            low, high = (0.1, 0.5) if name == "Wf" and not band_given else args.band
            if fs < minimum_sample_rate_hz(name):
                continue
            e = digital_error(name, fs, f_low_hz=low, f_high_hz=high)
            rows.append({"weighting": name, "fs_hz": fs, "f_low_hz": low, "f_high_hz": high,
                         "max_rel_error": e.max_rel_error, "max_error_db": e.max_error_db,
                         "at_freq_hz": e.at_freq_hz,
                         "max_phase_error_deg": e.max_phase_error_deg})
    if args.json:
        print(strict_json(rows, indent=2))
        return 0
    print(f"{'weighting':<10} {'fs [Hz]':>8} {'band [Hz]':>12} {'max err %':>10} "
          f"{'max err dB':>11} {'at [Hz]':>8} {'phase deg':>10}")
    for r in rows:
        print(f"{r['weighting']:<10} {r['fs_hz']:>8g} {r['f_low_hz']:>5g}-{r['f_high_hz']:<6g} "
              f"{100 * r['max_rel_error']:>10.3f} {r['max_error_db']:>11.4f} "
              f"{r['at_freq_hz']:>8.2f} {r['max_phase_error_deg']:>10.2f}")
    return 0


def table_3_2_rows() -> list[ComparisonRow]:
    """Thesis Table 3.2 beside the ISO 2631-1:1997 Table A.2 parameters of Wk used here."""
    params = WEIGHTINGS["Wk"]
    return [ComparisonRow(table="3.2", case="Wk", quantity=f"weighting_{name}", unit=unit,
                          thesis=thesis, ours=float(getattr(params, name)))
            for name, (thesis, unit) in _THESIS_TABLE_3_2.items()]


def command_parameters(args: argparse.Namespace) -> int:
    """Print the Table 3.2 comparison rows."""
    write_rows(table_3_2_rows(), as_json=args.json, stream=sys.stdout)
    return 0

