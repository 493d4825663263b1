"""What the best causal law lacked on the held-out cases where it missed 50 % of the limit.

Issue 13, section 3: "if a target is not reachable, show why (... what information it uses
that a causal law lacks)". The evaluation (``mreseat compare-thesis --controllers``) gave
``shock-guard`` (clipped-optimal inside the shock guard) 0.50 of the limit on
``bell412-noise 98 kg`` and 0.42 on ``bell412 rotor -3 %`` in session 7, 0.56 and 0.66 since
the law estimates both (session 8). Each of these cases withholds one thing from the causal
law: the occupant (the law's model starts with the Table 2.1 occupant and must find it,
``OccupantEstimator``) and the rotor speed (its floor model starts with the nominal N/rev
frequencies and must find the speed, ``RotorCombTracker``). This script runs the law **as
evaluated** beside the same law **told** that one thing (the case's occupant in its model;
the true N/rev frequencies, no tracking), on the limit's seeds of the case (the first three;
one for the deterministic rotor case), and prints the reduction of the Wk head aw against
passive 0 A and the share of the limit, (passive - law) / (passive - limit), per seed and
over the seeds as the evaluation does (mean of the reductions over mean of the limit's).

The told law is *not* causal in the evaluation's sense (it gets what the case withholds), so it
is no candidate; it measures how much of the gap that one piece of information explains.
The limit comes from the evaluation's cache (``mreseat_control.optimal.cache``; computed
when missing: minutes per record).

    .venv/bin/python bench/held_out_gaps.py [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

LIMIT_SEEDS = 3
"""The evaluation's ``--limit-seeds`` default: the shares are over these seeds."""


def _aw(excitation: Any, name: str, options: dict[str, Any], config: Any) -> float:
    from mreseat_control.registry import make_controller
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.run import simulate

    result = simulate(excitation, make_controller(name, **options), config)
    return float(compute_metrics(result).head_aw_m_s2)


def _rows() -> list[dict[str, Any]]:
    from mreseat_control.evaluation.cases import held_out_cases
    from mreseat_plant.excitation.profiles import BELL412_FREQS_HZ

    cases = {case.name: case for case in held_out_cases()}
    told = {
        "bell412-noise 98 kg": ("the occupant (98 kg) in the law's model",
                                lambda config: {"config": config}),
        "bell412 rotor -3 %": ("the true N/rev frequencies (0.97 x Table 5.1), no tracking",
                               lambda config: {
                                   "config": replace(config, occupant=None),
                                   "inner_options": {
                                       "track_rotor_speed": False,
                                       "harmonics_hz": tuple(0.97 * f for f in BELL412_FREQS_HZ)}}),
    }
    rows = []
    for case_name, (what, told_options) in told.items():
        case = cases[case_name]
        config = case.config()
        for seed in case.seeds[:LIMIT_SEEDS]:
            excitation = case.build_excitation(seed)
            passive = _aw(excitation, "passive", {"current_a": 0.0}, config)
            evaluated = _aw(excitation, "shock-guard",
                            {"config": replace(config, occupant=None)}, config)
            informed = _aw(excitation, "shock-guard", told_options(config), config)
            limit = _aw(excitation, "limit", {"excitation": excitation, "config": config},
                        config)
            rows.append({"case": case_name, "seed": seed, "told": what,
                         "passive_aw_m_s2": passive, "evaluated_aw_m_s2": evaluated,
                         "told_aw_m_s2": informed, "limit_aw_m_s2": limit})
            print(f"{case_name} seed {seed}: passive {passive:.5f}, as evaluated "
                  f"{evaluated:.5f}, told {informed:.5f}, limit {limit:.5f}", file=sys.stderr)
    return rows


def _summary(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for case in dict.fromkeys(r["case"] for r in rows):
        mine = [r for r in rows if r["case"] == case]

        def reduction(key: str, mine: list[dict[str, Any]] = mine) -> float:
            return sum(100.0 * (1.0 - r[key] / r["passive_aw_m_s2"]) for r in mine) / len(mine)

        limit = reduction("limit_aw_m_s2")
        out.append({
            "case": case, "seeds": [r["seed"] for r in mine], "told": mine[0]["told"],
            "limit_reduction_pct": limit,
            "evaluated_reduction_pct": reduction("evaluated_aw_m_s2"),
            "evaluated_share_of_limit": reduction("evaluated_aw_m_s2") / limit,
            "told_reduction_pct": reduction("told_aw_m_s2"),
            "told_share_of_limit": reduction("told_aw_m_s2") / limit,
        })
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the rows as one JSON document")
    args = parser.parse_args()
    rows = _rows()
    summary = _summary(rows)
    if args.json:
        print(json.dumps({"seeds": rows, "cases": summary}, indent=2))
        return 0
    print("| case | seeds | limit | shock-guard as evaluated | told | what it is told |")
    print("|---|---|---|---|---|---|")
    for s in summary:
        seeds = ", ".join(str(seed) for seed in s["seeds"])
        print(f"| {s['case']} | {seeds} | -{s['limit_reduction_pct']:.1f} % | "
              f"-{s['evaluated_reduction_pct']:.1f} % ({s['evaluated_share_of_limit']:.2f}) | "
              f"-{s['told_reduction_pct']:.1f} % ({s['told_share_of_limit']:.2f}) | "
              f"{s['told']} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
