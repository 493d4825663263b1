"""``mreseat train <child>``: offline controller training (``psofnn``: thesis section 5.5).

::

    mreseat train psofnn --excitation bell412-noise --seed 0 --out params.json

Children are listed in :data:`TRAIN_CHILDREN` as ``"module:function"``; to add one, append
a line.
"""

from __future__ import annotations

import argparse
import sys

from tqdm import tqdm

from mreseat.cli.groups import add_group
from mreseat_core.strict_json import strict_json

__all__ = ["TRAIN_CHILDREN", "command_psofnn", "register", "register_psofnn"]

TRAIN_CHILDREN: tuple[str, ...] = (
    "mreseat.cli.train:register_psofnn",
    "mreseat.cli.train_imitation:register_imitation",
)


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``train`` command and its children."""
    add_group(
        subparsers, "train",
        help_text="offline controller training (PSO-FNN, thesis section 5.5)",
        description="Train controllers offline on the simulation core.",
        children=TRAIN_CHILDREN, metavar="<controller>",
    )


def register_psofnn(children: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``train psofnn``."""
    from mreseat_plant.excitation.profiles import EXCITATION_NAMES

    parser = children.add_parser(
        "psofnn", help="PSO training of the FNN membership ranges alpha, beta (section 5.5)",
        description=(
            "PSO-FLC training of thesis section 5.5: 50 particles (alpha, beta), fitness = rms "
            "head acceleration over the first 0.1 s of the closed loop at 1 kHz, linearly "
            "decreasing inertia (Eqs 5-32..5-34); all particles simulated at once. Writes a "
            "versioned JSON parameter file. Readings: docs/controllers.md."))
    parser.add_argument("--excitation", default="bell412-noise", choices=EXCITATION_NAMES,
                        help="training excitation (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0, metavar="N",
                        help="seed of the swarm and the noise (default: %(default)s)")
    parser.add_argument("--iterations", type=int, default=30, metavar="N",
                        help="PSO iterations (default: %(default)s)")
    parser.add_argument("--particles", type=int, default=50, metavar="N",
                        help="swarm size (default: %(default)s, thesis: 50)")
    parser.add_argument("--window", type=float, default=0.1, metavar="S",
                        help="fitness window from t = 0 [s] (default: %(default)s, thesis)")
    parser.add_argument("--out", metavar="FILE", default="out/psofnn.json",
                        help="parameter file to write (default: %(default)s)")
    parser.add_argument("--json", action="store_true",
                        help="print the trained parameters as one JSON document")
    parser.set_defaults(func=command_psofnn)


def command_psofnn(args: argparse.Namespace) -> int:
    """Train, save and print the PSO-FNN parameters."""
    from mreseat_control.pso import PsoOptions
    from mreseat_control.psofnn.parameters import save_parameters
    from mreseat_control.psofnn.training import TrainingOptions, train_psofnn

    options = TrainingOptions(excitation=args.excitation, seed=args.seed,
                              window_s=args.window,
                              pso=PsoOptions(n_particles=args.particles,
                                             n_iterations=args.iterations))
    with tqdm(total=args.iterations, desc="PSO-FLC", unit="iter", file=sys.stderr,
              disable=True if args.json else None) as bar:
        def progress(iteration: int, best: float) -> None:
            bar.set_postfix(best_rms_m_s2=f"{best:.5f}")
            bar.update(1)

        params = train_psofnn(options, progress=progress)
    path = save_parameters(args.out, params)
    print(f"wrote {path}", file=sys.stderr)
    if args.json:
        print(strict_json(params.to_dict(), indent=2))
    else:
        t = params.training
        print(f"alpha = {params.fnn.alpha_m_per_s2:.4f} m/s^2 (thesis 3.1810), "
              f"beta = {params.fnn.beta_m_per_s:.4f} m/s (thesis 0.1459); best rms head "
              f"acceleration over {t['window_s']:g} s = {t['best_fitness_head_rms_m_s2']:.5f} "
              "m/s^2")
    return 0
