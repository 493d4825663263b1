"""``mreseat simulate``: one offline run of a controller under a floor excitation (thesis ch. 5).

::

    mreseat simulate --excitation bell412-noise --controller skyhook --json
    mreseat simulate --excitation bump --controller passive --current 2 --csv out/run.csv
    mreseat simulate --controller psofnn --save out/psofnn.npz
    mreseat report out/psofnn.npz

``--save`` writes the time histories and the run's inputs to one ``.npz`` file (format:
:mod:`mreseat_plant.simulation.saved`), which ``mreseat report`` reads.
    mreseat simulate --excitation bell412 --rotor-speed-scale 1.05 --occupant-mass 90 --json

The occupant, isolator and excitation options are those of a study case (``mreseat sweep``,
docs/studies.md): a worst case of a study report is reproduced by one such command.
"""

from __future__ import annotations

import argparse
import json
import sys

from mreseat_control.registry import controller_names, controller_options
from mreseat_core.errors import ParameterError
from mreseat_core.strict_json import strict_json
from mreseat_plant.simulation.coil import CoilDriverParameters
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.metrics import compute_metrics
from mreseat_plant.simulation.run import simulate
from mreseat_study.build import build_controller, build_excitation, build_plant
from mreseat_study.long_run import STREAM_SAMPLES, run_streamed
from mreseat_study.schema import EXCITATIONS, PARAMETERS, check_value

__all__ = ["command", "register"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``simulate`` subcommand."""
    parser = subparsers.add_parser(
        "simulate",
        help="offline time-domain run of a controller under a floor excitation (ch. 5)",
        description=(
            "Simulate the 6-DOF human/seat/MRE plant under a floor excitation with one "
            "controller and print ISO 2631-1 head metrics, MRE strain and coil effort."),
    )
    parser.add_argument("--excitation", default="bell412-noise", choices=EXCITATIONS,
                        help="floor excitation (default: %(default)s)")
    parser.add_argument("--controller", default="skyhook", choices=controller_names(),
                        help="controller (default: %(default)s)")
    parser.add_argument("--current", type=float, default=None, metavar="A",
                        help="constant coil current of the passive controller [A] (default 0)")
    parser.add_argument("--duration", type=float, default=10.0, metavar="S",
                        help="duration [s] (default: %(default)s)")
    parser.add_argument("--fs", type=float, default=1000.0, metavar="HZ",
                        help="sample rate = plant step rate [Hz] (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0, metavar="N",
                        help="seed of the noise excitations (default: %(default)s)")
    parser.add_argument("--discretisation", default="foh", choices=("foh", "zoh", "euler"),
                        help="plant discretisation (default: %(default)s; euler = Eq. 5-14)")
    parser.add_argument("--delay", type=int, default=0, metavar="STEPS",
                        help="extra control delay [steps] (default: %(default)s)")
    parser.add_argument("--coil-tau", type=float, default=None, metavar="S",
                        help="coil L/R time constant [s]; enables the lag/slew coil model")
    parser.add_argument("--coil-slew", type=float, default=200.0, metavar="A_PER_S",
                        help="coil slew limit [A/s] with --coil-tau (default: %(default)s)")
    parser.add_argument("--mre-frequency", default="fixed", choices=("fixed", "online"),
                        help="how f of G'(B,f), G''(B,f) is chosen (default: %(default)s)")
    parser.add_argument("--mre-freq", type=float, default=10.0, metavar="HZ",
                        help="fixed MRE evaluation frequency [Hz] (default: %(default)s)")
    case = parser.add_argument_group("study case (mreseat sweep, docs/studies.md)")
    for option, name, metavar in _CASE_OPTIONS:
        case.add_argument(option, dest=name, default=None, metavar=metavar,
                          type=str if PARAMETERS[name].kind == "file" else float,
                          help=PARAMETERS[name].help)
    case.add_argument("--controller-option", action="append", default=[], metavar="KEY=JSON",
                      help="a controller option (repeatable), e.g. high_current_a=0.8")
    parser.add_argument("--discard", type=float, default=0.0, metavar="S",
                        help="start of the record left out of every metric [s] (default 0)")
    parser.add_argument("--stream", action="store_true",
                        help="run in chunks at flat memory (automatic from 30 min at 1 kHz "
                        "without --csv)")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument("--csv", metavar="OUT", help="write the time histories as CSV")
    parser.add_argument("--save", metavar="RUN.npz",
                        help="save the time histories and the run's inputs (for mreseat report)")
    parser.set_defaults(func=command)


_CASE_OPTIONS = (
    ("--rotor-speed-scale", "rotor_speed_scale", "X"),
    ("--amplitude-scale", "amplitude_scale", "X"),
    ("--noise-rms", "noise_rms_m_s2", "M_S2"),
    ("--floor-csv", "floor_csv", "FILE"),
    ("--occupant", "occupant_file", "FILE"),
    ("--occupant-mass", "occupant_mass_kg", "KG"),
    ("--isolator", "isolator_file", "FILE"),
    ("--parallel-stiffness", "parallel_stiffness_n_per_m", "N_PER_M"),
    ("--series-stiffness", "series_stiffness_n_per_m", "N_PER_M"),
    ("--seat-mass", "seat_mass_kg", "KG"),
)
"""``mreseat simulate`` options of the study parameters (mreseat_study.schema.PARAMETERS)."""


def _controller_options(items: list[str]) -> dict[str, object]:
    options: dict[str, object] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key:
            msg = f"--controller-option {item!r} is malformed; expected KEY=JSON (e.g. mode=1)"
            raise ParameterError(msg)
        try:
            options[key] = json.loads(text)
        except ValueError:
            options[key] = text  # a bare string (a file path, a mode name)
    return options


def command(args: argparse.Namespace) -> int:
    """Run one simulation and print its metrics."""
    options = _controller_options(args.controller_option)
    if args.current is not None:
        if args.controller != "passive":
            msg = f"--current={args.current!r} applies to --controller passive only"
            raise ParameterError(msg)
        options["current_a"] = args.current
    coil = (CoilDriverParameters(time_constant_s=args.coil_tau,
                                 slew_rate_a_per_s=args.coil_slew)
            if args.coil_tau is not None else None)
    config = SimulationConfig(discretisation=args.discretisation,
                              control_delay_steps=args.delay, coil=coil,
                              mre_frequency=args.mre_frequency, mre_freq_hz=args.mre_freq)
    values: dict[str, object] = {"excitation": args.excitation, "duration_s": args.duration,
                                 "fs_hz": args.fs, "seed": args.seed}
    for option, name, _ in _CASE_OPTIONS:
        value = getattr(args, name)
        if value is not None:
            values[name] = check_value(name, value, None, option)
    if args.stream or (not args.csv and args.duration * args.fs >= STREAM_SAMPLES):
        if args.csv:
            msg = "--stream keeps no time history; it cannot be combined with --csv"
            raise ParameterError(msg)
        return _streamed(args, values, options, config)
    excitation = build_excitation(values)
    plant = build_plant(values, config)
    # Controllers that tune themselves on the run (best constant, offline bound) get it; a
    # causal law gets the seat with the nominal occupant (it is not told --occupant-mass)
    if "progress" in controller_options(args.controller):  # an offline solve: its own bar
        options["progress"] = not args.json
    controller = build_controller(args.controller, options, excitation, config, plant,
                                  values=values)
    result = simulate(excitation, controller, config, plant=plant, progress=not args.json)
    metrics = compute_metrics(result, discard_s=args.discard)
    if args.csv:
        path = result.to_csv(args.csv)
        print(f"wrote {path}", file=sys.stderr)
    if args.save:
        from mreseat_plant.simulation.saved import save_run

        inputs = {key: getattr(args, key) for key in (
            "excitation", "controller", "current", "duration", "fs", "seed", "discretisation",
            "delay", "coil_tau", "coil_slew", "mre_frequency", "mre_freq")}
        print(f"wrote {save_run(result, args.save, inputs)}", file=sys.stderr)
    doc = {
        "excitation": args.excitation,
        "controller": args.controller,
        "duration_s": excitation.duration_s,
        "engine": result.engine,
        "metrics": metrics.as_dict(),
    }
    if args.json:
        print(strict_json(doc, indent=2))
        return 0
    out = sys.stdout
    out.write(f"excitation {doc['excitation']}, controller {controller.name}, "
              f"{excitation.duration_s:g} s at {args.fs:g} Hz ({result.engine} engine)\n")
    units = {"head_aw_m_s2": "m/s^2", "head_mtvv_m_s2": "m/s^2", "head_vdv_m_s175": "m/s^1.75",
             "head_rms_m_s2": "m/s^2", "head_peak_m_s2": "m/s^2", "mre_strain_peak": "-",
             "mean_current_a": "A", "current_sq_mean_a2": "A^2"}
    for key, value in metrics.as_dict().items():
        out.write(f"  {key:<20} {value:12.5g} {units[key]}\n")
    return 0


def _streamed(args: argparse.Namespace, values: dict[str, object], options: dict[str, object],
              config: SimulationConfig) -> int:
    run = run_streamed(values, args.controller, options, config, discard_s=args.discard,
                       progress=not args.json)
    doc = {"excitation": args.excitation, "controller": args.controller,
           "duration_s": run.n_samples / args.fs, "engine": "step-chunked",
           "floor": run.floor, "metrics": run.metrics.as_dict()}
    if args.json:
        print(strict_json(doc, indent=2))
        return 0
    sys.stdout.write(f"excitation {args.excitation}, controller {run.controller_name}, "
                     f"{doc['duration_s']:g} s at {args.fs:g} Hz (step engine in chunks, floor "
                     f"{run.floor})\n")
    for key, value in run.metrics.as_dict().items():
        sys.stdout.write(f"  {key:<20} {value:12.5g}\n")
    return 0
