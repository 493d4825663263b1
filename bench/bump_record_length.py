"""How the share of the limit on a bump depends on the record's length.

Issue 13's held-out ``bump 0.4 s`` (Eq. 5-52 with ``w0 = 5``) is a record of ``8 / w0 + 1.2``
= 2.8 s (``mreseat_control.evaluation.cases``): it ends 1.2 s after the bump, while the seat
still rings. The per-step limit knows where the record ends and may leave the ringing past
it; a causal law cannot. This script runs passive 0 A, ``shock-guard`` and the limit on the
evaluation's bumps (``w0`` = 5, 10, 20) at the evaluation's record length and at 5 s and 8 s,
and prints the reduction of the Wk head aw against passive and the share of the limit.
The evaluation's cases stay as defined; this measures how much of a miss is the record.

    .venv/bin/python bench/bump_record_length.py [--json]   # about 1 min; seconds, limits cached
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

OMEGA0 = (5.0, 10.0, 20.0)
"""Eq. 5-52's ``w0`` of the evaluation's bumps (0.4 s, 0.2 s = the thesis's, 0.1 s)."""

LONGER_RECORDS_S = (5.0, 8.0)


def _row(omega0: float, duration_s: float) -> dict[str, Any]:
    from mreseat_control.registry import make_controller
    from mreseat_plant.excitation.profiles import bump
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.run import simulate

    config = SimulationConfig()
    floor = bump(duration_s, 1000.0, omega0=omega0)
    start = time.perf_counter()
    aw = {}
    for label, name, options in (
            ("passive", "passive", {"current_a": 0.0}), ("shock-guard", "shock-guard", {}),
            ("limit", "limit", {"excitation": floor, "config": config})):
        run = simulate(floor, make_controller(name, **options), config, progress=False)
        aw[label] = float(compute_metrics(run).head_aw_m_s2)
    passive, guard, limit = aw["passive"], aw["shock-guard"], aw["limit"]
    return {"omega0": omega0, "record_s": duration_s, "passive_aw_m_s2": passive,
            "shock_guard_reduction_pct": 100.0 * (1.0 - guard / passive),
            "limit_reduction_pct": 100.0 * (1.0 - limit / passive),
            "share_of_limit": (passive - guard) / (passive - limit),
            "wall_s": time.perf_counter() - start}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the rows as one JSON document")
    args = parser.parse_args()
    rows = []
    for omega0 in OMEGA0:
        for duration in (8.0 / omega0 + 1.2, *LONGER_RECORDS_S):
            rows.append(row := _row(omega0, duration))
            print(f"w0 {omega0:g}, record {duration:g} s: {row['wall_s']:.0f} s", file=sys.stderr)
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print("| bump (w0) | record | shock-guard | limit | share of the limit |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['omega0']:g} | {r['record_s']:g} s | -{r['shock_guard_reduction_pct']:.2f} % "
              f"| -{r['limit_reduction_pct']:.2f} % | {r['share_of_limit']:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
