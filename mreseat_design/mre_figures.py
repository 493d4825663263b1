"""Chapter-4 figures as PNG: moduli vs B and f (Figs 4.2-4.9 model curves), B vs I
(Eq. 4-23), transmissibility family (Fig. 4.14) and the best-current map (section 5.5.1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mreseat_plant.mre.isolator import default_isolator
from mreseat_plant.mre.magnetic_circuit import (
    TABLE_4_3_GEOMETRY,
    TABLE_4_3_TURNS_PER_COIL,
    analyse_circuit,
)
from mreseat_plant.mre.material import TABLE_4_1_STRAIN_15, TABLE_4_2_STRAIN_30
from mreseat_plant.mre.suspension import best_current_map, transmissibility_family

__all__ = ["write_chapter_4_figures"]


def write_chapter_4_figures(out_dir: str | Path = "out/figures") -> list[Path]:
    """Write the chapter-4 PNG figures into ``out_dir``; returns the paths written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    materials = ((TABLE_4_1_STRAIN_15, "15 % strain (Table 4.1)"),
                 (TABLE_4_2_STRAIN_30, "30 % strain (Table 4.2)"))

    # Moduli vs B (Figs 4.2/4.3/4.6/4.7 model curves).
    b = np.linspace(0.0, 1.0, 101)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for col, (mat, title) in enumerate(materials):
        for f in (0.2, 1.0, 2.0, 5.0, 10.0):
            axes[0, col].plot(b, mat.storage_modulus_pa(b, f) / 1e3, label=f"{f:g} Hz")
            axes[1, col].plot(b, mat.loss_modulus_pa(b, f) / 1e3, label=f"{f:g} Hz")
        axes[0, col].set_title(title)
        axes[0, col].set_ylabel("G' [kPa]")
        axes[1, col].set_ylabel("G'' [kPa]")
        axes[1, col].set_xlabel("B [T]")
        for ax in axes[:, col]:
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
    fig.suptitle("MRE moduli vs flux density (thesis Eqs 4-1/4-2)")
    fig.tight_layout()
    paths.append(out / "ch4_moduli_vs_b.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    # Moduli vs f (Figs 4.4/4.5/4.8/4.9 model curves).
    freqs_hz = np.linspace(0.2, 10.0, 200)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for col, (mat, title) in enumerate(materials):
        for bt in (0.0, 0.2, 0.4, 0.6, 0.8, 1.0):
            axes[0, col].plot(freqs_hz, mat.storage_modulus_pa(bt, freqs_hz) / 1e3,
                              label=f"{bt:g} T")
            axes[1, col].plot(freqs_hz, mat.loss_modulus_pa(bt, freqs_hz) / 1e3,
                              label=f"{bt:g} T")
        axes[0, col].set_title(title)
        axes[0, col].set_ylabel("G' [kPa]")
        axes[1, col].set_ylabel("G'' [kPa]")
        axes[1, col].set_xlabel("frequency [Hz]")
        for ax in axes[:, col]:
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8, ncol=2)
    fig.suptitle("MRE moduli vs frequency (thesis Eqs 4-1/4-2)")
    fig.tight_layout()
    paths.append(out / "ch4_moduli_vs_freq.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    # B vs I (Eq. 4-23).
    current = np.linspace(0.0, 2.0, 41)
    with_1838 = analyse_circuit(TABLE_4_3_GEOMETRY, turns_per_coil=TABLE_4_3_TURNS_PER_COIL)
    with_eq47 = analyse_circuit(TABLE_4_3_GEOMETRY)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(current, 0.2705 * current, "k--", lw=2, label="thesis Eq. 4-23: B = 0.2705 I")
    ax.plot(current, with_1838.b_per_current_t_per_a * current,
            label=f"Eq. 4-9, 2 x 1838 turns: {with_1838.b_per_current_t_per_a:.4f} I")
    ax.plot(current, with_eq47.b_per_current_t_per_a * current,
            label=f"Eq. 4-9, Eq. 4-7 turns: {with_eq47.b_per_current_t_per_a:.4f} I")
    ax.set_xlabel("coil current I [A]")
    ax.set_ylabel("flux density in the MRE B [T]")
    ax.set_title("Table 4.3 isolator: B vs I (linear circuit)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "ch4_b_vs_current.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    # Transmissibility family (Fig. 4.14).
    iso = default_isolator()
    freq = np.geomspace(0.5, 80.0, 400)
    currents = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    family = transmissibility_family(currents, freq, iso)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, row in zip(currents, family, strict=True):
        ax.loglog(freq, row, label=f"I = {i:g} A")
    ax.axvspan(4.0, 10.0, color="0.9", zorder=0, label="4-10 Hz")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|X_head / X_floor| [-]")
    ax.set_title("Floor-to-head transmissibility, MRE seat (Fig. 4.14)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "ch4_transmissibility_family.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    # Best-current map.
    bmap = best_current_map(isolator=iso)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax1.semilogx(bmap.freq_hz, bmap.best_current_a, "C3")
    ax1.set_ylabel("best current [A]")
    ax1.set_title("Best constant current per frequency (min |X_head/X_floor|)")
    ax1.grid(True, which="both", alpha=0.3)
    ax2.loglog(bmap.freq_hz, bmap.min_transmissibility, "C3", label="best current")
    ax2.loglog(freq, family[0], "C0--", lw=1, label="0 A")
    ax2.loglog(freq, family[-1], "C4--", lw=1, label="2 A")
    ax2.set_xlabel("frequency [Hz]")
    ax2.set_ylabel("|X_head / X_floor| [-]")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "ch4_best_current_map.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    return paths
