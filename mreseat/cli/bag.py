"""``mreseat bag info|evaluate|recover``: inspect bags, evaluate recorded runs, rebuild a
damaged bag (no ROS needed).

``info`` lists the topics, types, message counts and duration of a rosbag2 directory (MCAP
or sqlite3) or bare ``.mcap`` file. ``evaluate`` gives the ISO 2631-1 summary (Wk, thesis
Eqs 3-1..3-4) of the head, seat and floor accelerations of a bag recorded from the node
graph, or of one scalar field of any bag (``--topic``/``--field``, resampled to ``--fs-hz``).
``recover`` rebuilds an MCAP bag whose writer died (SIGKILL: no ``metadata.yaml``, no
summary) or whose file was cut, from every complete message, into ``<bag>.recovered``
(``--out``); the original is left untouched. Exit codes: 0 done, 1 a damaged or unreadable
bag (``info``, ``evaluate``: the message suggests ``recover``) or nothing to recover, 2 a
path that is not a bag.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from numpy.typing import NDArray

from mreseat_core.strict_json import strict_json

__all__ = ["command_evaluate", "command_info", "command_recover", "register"]


def command_recover(args: argparse.Namespace) -> int:
    """Rebuild a damaged MCAP bag; 0 when messages were recovered, 1 when none, 2 when the
    path is not a bag."""
    from mreseat.bags.recover import NotABagError, recover_bag

    try:
        report = recover_bag(args.bag, args.out)
    except NotABagError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 2
    info = report.as_dict()
    if args.json:
        print(strict_json(info))
    elif not report.message_count:
        print(f"{report.source}: no complete message to recover ({report.stopped or 'empty'}"
              f"; {report.file_bytes} bytes); nothing written", file=sys.stderr)
    else:
        print(f"recovered {report.message_count} messages, {info['duration_s']:.3f} s "
              f"(log time {report.start_time_ns} .. {report.end_time_ns} ns) into "
              f"{report.output}")
        for topic, entry in sorted(info["topics"].items()):
            print(f"  {topic:<40} {entry['type']:<40} {entry['count']:>9}")
        print(f"read {report.read_bytes} of {report.file_bytes} bytes, skipped "
              f"{report.skipped_bytes} at the end"
              + (f" ({report.stopped})" if report.stopped else " (the file was whole)")
              + (f"; {report.partial_chunk_messages} messages from the cut chunk"
                 if report.partial_chunk_messages else "")
              + (f"; {report.skipped_records} unusable records skipped"
                 if report.skipped_records else ""))
    return 0 if report.message_count else 1


def _not_a_bag(err: Exception) -> int:
    print(f"ERROR: {err}", file=sys.stderr)
    return 2


def command_info(args: argparse.Namespace) -> int:
    """Print the bag's topics; 0 on success, 2 when the path is not a bag."""
    from mreseat.bags import bag_info
    from mreseat.bags.recover import NotABagError

    try:
        info = bag_info(args.bag)
    except NotABagError as err:
        return _not_a_bag(err)
    if args.json:
        print(strict_json(info))
        return 0
    print(f"{info['path']}: {info['message_count']} messages, {info['duration_s']:.3f} s")
    for topic, entry in sorted(info["topics"].items()):
        print(f"  {topic:<40} {entry['type']:<40} {entry['count']:>9}")
    if info["lost_states"]:
        print(f"  LOST: {info['lost_states']} suspension/state messages (gaps in the step "
              "stamps)")
    if info["missing_commands"]:
        print(f"  MISSING: {info['missing_commands']} coil/current_cmd messages (fewer "
              "commands than the states they answer: lost or never sent)")
    if info["drain_cut"]:
        print("  CUT: the recorder's drain after the run was cut with messages still "
              "arriving; the graph's last messages may be missing")
    return 0


def command_evaluate(args: argparse.Namespace) -> int:
    """Print the ISO 2631-1 Wk summary of the recorded accelerations; 0 on success, 2 when
    the path is not a bag."""
    from mreseat.bags.recover import NotABagError

    try:
        return _evaluate(args)
    except NotABagError as err:
        return _not_a_bag(err)


def _evaluate(args: argparse.Namespace) -> int:
    from mreseat.bags import read_bag_signal, read_recording
    from mreseat_iso2631.evaluation import evaluate

    signals: dict[str, NDArray[np.float64]] = {}
    if args.topic:
        signal = read_bag_signal(args.bag, topic=args.topic, field=args.field, fs_hz=args.fs_hz)
        fs_hz = signal.fs_hz
        signals[":".join(signal.source.rsplit(":", 2)[1:])] = signal.accel_m_per_s2
    else:
        rec = read_recording(args.bag)
        fs_hz = rec.fs_hz
        signals = {
            "head": rec.head_accel_m_per_s2,
            "seat": rec.seat_accel_m_per_s2,
            "floor": rec.floor_accel_m_per_s2,
        }
    results = {
        name: evaluate(values, fs_hz, "Wk", discard_s=args.discard_s).summary()
        for name, values in signals.items()
    }
    if args.json:
        print(strict_json({"bag": str(args.bag), "fs_hz": fs_hz, "weighting": "Wk",
                          "signals": results}))
        return 0
    print(f"{args.bag} (Wk, {fs_hz:g} Hz)")
    for name, summary in results.items():
        print(f"  {name:<10} aw {summary['aw_m_s2']:.4f} m/s^2  MTVV {summary['mtvv_m_s2']:.4f} "
              f"m/s^2  VDV {summary['vdv_m_s175']:.4f} m/s^1.75  crest "
              f"{summary['crest_factor']:.2f}  {summary['comfort']}", file=sys.stdout)
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``mreseat bag``."""
    parser = subparsers.add_parser("bag", help="inspect bags, evaluate recorded runs",
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="bag_command", metavar="<bag command>")
    info = sub.add_parser("info", help="topics, types, counts, duration")
    info.add_argument("bag", help="rosbag2 directory or .mcap file")
    info.add_argument("--json", action="store_true", help="one JSON document on stdout")
    info.set_defaults(func=command_info)
    ev = sub.add_parser("evaluate", help="ISO 2631-1 Wk summary of a recorded run")
    ev.add_argument("bag", help="rosbag2 directory or .mcap file")
    ev.add_argument("--topic", default="", help="evaluate this topic instead of a graph run")
    ev.add_argument("--field", default=None,
                    help="scalar field of --topic (default from the message type: "
                         "accel.linear.z, linear_acceleration.z or data)")
    ev.add_argument("--fs-hz", type=float, default=None,
                    help="resampling rate for --topic [Hz] (default: the record's own rate)")
    ev.add_argument("--discard-s", type=float, default=0.0,
                    help="initial seconds dropped (filter settling)")
    ev.add_argument("--json", action="store_true", help="one JSON document on stdout")
    ev.set_defaults(func=command_evaluate)
    rec = sub.add_parser("recover", help="rebuild a bag whose writer died or that was cut")
    rec.add_argument("bag", help="rosbag2 directory holding one .mcap, or a .mcap file")
    rec.add_argument("--out", default=None,
                     help="new bag directory (default <bag>.recovered; must not exist)")
    rec.add_argument("--json", action="store_true", help="one JSON document on stdout")
    rec.set_defaults(func=command_recover)
