"""The figure of the optimal current beside the suspension's states (for the causal laws).

:func:`write_limit_figure` replays a :class:`~mreseat_control.optimal.limit.SemiActiveLimit`
in the ordinary engine and plots, over a window of the record (default 1 s): the applied
coil current; the seat-floor deflection ``x_s - x_0`` and the MRE deflection ``x_c - x_0``;
the seat-floor velocity ``v_s - v_0`` and the product ``(x_s - x_0)(v_s - v_0)`` (the sign
stiffness switching uses); the head acceleration with the limit and at passive 0 A.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from mreseat_control.optimal.limit import SemiActiveLimit
    from mreseat_plant.excitation.profiles import FloorExcitation
    from mreseat_plant.simulation.config import SimulationConfig

__all__ = ["write_limit_figure"]


def write_limit_figure(path: str | Path, excitation: FloorExcitation, limit: SemiActiveLimit,
                       config: SimulationConfig | None = None, *,
                       window_s: tuple[float, float] = (4.0, 5.0)) -> Path:
    """Write the PNG figure (see the module docstring) and return its path.

    ``window_s`` [s] is clipped to the record.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mreseat_control.bound import TrajectoryController
    from mreseat_control.passive import PassiveController
    from mreseat_plant.simulation.run import simulate

    run = simulate(excitation, TrajectoryController(limit.currents_a, name="limit"), config)
    passive = simulate(excitation, PassiveController(0.0), config)
    t = run.time_s
    lo, hi = max(window_s[0], 0.0), min(window_s[1], float(t[-1]))
    sel = (t >= lo) & (t <= hi)
    x_rel = run.displacement("seat") - excitation.displacement_m
    v_rel = run.relative_velocity_m_per_s
    fig, axes = plt.subplots(4, 1, figsize=(9.0, 9.0), sharex=True)
    axes[0].step(t[sel], run.coil_current_a[sel], where="pre", color="k", lw=0.9)
    axes[0].set_ylabel("coil current [A]")
    axes[0].set_title(f"semi-active limit, {excitation.name}: Wk aw {limit.value:.4f} m/s² "
                      f"(passive 0 A {_aw(passive):.4f})")
    axes[1].plot(t[sel], 1e3 * x_rel[sel], label="seat - floor")
    axes[1].plot(t[sel], 1e3 * run.mre_deflection_m[sel], label="MRE (connector - floor)")
    axes[1].set_ylabel("deflection [mm]")
    axes[1].legend(loc="upper right", fontsize=8)
    axes[2].plot(t[sel], 1e3 * v_rel[sel], label="seat - floor velocity [mm/s]")
    product = x_rel * v_rel
    scale = np.max(np.abs(v_rel[sel])) / max(float(np.max(np.abs(product[sel]))), 1e-30)
    axes[2].plot(t[sel], scale * 1e3 * product[sel], lw=0.8,
                 label="(x_s - x_0)(v_s - v_0), scaled")
    axes[2].axhline(0.0, color="0.6", lw=0.5)
    axes[2].set_ylabel("velocity [mm/s]")
    axes[2].legend(loc="upper right", fontsize=8)
    axes[3].plot(t[sel], passive.head_accel_m_per_s2[sel], color="0.6", lw=0.8,
                 label="passive 0 A")
    axes[3].plot(t[sel], run.head_accel_m_per_s2[sel], color="C3", lw=0.9, label="limit")
    axes[3].set_ylabel("head accel. [m/s²]")
    axes[3].set_xlabel("time [s]")
    axes[3].legend(loc="upper right", fontsize=8)
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _aw(result: object) -> float:
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.results import SimulationResult

    assert isinstance(result, SimulationResult)
    return compute_metrics(result).head_aw_m_s2
