"""Training of the imitation policy: the limit's per-step currents as a supervised target.

``train_imitation(TrainingOptions())`` reproduces the packaged
``mreseat_control/data/imitation_default.json`` (``mreseat train imitation``):

1. pairs (:func:`~mreseat_control.imitation.data.record_pairs`) on the **training
   records**: the tuning cases' limit seeds (bell412, noise seeds 0-2, bell412-noise seeds
   0-2, bump, sweep: the records on which ``mreseat compare-thesis --controllers`` solves the
   limit, so their limits are cached after one evaluation);
2. every record weighs the same in the loss (each sample ``1 / (n_records N_record)``): the
   2 s bump counts as much as the 20 s sweep, as every case counts once in the evaluation;
3. :func:`~mreseat_control.imitation.network.fit_network` (L-BFGS-B, seeded start);
4. ``dagger_rounds`` rounds of DAgger (:mod:`~mreseat_control.imitation.dagger`, default 2):
   the policy runs in closed loop on the ``dagger_records``, the limit re-solved from the
   states it visits labels them, the pairs join the others and the network is refitted from
   the same seed (the agreement of each round's policy with those labels is kept);
5. the fit error on each training record and on the **report records** (held-out records
   whose limits the evaluation also caches: seeds 100-102 of noise and bell412-noise, the
   0.4 s and 0.1 s bumps): on/off agreement ``(p > 0.5) == (I_limit > 1 A)`` and the rms
   current error of ``p I_max``, stored in the policy's provenance.

The output mode (default ``"continuous"``: ``p I_max``) was chosen on tuning records
(docs/controllers.md, "The learned policy").
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mreseat_control.imitation.data import RecordPairs, record_pairs
from mreseat_control.imitation.features import FEATURE_SET
from mreseat_control.imitation.network import fit_network
from mreseat_control.imitation.policy import OUTPUT_MODES, ImitationPolicy
from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_core.errors import ParameterError

__all__ = ["DEFAULT_REPORT_RECORDS", "DEFAULT_TRAINING_RECORDS", "TrainingOptions",
           "fit_report", "record_fit", "train_imitation"]

DEFAULT_TRAINING_RECORDS: tuple[tuple[str, int], ...] = (
    ("bell412", 0), ("noise", 0), ("noise", 1), ("noise", 2), ("bell412-noise", 0),
    ("bell412-noise", 1), ("bell412-noise", 2), ("bump", 0), ("sweep", 0))
"""(tuning case, seed) of the training pairs: the tuning set's limit seeds."""

DEFAULT_REPORT_RECORDS: tuple[tuple[str, int], ...] = (
    ("noise s100-109", 100), ("noise s100-109", 101), ("noise s100-109", 102),
    ("bell412-noise s100-109", 100), ("bell412-noise s100-109", 101),
    ("bell412-noise s100-109", 102), ("bump 0.4 s", 0), ("bump 0.1 s", 0))
"""(held-out case, seed) on which the fit error is reported (not trained on)."""


@dataclass(frozen=True, slots=True)
class TrainingOptions:
    """What :func:`train_imitation` fits, on what."""

    records: tuple[tuple[str, int], ...] = DEFAULT_TRAINING_RECORDS
    report_records: tuple[tuple[str, int], ...] = DEFAULT_REPORT_RECORDS
    hidden: int = 16
    """Hidden tanh units (0: logistic regression)."""
    l2: float = 1e-4
    seed: int = 0
    """Seed of the network's random start."""
    max_iter: int = 500
    output: str = "continuous"
    dagger_rounds: int = 2
    """DAgger rounds (:mod:`~mreseat_control.imitation.dagger`) after the first fit."""
    dagger_records: tuple[tuple[str, int], ...] = DEFAULT_TRAINING_RECORDS[:8]
    """Records the policy is run and relabelled on in each round (the sweep left out: its
    20 s record costs as many re-solves as two others)."""

    def __post_init__(self) -> None:
        if not self.records:
            msg = "records is empty; expected at least one (case, seed) to train on"
            raise ParameterError(msg)
        if int(self.dagger_rounds) != self.dagger_rounds or self.dagger_rounds < 0:
            msg = f"dagger_rounds={self.dagger_rounds!r} is out of range; expected >= 0"
            raise ParameterError(msg)
        if self.output not in OUTPUT_MODES:
            msg = f"output={self.output!r} is unknown; expected one of {OUTPUT_MODES}"
            raise ParameterError(msg)


def _case(name: str) -> Any:
    from mreseat_control.evaluation.cases import held_out_cases, tuning_cases

    for case in tuning_cases() + held_out_cases():
        if case.name == name:
            return case
    names = [c.name for c in tuning_cases() + held_out_cases()]
    msg = f"case={name!r} is unknown; expected one of {names}"
    raise ParameterError(msg)


def record_fit(policy: ImitationPolicy, pairs: RecordPairs) -> dict[str, float]:
    """On/off agreement with the limit and the rms error of ``p I_max`` [A] on one record."""
    p = policy.network.share(pairs.features)
    on = pairs.currents_a > 0.5 * COIL_MAX_CURRENT_A
    return {"agreement": float(np.mean((p > 0.5) == on)),
            "limit_on_share": float(np.mean(on)),
            "rms_current_error_a": float(np.sqrt(np.mean(
                (policy.max_current_a * p - pairs.currents_a) ** 2)))}


def fit_report(policy: ImitationPolicy, records: Sequence[RecordPairs]
               ) -> list[dict[str, Any]]:
    """:func:`record_fit` of every record, labelled by case and seed."""
    return [{"case": r.case, "seed": r.seed, **record_fit(policy, r)} for r in records]


def _fit(pairs: Sequence[RecordPairs], opts: TrainingOptions) -> Any:
    features = np.concatenate([r.features for r in pairs])
    targets = np.concatenate([r.targets for r in pairs])
    weights = np.concatenate([np.full(r.currents_a.size, 1.0 / r.currents_a.size)
                              for r in pairs])
    return fit_network(features, targets, hidden=opts.hidden, l2=opts.l2, seed=opts.seed,
                       max_iter=opts.max_iter, sample_weights=weights)


def _relabel_one(name: str, seed: int, policy: ImitationPolicy) -> RecordPairs:
    from mreseat_control.imitation.dagger import dagger_pairs

    return dagger_pairs(_case(name), seed, policy)


def _relabel(records: Sequence[tuple[str, int]], policy: ImitationPolicy, jobs: int
             ) -> list[RecordPairs]:
    """:func:`~mreseat_control.imitation.dagger.dagger_pairs` of every record, in order."""
    if jobs <= 1:
        return [_relabel_one(name, seed, policy) for name, seed in records]
    from concurrent.futures import ProcessPoolExecutor

    from mreseat_core.worker_processes import worker_context

    # workers from the forkserver, never forked from this process (its threads' locks)
    with ProcessPoolExecutor(max_workers=int(jobs), mp_context=worker_context(
            ("mreseat_control.imitation.training",))) as pool:
        futures = [pool.submit(_relabel_one, name, seed, policy) for name, seed in records]
        return [f.result() for f in futures]


def train_imitation(options: TrainingOptions | None = None, *,
                    progress: Callable[[str], None] | None = None,
                    jobs: int = 1) -> ImitationPolicy:
    """Pairs, fit and provenance (module docstring); the same options give the same policy
    (``jobs`` worker processes relabel the DAgger records; the result does not depend on it).

    ``progress`` is called with a short label after each record's pairs, each fit and each
    DAgger round.
    """
    from mreseat_control.optimal.cache import SOLVER_VERSION

    opts = options or TrainingOptions()
    t0 = time.perf_counter()
    train: list[RecordPairs] = []
    for name, seed in opts.records:
        train.append(record_pairs(_case(name), seed))
        if progress is not None:
            progress(f"{name} / seed {seed}")
    feature_names = train[0].feature_names
    pairs = list(train)
    dagger_agreement: list[dict[str, Any]] = []
    for round_index in range(int(opts.dagger_rounds) + 1):
        fit = _fit(pairs, opts)
        policy = ImitationPolicy(fit.network, feature_names, output=opts.output)
        if progress is not None:
            progress(f"fit {round_index}")
        if round_index == opts.dagger_rounds:
            break

        for (name, seed), relabelled in zip(opts.dagger_records,
                                            _relabel(opts.dagger_records, policy, jobs),
                                            strict=True):
            dagger_agreement.append({"round": round_index + 1, "case": name, "seed": seed,
                                     **record_fit(policy, relabelled)})
            pairs.append(relabelled)
        if progress is not None:
            progress(f"DAgger round {round_index + 1}")
    held = [record_pairs(_case(name), seed) for name, seed in opts.report_records]
    training: dict[str, Any] = {
        "method": ("behavioural cloning of the per-step semi-active limit: binary "
                   "cross-entropy on I_limit / I_max, L-BFGS-B (docs/controllers.md, "
                   "'The learned policy')"),
        "target": "mreseat_control.optimal.semi_active_limit (objective aw), " + SOLVER_VERSION,
        "feature_set": FEATURE_SET,
        "records": [{"case": n, "seed": s} for n, s in opts.records],
        "n_pairs": int(sum(r.currents_a.size for r in train)),
        "record_weighting": "equal per record",
        "dagger_rounds": opts.dagger_rounds,
        "dagger_records": [{"case": n, "seed": s} for n, s in opts.dagger_records]
        if opts.dagger_rounds else [],
        "dagger_policy_on_own_states": dagger_agreement,
        "n_pairs_with_dagger": int(sum(r.currents_a.size for r in pairs)),
        "hidden": opts.hidden, "l2": opts.l2, "seed": opts.seed, "max_iter": opts.max_iter,
        "loss": fit.loss, "iterations": fit.iterations, "converged": fit.converged,
        "message": fit.message,
        "fit_training": fit_report(policy, train),
        "fit_held_out": fit_report(policy, held),
        "elapsed_s": time.perf_counter() - t0,
    }
    return ImitationPolicy(fit.network, feature_names, output=opts.output, training=training)
