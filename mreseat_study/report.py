"""``mreseat sweep --report``: the figures a designer looks at, and the worst cases.

* ``aw_vs_mass.png``: head aw against occupant mass, one line per controller (mean over the
  other axes; the case index when the mass does not vary);
* ``heatmap.png``: mean head aw of one controller over two axes (``report.heatmap`` of the
  study, default the first two varying numeric axes; ``report.controller``, default the first
  controller that is not passive);
* ``reductions.png``: the distribution of ``1 - aw / aw_passive(0 A)`` per controller;
* ``report.md``: the figures and the worst cases (largest head aw per controller, and the
  largest losses against passive), each with the ``mreseat simulate`` command that reproduces
  it as a single run (tested: the command's metrics equal the row's to 1e-12).
"""

from __future__ import annotations

import json
import shlex
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mreseat_study.schema import PARAMETERS, Study
from mreseat_study.summary import WORSE_TOLERANCE, reductions
from mreseat_study.table import read_rows

__all__ = ["simulate_command", "write_report"]

_FLAGS = {
    "excitation": "--excitation", "controller": "--controller", "seed": "--seed",
    "duration_s": "--duration", "fs_hz": "--fs", "discretisation": "--discretisation",
    "discard_s": "--discard", "rotor_speed_scale": "--rotor-speed-scale",
    "amplitude_scale": "--amplitude-scale", "noise_rms_m_s2": "--noise-rms",
    "floor_csv": "--floor-csv", "occupant_file": "--occupant",
    "occupant_mass_kg": "--occupant-mass", "isolator_file": "--isolator",
    "parallel_stiffness_n_per_m": "--parallel-stiffness",
    "series_stiffness_n_per_m": "--series-stiffness", "seat_mass_kg": "--seat-mass",
}


def simulate_command(row: dict[str, object]) -> list[str]:
    """The ``mreseat simulate`` argument list that reruns a row's case as one run."""
    args = ["mreseat", "simulate"]
    for name, flag in _FLAGS.items():
        value = row.get(name)
        if value is None or value == PARAMETERS[name].default:
            continue
        args += [flag, repr(value) if isinstance(value, float) else str(value)]
    options = json.loads(str(row.get("controller_options") or "{}"))
    for key, value in sorted(options.items()):
        args += ["--controller-option", f"{key}={json.dumps(value)}"]
    return [*args, "--json"]


def _varying(rows: Sequence[dict[str, object]]) -> list[str]:
    return [n for n, p in PARAMETERS.items() if p.kind in ("float", "int") and len(
        {repr(r.get(n)) for r in rows}) > 1]


def _mean_by(rows: Sequence[dict[str, object]], keys: Sequence[str]) -> dict[tuple[object, ...],
                                                                                float]:
    groups: dict[tuple[object, ...], list[float]] = {}
    for row in rows:
        groups.setdefault(tuple(row.get(k) for k in keys), []).append(
            float(row["head_aw_m_s2"]))  # type: ignore[arg-type]
    return {k: float(np.mean(v)) for k, v in groups.items()}


def _order(value: object) -> tuple[int, float, str]:
    """Numbers in numeric order, then anything else by its text."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return (0, float(value), "")
    return (1, 0.0, repr(value))


def _tick(value: object) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def write_report(study: Study, out_dir: Path, results: Path) -> Path:
    """Write the figures and ``report.md`` into ``out_dir``; returns the report's path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in read_rows(out_dir) if r.get("status") == "ok"]
    controllers = list(dict.fromkeys(str(r["controller"]) for r in rows))
    figures: list[str] = []
    fig, ax = plt.subplots(figsize=(6, 4))
    x_name = "occupant_mass_kg" if len({r.get("occupant_mass_kg") for r in rows}) > 1 else (
        "case_index")
    for name in controllers:
        mine = [r for r in rows if r["controller"] == name]
        means = _mean_by(mine, [x_name])
        xs = sorted(means, key=lambda k: float(k[0]))  # type: ignore[arg-type]
        ax.plot([float(k[0]) for k in xs], [means[k] for k in xs],  # type: ignore[arg-type]
                marker="o", label=name)
    ax.set_xlabel(x_name)
    ax.set_ylabel("head aw, Wk [m/s²]")
    ax.legend(fontsize=7)
    ax.set_title(f"{study.name}: head aw per controller")
    fig.tight_layout()
    fig.savefig(out_dir / "aw_vs_mass.png", dpi=100)
    plt.close(fig)
    figures.append("aw_vs_mass.png")
    pair = study.report.get("heatmap") or _varying(rows)[:2]
    target = study.report.get("controller") or next(
        (c for c in controllers if c != "passive"), controllers[0] if controllers else "")
    if isinstance(pair, list) and len(pair) == 2:
        mine = [r for r in rows if r["controller"] == target]
        means = _mean_by(mine, [str(pair[0]), str(pair[1])])
        cols = sorted({k[0] for k in means}, key=_order)
        lines_y = sorted({k[1] for k in means}, key=_order)
        grid = np.full((len(lines_y), len(cols)), np.nan)
        for (a, b), v in means.items():
            grid[lines_y.index(b), cols.index(a)] = v
        fig, ax = plt.subplots(figsize=(6, 4))
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(cols)), [_tick(x) for x in cols])
        ax.set_yticks(range(len(lines_y)), [_tick(y) for y in lines_y])
        ax.set_xlabel(str(pair[0]))
        ax.set_ylabel(str(pair[1]))
        fig.colorbar(image, label="head aw [m/s²]")
        ax.set_title(f"{target}: mean head aw")
        fig.tight_layout()
        fig.savefig(out_dir / "heatmap.png", dpi=100)
        plt.close(fig)
        figures.append("heatmap.png")
    red = reductions(rows)
    fig, ax = plt.subplots(figsize=(6, 4))
    for name in controllers:
        values = [100.0 * x for r, x in red if r["controller"] == name]
        if name != "passive" and values:
            ax.hist(values, bins=20, alpha=0.5, label=name)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("reduction of head aw vs passive 0 A [%] (positive = better)")
    ax.set_ylabel("cases")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "reductions.png", dpi=100)
    plt.close(fig)
    figures.append("reductions.png")
    lines = [f"# Study `{study.name}`: report", "", f"Table: `{results.name}` ({len(rows)} ok "
             "rows); summary: [summary.md](summary.md).", ""]
    lines += [f"![{f}]({f})" for f in figures]
    lines += ["", "## Worst case per controller (largest head aw)", "",
              "| controller | case | head aw [m/s²] | reproduce |", "|---|---|---|---|"]
    for name in controllers:
        mine = [r for r in rows if r["controller"] == name]
        worst = max(mine, key=lambda r: float(r["head_aw_m_s2"]))  # type: ignore[arg-type]
        lines.append(f"| {name} | {worst['case_id']} | {float(worst['head_aw_m_s2']):.4f} | "  # type: ignore[arg-type]
                     f"`{shlex.join(simulate_command(worst))}` |")
    losses = sorted(((x, r) for r, x in red
                     if x < -WORSE_TOLERANCE and r["controller"] != "passive"),
                    key=lambda pair: pair[0])
    lines += ["", "## Largest losses against passive 0 A", "",
              "| controller | case | reduction | reproduce |", "|---|---|---|---|"]
    for x, r in losses[:10]:
        lines.append(f"| {r['controller']} | {r['case_id']} | {100.0 * x:+.1f} % | "
                     f"`{shlex.join(simulate_command(r))}` |")
    path = out_dir / "report.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
