"""How much of the limit needs the future floor (issue 13, "show why"): the preview study.

    .venv/bin/python bench/bench_preview.py [--json] [--cases noise:0,bell412-noise:0,...]
        [--previews-ms 0,10,50,200,1000] [--replan-ms 50] [--horizon-ms 1000] [--max-iter 40]

For each case (by default the evaluation's tuning records ``noise`` and ``bell412-noise``
10 s and the ``bump`` 2 s; any evaluation case by name, e.g. ``'bump 0.4 s:0'``; their
``case.config()``), the receding-horizon optimum of
:func:`mreseat_control.optimal.preview.receding_horizon`: re-planned every ``R`` from the
true plant, coil and Wk-filter state over ``H``, knowing the true floor ``P`` ms ahead and a
forecast beyond (``zero``: floor acceleration 0, the conditional mean of the noise; on
bell412-noise also ``harmonic``: the causal RLS continuation of the rotor harmonics), its
first ``R`` applied, the whole re-simulated by the ordinary engine. Reported per row: the
head Wk aw [m/s^2], its reduction against passive 0 A [%] and its **share of the limit**
``(passive - x) / (passive - limit)`` with the limit as the evaluation computes it
(``semi_active_limit(excitation, case.config())`` with its defaults, from the disk cache).
Deterministic (seeded records, a deterministic solver); exit 0 (no targets: a measurement),
2 on bad usage. Small matrix products run on one BLAS thread (set before numpy is imported).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

DEFAULT_CASES = "noise:0,bell412-noise:0,bump:0,noise:1"
DEFAULT_PREVIEWS_MS = "0,10,50,200,1000"


def _parse_cases(text: str) -> list[tuple[str, int]]:
    out = []
    for item in text.split(","):
        name, _, seed = item.strip().partition(":")
        out.append((name, int(seed or 0)))
    return out


def _share(passive: float, value: float, limit: float) -> float | None:
    gap = passive - limit
    return (passive - value) / gap if gap > 0.0 else None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="one JSON document on stdout")
    parser.add_argument("--cases", default=DEFAULT_CASES,
                        help="comma-separated CASE:SEED of the tuning or held-out cases "
                        "(e.g. 'bump 0.4 s:0')")
    parser.add_argument("--previews-ms", default=DEFAULT_PREVIEWS_MS)
    parser.add_argument("--replan-ms", type=float, default=50.0)
    parser.add_argument("--horizon-ms", type=float, default=1000.0)
    parser.add_argument("--max-iter", type=int, default=40)
    args = parser.parse_args(argv)

    from mreseat_control.evaluation.cases import held_out_cases, tuning_cases
    from mreseat_control.optimal.limit import semi_active_limit
    from mreseat_control.optimal.preview import receding_horizon
    from mreseat_control.registry import make_controller
    from mreseat_core.errors import MreseatError
    from mreseat_core.strict_json import strict_json
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.run import simulate

    by_name = {c.name: c for c in (*tuning_cases(), *held_out_cases())}
    try:
        cases = _parse_cases(args.cases)
        previews = [float(p) for p in args.previews_ms.split(",")]
    except ValueError as exc:
        print(f"error: --cases / --previews-ms: {exc}", file=sys.stderr)
        return 2
    bad = [name for name, _ in cases if name not in by_name]
    if bad or any(p < 0 for p in previews):
        print(f"error: cases {bad} are not evaluation cases ({sorted(by_name)}), or a preview is "
              f"negative ({previews})", file=sys.stderr)
        return 2
    jobs = []
    for name, seed in cases:
        for p in previews:
            jobs.append((name, seed, "zero", p))
            if name == "bell412-noise" and p < args.horizon_ms:
                jobs.append((name, seed, "harmonic", p))
    from tqdm import tqdm

    bar = tqdm(total=len(jobs), desc="preview", file=sys.stderr, unit="run",
               disable=True if args.json else None)
    rows: list[dict[str, Any]] = []
    refs: dict[tuple[str, int], tuple[float, float]] = {}
    t_all = time.perf_counter()
    try:
        for name, seed, forecast, p in jobs:
            case = by_name[name]
            excitation = case.build_excitation(seed)
            config = case.config()
            if (name, seed) not in refs:
                passive = compute_metrics(simulate(
                    excitation, make_controller("passive", current_a=0.0), config)).head_aw_m_s2
                limit = semi_active_limit(excitation, config)
                refs[name, seed] = (float(passive), float(limit.head_aw_m_s2))
                for label, aw in (("passive-0A", passive), ("limit", limit.head_aw_m_s2)):
                    rows.append({"case": name, "seed": seed, "controller": label,
                                 "forecast": None, "preview_ms": None,
                                 "head_aw_m_s2": float(aw),
                                 "reduction_vs_passive_pct": 100.0 * (1.0 - aw / passive),
                                 "share_of_limit": _share(passive, aw, limit.head_aw_m_s2),
                                 "wall_time_s": (limit.wall_time_s if label == "limit"
                                                 else 0.0)})
            passive, limit_aw = refs[name, seed]
            res = receding_horizon(excitation, config, preview_s=p / 1000.0,
                                   replan_s=args.replan_ms / 1000.0,
                                   horizon_s=args.horizon_ms / 1000.0, forecast=forecast,
                                   max_iter=args.max_iter)
            rows.append({"case": name, "seed": seed, "controller": "receding-horizon",
                         "forecast": forecast, "preview_ms": p,
                         "head_aw_m_s2": res.head_aw_m_s2,
                         "reduction_vs_passive_pct": 100.0 * (1.0 - res.head_aw_m_s2 / passive),
                         "share_of_limit": _share(passive, res.head_aw_m_s2, limit_aw),
                         "wall_time_s": res.wall_time_s})
            bar.update(1)
    except MreseatError as exc:
        bar.close()
        print(f"error: {exc}", file=sys.stderr)
        return 1
    bar.close()
    doc = {"replan_ms": args.replan_ms, "horizon_ms": args.horizon_ms,
           "max_iter": args.max_iter, "wall_time_s": time.perf_counter() - t_all, "rows": rows}
    if args.json:
        print(strict_json(doc))
        return 0
    print(f"receding horizon: R = {args.replan_ms:g} ms, H = {args.horizon_ms:g} ms, "
          f"{args.max_iter} L-BFGS-B iterations per plan")
    print(f"{'case':<16} {'seed':>4}  {'row':<18} {'fore':<8} {'P [ms]':>7}  "
          f"{'aw [m/s2]':>9}  {'red. %':>7}  {'share':>6}  {'wall s':>7}")
    for r in rows:
        share = "-" if r["share_of_limit"] is None else f"{r['share_of_limit']:.3f}"
        p_ms = "-" if r["preview_ms"] is None else f"{r['preview_ms']:g}"
        print(f"{r['case']:<16} {r['seed']:>4}  {r['controller']:<18} "
              f"{r['forecast'] or '-':<8} {p_ms:>7}  {r['head_aw_m_s2']:>9.5f}  "
              f"{r['reduction_vs_passive_pct']:>7.2f}  {share:>6}  {r['wall_time_s']:>7.1f}")
    print(f"wall time {doc['wall_time_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
