"""One row per (case, controller) from the per-seed runs: the JSON rows of the evaluation.

Keys of a row (``mreseat compare-thesis --controllers --json``, docs/quantities.md):

``case``, ``description``, ``controller``, ``causal`` (bool), ``held_out`` (bool),
``seeds`` (the seeds of this row), ``n_seeds``,
``head_aw_m_s2`` (mean Wk-weighted rms head acceleration over those seeds),
``passive_head_aw_m_s2`` (passive 0 A on the same seeds),
``reduction_vs_passive_pct`` (mean paired reduction, positive = better than passive),
``reduction_ci95_low_pct``, ``reduction_ci95_high_pct`` (Student-t 95 % interval),
``helps`` / ``harms`` (the interval lies above / below zero),
``limit_seeds`` (seeds where the limit reference ran), ``share_of_limit`` and
``share_of_bound`` over those seeds (null where not defined), ``limit_reference``
(``"limit"``, or ``"bound"`` where no controller named ``limit`` is registered),
``mean_current_a``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from mreseat_control.evaluation.cases import EvaluationCase
from mreseat_control.evaluation.controllers import (
    BOUND,
    PASSIVE,
    EvaluatedController,
    limit_reference,
)
from mreseat_control.evaluation.run import SeedRun
from mreseat_control.evaluation.statistics import reduction_stats, share_of_limit
from mreseat_core.errors import ParameterError

__all__ = ["ROW_KEYS", "evaluation_rows"]

ROW_KEYS = ("case", "description", "controller", "causal", "held_out", "seeds", "n_seeds",
            "head_aw_m_s2", "passive_head_aw_m_s2", "reduction_vs_passive_pct",
            "reduction_ci95_low_pct", "reduction_ci95_high_pct", "helps", "harms",
            "limit_seeds", "share_of_limit", "share_of_bound", "limit_reference",
            "mean_current_a")
"""Keys of every row, in order."""


def _share(by_seed: dict[int, SeedRun], passive: dict[int, SeedRun],
           reference: dict[int, SeedRun] | None) -> tuple[float | None, list[int]]:
    if not reference:
        return None, []
    seeds = sorted(s for s in reference if s in by_seed)
    if not seeds:
        return None, []
    share = share_of_limit([passive[s].head_aw_m_s2 for s in seeds],
                           [by_seed[s].head_aw_m_s2 for s in seeds],
                           [reference[s].head_aw_m_s2 for s in seeds])
    return share, seeds


def evaluation_rows(cases: Sequence[EvaluationCase], controllers: Sequence[EvaluatedController],
                    runs: Sequence[SeedRun], *, limit: str | None = None,
                    ) -> list[dict[str, Any]]:
    """The rows (see the module docstring), cases and controllers in the given order.

    Parameters
    ----------
    limit
        Row name of the limit reference (default: :func:`limit_reference`).

    Raises
    ------
    ParameterError
        A case without its passive 0 A runs.
    """
    limit_name = limit or limit_reference()
    index: dict[tuple[str, str], dict[int, SeedRun]] = {}
    for run in runs:
        index.setdefault((run.case, run.controller), {})[run.seed] = run
    rows: list[dict[str, Any]] = []
    for case in cases:
        passive = index.get((case.name, PASSIVE), {})
        if not passive:
            msg = f"case {case.name!r} has no {PASSIVE} runs; every reduction needs them"
            raise ParameterError(msg)
        limit_runs = index.get((case.name, limit_name))
        bound_runs = index.get((case.name, BOUND))
        for controller in controllers:
            by_seed = index.get((case.name, controller.name))
            if not by_seed:
                continue
            seeds = sorted(by_seed)
            stats = reduction_stats([passive[s].head_aw_m_s2 for s in seeds],
                                    [by_seed[s].head_aw_m_s2 for s in seeds])
            share, limit_seeds = _share(by_seed, passive, limit_runs)
            share_bound, _ = _share(by_seed, passive, bound_runs)
            rows.append({
                "case": case.name,
                "description": case.description,
                "controller": controller.name,
                "causal": controller.causal,
                "held_out": case.held_out,
                "seeds": seeds,
                "n_seeds": len(seeds),
                "head_aw_m_s2": float(np.mean([by_seed[s].head_aw_m_s2 for s in seeds])),
                "passive_head_aw_m_s2": float(np.mean([passive[s].head_aw_m_s2
                                                       for s in seeds])),
                "reduction_vs_passive_pct": stats.mean_pct,
                "reduction_ci95_low_pct": stats.low_pct,
                "reduction_ci95_high_pct": stats.high_pct,
                "helps": stats.helps,
                "harms": stats.harms,
                "limit_seeds": limit_seeds,
                "share_of_limit": share,
                "share_of_bound": share_bound,
                "limit_reference": limit_name,
                "mean_current_a": float(np.mean([by_seed[s].mean_current_a for s in seeds])),
            })
    return rows
