"""Figures of thesis chapters 2 and 3 as PNG files (matplotlib, Agg backend).

* ``fig2_2_sth.png``, ``fig2_3_dpm.png``, ``fig2_4_am.png``: seat-to-head transmissibility,
  driving-point impedance and apparent mass of the 4-DOF human (Eqs 2-19..2-21),
  magnitude and phase;
* ``fig3_2_weightings.png``: the Wan & Schimmels 1985 curve beside ISO 2631-1:1997 Wk at
  the 1/3-octave centres used by the objective;
* ``fig3_8_objective_vs_damping.png``: Eq. 3-25 against ``c_s`` (10-10000 N s/m) at
  ``k_s`` = 20 kN/m (case 4) for ``m_s`` = 10, 30, 50 kg, both weightings;
* ``fig3_9_objective_vs_stiffness.png``: Eq. 3-25 against ``k_s`` (20-500 kN/m) at the
  thesis's case-4 optimal damping (1081.62 / 774.68 N s/m), ``m_s`` = 10, 30, 50 kg;
* ``fig3_10_floor_to_head.png``: floor-to-head transmissibility (Eq. 3-23) of the four
  optimal designs per weighting against a rigid seat, and both weightings together.

All frequency axes are in Hz, accelerations in m/s^2.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from mreseat_design.passive_optimiser import STIFFNESS_UPPER_BOUND_N_PER_M, PassiveSeatDesign
from mreseat_design.passive_table_3_5 import TABLE_3_5, WEIGHTING_CASES, optimise_table_3_5
from mreseat_plant.models.human import (
    HEAD,
    apparent_mass,
    driving_point_impedance,
    seat_to_head_transmissibility,
)
from mreseat_plant.models.seat import passive_seat_model

__all__ = ["write_chapter_2_3_figures"]

_SEAT_MASSES_KG = (10.0, 30.0, 50.0)
_CASE4_STIFFNESS_N_PER_M = 20000.0
_WEIGHTING_TITLES = {
    "1985": "ISO 2631-1:1985 & ISO 2631-3:1985 (Wan & Schimmels)",
    "1997": "ISO 2631-1:1997 (Wk)",
}


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _bode(freq_hz: np.ndarray, values: np.ndarray, title: str, ylabel: str,
          path: Path) -> Path:
    fig, (ax_mag, ax_phase) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax_mag.plot(freq_hz, np.abs(values), color="C0", label="4-DOF model (Table 2.1)")
    ax_mag.set_ylabel(ylabel)
    ax_mag.set_title(title)
    peak = int(np.argmax(np.abs(values)))
    ax_mag.axvline(freq_hz[peak], color="0.6", ls=":",
                   label=f"peak {freq_hz[peak]:.2f} Hz")
    ax_mag.legend()
    ax_mag.grid(True, alpha=0.3)
    ax_phase.plot(freq_hz, np.degrees(np.angle(values)), color="C1")
    ax_phase.set_ylabel("phase [deg]")
    ax_phase.set_xlabel("frequency [Hz]")
    ax_phase.grid(True, alpha=0.3)
    return _save(fig, path)


def _human_figures(out: Path) -> list[Path]:
    freq = np.linspace(0.1, 20.0, 800)
    return [
        _bode(freq, seat_to_head_transmissibility(freq),
              "Fig. 2.2: seat-to-head transmissibility (Eq. 2-19)", "|STH| [-]",
              out / "fig2_2_sth.png"),
        _bode(freq, driving_point_impedance(freq),
              "Fig. 2.3: driving-point impedance (Eq. 2-20)", "|DPM| [N s/m]",
              out / "fig2_3_dpm.png"),
        _bode(freq, apparent_mass(freq), "Fig. 2.4: apparent mass (Eq. 2-21)", "|AM| [kg]",
              out / "fig2_4_am.png"),
    ]


def _weighting_figure(out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for half, marker in zip(WEIGHTING_CASES, ("o", "s"), strict=True):
        objective = half.objective()
        ax.loglog(objective.bands.centre_hz, objective.weighting_factors, marker=marker,
                  ms=4, label=f"{_WEIGHTING_TITLES[half.label]}, {half.low_hz:g}-"
                              f"{half.high_hz:g} Hz")
    ax.set_xlabel("1/3-octave centre frequency [Hz]")
    ax.set_ylabel("weighting factor [-]")
    ax.set_title("Fig. 3.2 / 3.7: weighting factors used in Eq. 3-25")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out / "fig3_2_weightings.png")


def _objective_vs_damping(out: Path) -> Path:
    damping = np.geomspace(10.0, 10000.0, 120)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, half, tag in zip(axes, WEIGHTING_CASES, ("(a)", "(b)"), strict=True):
        objective = half.objective()
        for mass in _SEAT_MASSES_KG:
            values = [objective.value(mass, _CASE4_STIFFNESS_N_PER_M, c) for c in damping]
            best = int(np.argmin(values))
            ax.semilogx(damping, values, label=f"m_s = {mass:g} kg (min near "
                                               f"{damping[best]:.0f} N s/m)")
        ref = next(r for r in TABLE_3_5 if r.label == half.label and r.case == 4)
        ax.axvline(ref.damping_n_s_per_m, color="0.5", ls="--",
                   label=f"thesis optimum {ref.damping_n_s_per_m:g} N s/m")
        ax.set_xlabel("seat damping c_s [N s/m]")
        ax.set_ylabel("objective F (Eq. 3-25) [m/s^2]")
        ax.set_title(f"{tag} {_WEIGHTING_TITLES[half.label]}\nk_s = 20 kN/m (case 4)",
                     fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
    fig.suptitle("Fig. 3.8: objective vs seat damping")
    return _save(fig, out / "fig3_8_objective_vs_damping.png")


def _objective_vs_stiffness(out: Path) -> Path:
    stiffness = np.linspace(_CASE4_STIFFNESS_N_PER_M, STIFFNESS_UPPER_BOUND_N_PER_M, 120)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, half, tag in zip(axes, WEIGHTING_CASES, ("(a)", "(b)"), strict=True):
        objective = half.objective()
        ref = next(r for r in TABLE_3_5 if r.label == half.label and r.case == 4)
        for mass in _SEAT_MASSES_KG:
            values = [objective.value(mass, k, ref.damping_n_s_per_m) for k in stiffness]
            ax.plot(stiffness / 1000.0, values, label=f"m_s = {mass:g} kg")
        ax.set_xlabel("seat stiffness k_s [kN/m]")
        ax.set_ylabel("objective F (Eq. 3-25) [m/s^2]")
        ax.set_title(f"{tag} {_WEIGHTING_TITLES[half.label]}\n"
                     f"c_s = {ref.damping_n_s_per_m:g} N s/m (thesis case-4 optimum)",
                     fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 3.9: objective vs seat stiffness")
    return _save(fig, out / "fig3_9_objective_vs_stiffness.png")


def _floor_to_head(out: Path, designs: Mapping[tuple[str, int], PassiveSeatDesign]) -> Path:
    freq = np.geomspace(0.1, 80.0, 600)
    rigid = np.abs(seat_to_head_transmissibility(freq))
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.6), sharey=True)
    styles = {"1997": "-", "1985": ":"}
    for ax, labels, tag in zip(axes, (("1985",), ("1997",), ("1985", "1997")),
                               ("(a)", "(b)", "(c)"), strict=True):
        for label in labels:
            for number in range(1, 5):
                design = designs.get((label, number))
                if design is None:
                    continue
                model = passive_seat_model(design.seat_mass_kg, design.stiffness_n_per_m,
                                           design.damping_n_s_per_m)
                head = np.abs(model.frequency_response(freq)[:, model.index(HEAD)])
                name = (f"{label} case {number}: k_s = {design.stiffness_n_per_m / 1000:g} "
                        f"kN/m, c_s = {design.damping_n_s_per_m:.0f} N s/m")
                ax.semilogx(freq, head, color=f"C{number - 1}", ls=styles[label],
                            label=name if len(labels) == 1 else None)
        if len(labels) > 1:
            for number in range(1, 5):
                ax.plot([], [], color=f"C{number - 1}", label=f"case {number}")
            for label in labels:
                ax.plot([], [], color="0.3", ls=styles[label], label=label)
        ax.semilogx(freq, rigid, color="k", lw=1.5, label="rigid seat (k_s -> inf) = STH")
        ax.set_xlabel("frequency [Hz]")
        ax.set_title(f"{tag} " + (" vs ".join(_WEIGHTING_TITLES[lb] for lb in labels)
                                  if len(labels) == 1 else "both (solid 1997, dotted 1985)"),
                     fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
    axes[0].set_ylabel("|x_head / x_floor| [-]")
    fig.suptitle("Fig. 3.10: cab-floor-to-head transmissibility of the optimal seats (Eq. 3-23)")
    return _save(fig, out / "fig3_10_floor_to_head.png")


def write_chapter_2_3_figures(
    out_dir: str | Path,
    designs: Mapping[tuple[str, int], PassiveSeatDesign] | None = None,
    *,
    n_starts: int = 12,
    seed: int = 0,
) -> list[Path]:
    """Write the chapter 2-3 figures as PNG into ``out_dir``; return the paths.

    Parameters
    ----------
    out_dir : str or Path
        Output directory, created if missing.
    designs : mapping, optional
        Optimal designs keyed by ``(label, case)`` as returned by
        :func:`~mreseat_design.passive_table_3_5.optimise_table_3_5`; optimised here
        (``n_starts``, ``seed``) when omitted.
    n_starts, seed : int
        Used only when ``designs`` is omitted.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if designs is None:
        designs = optimise_table_3_5(n_starts=n_starts, seed=seed)
    return [
        *_human_figures(out),
        _weighting_figure(out),
        _objective_vs_damping(out),
        _objective_vs_stiffness(out),
        _floor_to_head(out, designs),
    ]
