"""Figure of the evaluation: reduction by case per controller, with the 95 % intervals."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_evaluation_figures"]


def write_evaluation_figures(rows: Sequence[Mapping[str, Any]], out_dir: str | Path,
                             ) -> list[Path]:
    """Bar charts (one per set: tuning, held-out) of the reduction vs passive 0 A [%].

    One group of bars per case, one bar per controller (passive 0 A, the reference, left
    out), error bars = the 95 % interval. Returns the written PNG paths.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for held_out, stem in ((False, "evaluation_tuning"), (True, "evaluation_held_out")):
        part = [r for r in rows if r["held_out"] == held_out and r["controller"] != "passive-0A"]
        if not part:
            continue
        cases = list(dict.fromkeys(r["case"] for r in part))
        controllers = list(dict.fromkeys(r["controller"] for r in part))
        cells = {(r["case"], r["controller"]): r for r in part}
        width = 0.8 / len(controllers)
        fig, ax = plt.subplots(figsize=(max(8.0, 1.3 * len(cases)) + 2.0, 5.0))
        x = np.arange(len(cases))
        # tab20: twenty distinct colours (the default cycle repeats after ten rows)
        tab20 = plt.get_cmap("tab20")
        colours = [tab20(i) for i in range(20)]
        for j, ctrl in enumerate(controllers):
            vals, lo, hi = [], [], []
            for c in cases:
                r = cells.get((c, ctrl))
                m = float("nan") if r is None else float(r["reduction_vs_passive_pct"])
                vals.append(m)
                lo.append(0.0 if r is None else m - float(r["reduction_ci95_low_pct"]))
                hi.append(0.0 if r is None else float(r["reduction_ci95_high_pct"]) - m)
            ax.bar(x + (j - 0.5 * (len(controllers) - 1)) * width, vals, width,
                   yerr=[lo, hi], capsize=2, label=ctrl, color=colours[j % len(colours)])
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xticks(x, cases, rotation=30, ha="right")
        ax.set_ylabel("reduction of Wk head aw vs passive 0 A [%]")
        ax.set_title(("held-out" if held_out else "tuning") + " cases (95 % intervals)")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the bars
        fig.tight_layout()
        path = out / f"{stem}.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths
