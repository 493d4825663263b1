"""Figures of thesis section 5.6 (Figures 5.6-5.17): head acceleration, spectra, current.

For each excitation of section 5.6 (harmonics, random noise, harmonics + noise, bump) and
the three strategies (PSO-FNN, ON-OFF = on-off skyhook, passive 0 A):

* ``<excitation>_head_time.png``: head acceleration in time, unweighted and Wk-weighted
  (Figures 5.6, 5.9, 5.12, 5.15);
* ``<excitation>_head_spectrum.png``: amplitude spectrum of the head acceleration, with the
  4-10 Hz band the thesis highlights shaded (Figures 5.7, 5.10, 5.13, 5.16);
* ``<excitation>_current.png``: coil current of PSO-FNN and ON-OFF (Figures 5.8, 5.11, 5.14,
  5.17).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # the simulation stack is imported when the figures are made
    from mreseat_control.psofnn.parameters import PsoFnnParameters
    from mreseat_plant.simulation.config import SimulationConfig

__all__ = ["SECTION_5_6_EXCITATIONS", "write_section_5_6_figures"]

SECTION_5_6_EXCITATIONS: dict[str, tuple[float, str]] = {
    "bell412": (10.0, "superimposed harmonics (5.6.1)"),
    "noise": (10.0, "random noise 0.223 m/s^2 rms (5.6.2)"),
    "bell412-noise": (10.0, "harmonics + random noise (5.6.3)"),
    "bump": (2.0, "bump shock, Eq. 5-52 (5.6.4)"),
}

_STYLE = {"PSO-FNN": ("tab:blue", "-"), "ON-OFF": ("tab:red", "--"),
          "Passive": ("0.3", ":")}


def _amplitude_spectrum(x: np.ndarray, fs_hz: float) -> tuple[np.ndarray, np.ndarray]:
    n = x.size
    window = np.hanning(n)
    spec = np.abs(np.fft.rfft(x * window)) * 2.0 / window.sum()
    return np.fft.rfftfreq(n, 1.0 / fs_hz), spec


def write_section_5_6_figures(out_dir: str | Path = "out/figures", *, seed: int = 0,
                              parameters: PsoFnnParameters | None = None,
                              config: SimulationConfig | None = None,
                              show_window_s: float | None = 2.0) -> list[Path]:
    """Simulate the section 5.6 cases and write their figures as PNG; returns the paths.

    Parameters
    ----------
    out_dir
        Output directory (created).
    seed
        Noise seed.
    parameters
        PSO-FNN parameters (default: the packaged trained file).
    config
        Simulation switches.
    show_window_s
        Time histories show the last ``show_window_s`` seconds of the 10 s records (all of
        the bump record); None shows everything.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mreseat_control.passive import PassiveController
    from mreseat_control.psofnn.controller import PsoFnnController
    from mreseat_control.psofnn.parameters import load_parameters
    from mreseat_control.skyhook import SkyhookController
    from mreseat_iso2631 import apply_weighting
    from mreseat_plant.excitation.profiles import make_excitation
    from mreseat_plant.simulation.run import simulate

    params = parameters if parameters is not None else load_parameters()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for name, (duration, title) in SECTION_5_6_EXCITATIONS.items():
        ex = make_excitation(name, duration, 1000.0, seed)
        runs = {
            "PSO-FNN": simulate(ex, PsoFnnController(params), config),
            "ON-OFF": simulate(ex, SkyhookController(), config),
            "Passive": simulate(ex, PassiveController(0.0), config),
        }
        t = ex.time_s
        if show_window_s is not None and name != "bump":
            shown = t >= t[-1] - show_window_s
        else:
            shown = np.ones_like(t, dtype=bool)

        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for case, res in runs.items():
            colour, ls = _STYLE[case]
            head = res.head_accel_m_per_s2
            axes[0].plot(t[shown], head[shown], color=colour, ls=ls, lw=0.9, label=case)
            axes[1].plot(t[shown], apply_weighting(head, res.fs_hz, "Wk")[shown], color=colour,
                         ls=ls, lw=0.9, label=case)
        axes[0].set_ylabel("head acceleration [m/s$^2$]")
        axes[1].set_ylabel("Wk-weighted [m/s$^2$]")
        axes[1].set_xlabel("time [s]")
        axes[0].set_title(f"Head acceleration, {title}")
        axes[0].legend(loc="upper right")
        for ax in axes:
            ax.grid(alpha=0.3)
        fig.tight_layout()
        paths.append(out / f"section_5_6_{name}_head_time.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)

        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        top = [0.0, 0.0]
        for case, res in runs.items():
            colour, ls = _STYLE[case]
            head = res.head_accel_m_per_s2
            f, a = _amplitude_spectrum(head, res.fs_hz)
            fw, aw = _amplitude_spectrum(apply_weighting(head, res.fs_hz, "Wk"), res.fs_hz)
            axes[0].plot(f, a, color=colour, ls=ls, lw=0.9, label=case)
            axes[1].plot(fw, aw, color=colour, ls=ls, lw=0.9, label=case)
            top = [max(top[0], float(a.max())), max(top[1], float(aw.max()))]
        for ax, peak in zip(axes, top, strict=True):
            ax.set_ylim(peak * 1e-5, peak * 2.0)
            ax.axvspan(4.0, 10.0, color="gold", alpha=0.15, lw=0)
            ax.set_xlim(0.5, 50.0)
            ax.set_yscale("log")
            ax.grid(alpha=0.3, which="both")
        axes[0].set_ylabel("amplitude [m/s$^2$]")
        axes[1].set_ylabel("Wk-weighted amplitude [m/s$^2$]")
        axes[1].set_xlabel("frequency [Hz] (4-10 Hz shaded)")
        axes[0].set_title(f"Head acceleration spectrum, {title}")
        axes[0].legend(loc="upper right")
        fig.tight_layout()
        paths.append(out / f"section_5_6_{name}_head_spectrum.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(8, 3.5))
        for case in ("ON-OFF", "PSO-FNN"):
            colour, ls = _STYLE[case]
            res = runs[case]
            ax.plot(t[shown], res.coil_current_a[shown], color=colour, ls=ls, lw=0.9,
                    label=f"{case} (mean {np.mean(res.coil_current_a):.3f} A)")
        ax.set_ylim(-0.1, 2.1)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("coil current [A]")
        ax.set_title(f"Control current, {title}")
        ax.legend(loc="center right")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        paths.append(out / f"section_5_6_{name}_current.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths
