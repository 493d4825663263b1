"""``mreseat simulate``: one offline run of a controller under a floor excitation (thesis ch. 5).

::

    mreseat simulate --excitation bell412-noise --controller skyhook --json
    mreseat simulate --excitation bump --controller passive --current 2 --csv out/run.csv
    mreseat simulate --controller psofnn --save out/psofnn.npz
    mreseat report out/psofnn.npz

``--save`` writes the time histories and the run's inputs to one ``.npz`` file (format:
:mod:`mreseat_plant.simulation.saved`), which ``mreseat report`` reads.
"""

from __future__ import annotations

import argparse
import sys

from mreseat_control.registry import controller_names, controller_options, make_controller
from mreseat_core.errors import ParameterError
from mreseat_core.strict_json import strict_json
from mreseat_plant.excitation.profiles import EXCITATION_NAMES, make_excitation
from mreseat_plant.simulation.coil import CoilDriverParameters
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.metrics import compute_metrics
from mreseat_plant.simulation.run import simulate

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
    parser.add_argument("--excitation", default="bell412-noise", choices=EXCITATION_NAMES,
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
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument("--csv", metavar="OUT", help="write the time histories as CSV")
    parser.add_argument("--save", metavar="RUN.npz",
                        help="save the time histories and the run's inputs (for mreseat report)")
    parser.set_defaults(func=command)


def command(args: argparse.Namespace) -> int:
    """Run one simulation and print its metrics."""
    options: dict[str, object] = {}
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
    excitation = make_excitation(args.excitation, args.duration, args.fs, args.seed)
    # Controllers that tune themselves on the run (best constant, offline bound) get it.
    accepted = controller_options(args.controller)
    if "excitation" in accepted:
        options["excitation"] = excitation
    if "config" in accepted:
        options["config"] = config
    if "progress" in accepted:  # an offline solve (the per-step limit) shows its own bar
        options["progress"] = not args.json
    controller = make_controller(args.controller, **options)
    result = simulate(excitation, controller, config, progress=not args.json)
    metrics = compute_metrics(result)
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
