"""``mreseat train imitation``: the learned policy fitted to the per-step limit (issue 13).

::

    mreseat train imitation --out out/imitation.json     # the packaged policy's recipe

Reads the limits of the training records from the limit cache (``mreseat compare-thesis
--controllers`` fills it; a missing one is solved, about 30 s of one core per 10 s record).
"""

from __future__ import annotations

import argparse
import sys

from tqdm import tqdm

from mreseat_core.errors import ParameterError
from mreseat_core.strict_json import strict_json

__all__ = ["command_imitation", "register_imitation"]


def register_imitation(children: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``train imitation``."""
    from mreseat_control.imitation.policy import OUTPUT_MODES

    parser = children.add_parser(
        "imitation", help="fit the learned policy to the per-step limit's currents",
        description=(
            "Behavioural cloning of the per-step semi-active limit: causal features (the "
            "clipped-optimal law's Kalman observer, Wk filter and floor model) paired with "
            "the limit's current on the tuning set's limit seeds, a one-hidden-layer network "
            "fitted by L-BFGS-B from a seeded start. Writes a versioned JSON policy with its "
            "provenance. Readings: docs/controllers.md, 'The learned policy'."))
    parser.add_argument("--hidden", type=int, default=16, metavar="N",
                        help="hidden tanh units, 0 = logistic (default: %(default)s)")
    parser.add_argument("--l2", type=float, default=1e-4, metavar="X",
                        help="weight decay (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0, metavar="N",
                        help="seed of the network's start (default: %(default)s)")
    parser.add_argument("--max-iter", type=int, default=500, metavar="N",
                        help="L-BFGS-B iterations (default: %(default)s)")
    parser.add_argument("--output", choices=OUTPUT_MODES, default="continuous",
                        help="command mode of the policy (default: %(default)s)")
    parser.add_argument("--dagger-rounds", type=int, default=2, metavar="N",
                        help="DAgger rounds after the first fit (default: %(default)s)")
    parser.add_argument("--jobs", type=int, default=1, metavar="N",
                        help="worker processes for the DAgger relabelling (default: 1)")
    parser.add_argument("--out", metavar="FILE", default="out/imitation.json",
                        help="policy file to write (default: %(default)s)")
    parser.add_argument("--json", action="store_true",
                        help="print the policy's provenance as one JSON document")
    parser.set_defaults(func=command_imitation)


def command_imitation(args: argparse.Namespace) -> int:
    """Train, save and summarise the imitation policy."""
    from mreseat_control.imitation.policy import save_policy
    from mreseat_control.imitation.training import TrainingOptions, train_imitation

    options = TrainingOptions(hidden=args.hidden, l2=args.l2, seed=args.seed,
                              max_iter=args.max_iter, output=args.output,
                              dagger_rounds=args.dagger_rounds)
    if args.jobs < 1:
        msg = f"--jobs={args.jobs!r} is out of range; expected >= 1"
        raise ParameterError(msg)
    steps = len(options.records) + 2 * options.dagger_rounds + 1
    with tqdm(total=steps, desc="imitation", file=sys.stderr,
              disable=True if args.json else None) as bar:
        def progress(label: str) -> None:
            bar.set_postfix_str(label)
            bar.update(1)

        policy = train_imitation(options, progress=progress, jobs=args.jobs)
    path = save_policy(args.out, policy)
    print(f"wrote {path}", file=sys.stderr)
    t = policy.training
    if args.json:
        print(strict_json(t, indent=2))
        return 0
    for label, key in (("training", "fit_training"), ("held-out", "fit_held_out")):
        rows = t[key]
        mean = sum(r["agreement"] for r in rows) / max(len(rows), 1)
        print(f"{label} records: on/off agreement with the limit {100 * mean:.1f} % (mean of "
              f"{len(rows)} records)")
    print(f"loss {t['loss']:.5f} after {t['iterations']} L-BFGS-B iterations")
    return 0
