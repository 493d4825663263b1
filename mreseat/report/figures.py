"""The report's figures as PNG bytes (matplotlib, Agg backend; embedded as base64 later).

One :class:`Figure` per picture: its id (the HTML anchor and the PNG name), title, caption
and the PNG. Time histories are one figure per run; spectra, transmissibility, currents and
strain put every run in one figure so runs compare at a glance.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from typing import Any

import numpy as np

from mreseat.report.analysis import MODEL_MRE_FREQ_HZ, ReportContent
from mreseat.report.data import RunData
from mreseat_iso2631 import PREFERRED_CENTRES_HZ, apply_weighting, third_octave_rms
from mreseat_iso2631.weighting import weighting_magnitude

__all__ = ["Figure", "band_range_hz", "draw_figures"]

_DPI = 90
MIN_COHERENCE = 0.5
"""Transmissibility estimates below this coherence are not drawn (noise, not transfer)."""
_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf")


@dataclass(frozen=True, slots=True)
class Figure:
    """One picture of the report."""

    figure_id: str
    title: str
    caption: str
    png: bytes


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(fig: Any) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=_DPI, bbox_inches="tight")
    _pyplot().close(fig)
    return buffer.getvalue()


def _colour(i: int) -> str:
    return _COLOURS[i % len(_COLOURS)]


def band_range_hz(duration_s: float, fs_hz: float) -> tuple[float, float]:
    """Lowest and highest 1/3-octave centre a record resolves: the lowest band at least one
    FFT bin wide (width 0.2308 f_m >= 1/T), the highest at most 80 Hz below Nyquist."""
    centres = np.array(sorted(PREFERRED_CENTRES_HZ.values()), dtype=float)
    low = centres[centres >= max(0.5, 1.05 / (0.2308 * duration_s))]
    high = centres[(centres <= 80.0) & (centres * 1.13 < fs_hz / 2.0)]
    return float(low[0]), float(high[-1])


def _octave_ticks(ax: Any, low_hz: float, high_hz: float) -> None:
    _log_ticks(ax, (0.5, 1, 2, 4, 8, 16, 31.5, 63), low_hz, high_hz)


def _log_ticks(ax: Any, candidates: tuple[float, ...], low_hz: float, high_hz: float) -> None:
    """Plain-number ticks on a log frequency axis (no 2x10^0 labels)."""
    from matplotlib.ticker import FixedLocator, NullLocator

    ticks = [f for f in candidates if low_hz <= f <= high_hz * 1.01]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xticklabels([f"{f:g}" for f in ticks])


def _time_history(run: RunData, index: int) -> Figure:
    plt = _pyplot()
    weighted = apply_weighting(run.head_accel_m_per_s2, run.fs_hz, "Wk")
    panels = (("floor", run.floor_accel_m_per_s2), ("seat", run.seat_accel_m_per_s2),
              ("head", run.head_accel_m_per_s2), ("head, Wk-weighted", weighted))
    fig, axes = plt.subplots(4, 1, figsize=(9, 5.2), sharex=True)
    for ax, (name, values) in zip(axes, panels, strict=True):
        ax.plot(run.time_s, values, lw=0.6, color=_colour(index))
        ax.set_ylabel(f"{name}\n[m/s²]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{run.label}: vertical acceleration", fontsize=10)
    return Figure(f"time-{index}", f"Time histories: {run.label}",
                  "Floor, seat and head acceleration and the Wk-weighted head acceleration "
                  "(ISO 2631-1, causal digital filter).", _png(fig))


def _bands(runs: tuple[RunData, ...]) -> Figure:
    plt = _pyplot()
    low = max(band_range_hz(run.duration_s, run.fs_hz)[0] for run in runs)
    high = min(band_range_hz(run.duration_s, run.fs_hz)[1] for run in runs)
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6), sharey=True)
    centres = None
    for ax, channel in zip(axes, ("floor", "seat", "head"), strict=True):
        for i, run in enumerate(runs):
            values = getattr(run, f"{channel}_accel_m_per_s2")
            spectrum = third_octave_rms(values, run.fs_hz, f_low_hz=low, f_high_hz=high)
            centres = spectrum.centre_freq_hz
            rms = np.where(spectrum.rms_m_s2 > 0, spectrum.rms_m_s2, np.nan)
            ax.step(centres, rms, where="mid", color=_colour(i), lw=1.1, label=run.label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        _octave_ticks(ax, low, high)
        ax.set_title(channel, fontsize=9)
        ax.set_xlabel("1/3-octave centre [Hz]")
        ax.grid(alpha=0.3, which="both")
        twin = ax.twinx()
        if centres is not None:
            f = np.geomspace(centres[0], centres[-1], 200)
            twin.plot(f, weighting_magnitude("Wk", f), color="0.4", ls="--", lw=1.0,
                      label="Wk")
        twin.set_ylim(0, 1.2)
        if channel == "head":
            twin.set_ylabel("Wk weighting factor [-]", fontsize=8)
        else:
            twin.set_yticklabels([])
    axes[0].set_ylabel("band rms [m/s²]")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("1/3-octave band rms (IEC 61260 base-10 bands) and the Wk weighting (dashed)",
                 fontsize=10)
    return Figure("bands", "1/3-octave band spectra",
                  f"Band rms by FFT band integration, {low:g}-{high:g} Hz, with the ISO 2631-1 "
                  "Wk weighting factor on the right axis.", _png(fig))


def _transmissibility(content: ReportContent) -> Figure:
    plt = _pyplot()
    f_low = min(float(tr.freq_hz[0]) for tr in content.transmissibility)
    f_high = max(float(tr.freq_hz[-1]) for tr in content.transmissibility)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4), sharey=True, layout="constrained")
    for ax, name in zip(axes, ("seat", "head"), strict=True):
        for i, tr in enumerate(content.transmissibility):
            coherent = getattr(tr, f"{name}_coherence") >= MIN_COHERENCE
            data = np.where(coherent, getattr(tr, f"{name}_data"), np.nan)
            ax.plot(tr.freq_hz, data, color=_colour(i), lw=1.2, label=f"{tr.run}: data (H1)")
            ax.plot(tr.freq_hz, getattr(tr, f"{name}_model"), color=_colour(i), lw=1.0,
                    ls="--", label=f"model at {tr.model_current_a:.2f} A")
            ax.plot(tr.freq_hz, getattr(tr, f"{name}_model_dynamic"), color=_colour(i),
                    lw=0.8, ls=":", label="model, G'(f), G''(f)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        _log_ticks(ax, (0.5, 1, 2, 5, 10, 20, 40), f_low, f_high)
        ax.set_xlabel("frequency [Hz]")
        ax.set_title(f"floor to {name}", fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("|transmissibility| [-]")
    fig.legend(*axes[0].get_legend_handles_labels(), fontsize=7, loc="outside right center")
    return Figure("transmissibility", "Transmissibility: data and model",
                  "H1 estimate |P_xy / P_xx| (Welch, Hann, 50 % overlap) from the recorded "
                  f"floor, seat and head acceleration, drawn where the coherence is >= "
                  f"{MIN_COHERENCE:g}; dashed: the 6-DOF model of thesis "
                  f"section 4.4 at the run's mean current with the MRE's k, c at "
                  f"{MODEL_MRE_FREQ_HZ:g} Hz (as the plant simulates); dotted: the same with "
                  "the frequency-dependent G'(f), G''(f) (Figure 4.14).", _png(fig))


def _currents(runs: tuple[RunData, ...]) -> Figure:
    plt = _pyplot()
    fig, axes = plt.subplots(len(runs), 1, figsize=(9, 1.2 + 1.7 * len(runs)), sharex=True,
                             squeeze=False)
    for i, (ax, run) in enumerate(zip(axes[:, 0], runs, strict=True)):
        t_cmd = np.arange(run.command_current_a.size) / run.fs_hz
        ax.plot(run.time_s, run.measured_current_a, color=_colour(i), lw=1.2,
                label="measured")
        ax.plot(t_cmd, run.command_current_a, color="0.3", lw=0.6, ls="--", label="command")
        ax.set_title(run.label, fontsize=8, loc="left")
        ax.set_ylabel("current [A]", fontsize=8)
        ax.set_ylim(-0.1, max(2.1, float(np.max(run.command_current_a, initial=0)) + 0.1))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle("Coil current: command and measured", fontsize=10)
    return Figure("currents", "Coil command and measured current",
                  "The controller's command (dashed) and the current that acted in each "
                  "plant step (colour).", _png(fig))


def _strain(runs: tuple[RunData, ...]) -> Figure:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 3))
    for i, run in enumerate(runs):
        ax.plot(run.time_s, 100 * run.mre_strain, color=_colour(i), lw=0.7, label=run.label)
    limit = 100 * runs[0].mre_strain_limit
    ax.axhline(limit, color="k", ls="--", lw=1.0, label=f"tested range {limit:.0f} %")
    ax.set_ylim(0, max(limit * 1.15, 100 * max(float(np.max(r.mre_strain)) for r in runs)))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("MRE shear strain [%]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    return Figure("strain", "MRE strain against its tested range",
                  "|deflection| / pad thickness; the material was tested up to 30 % shear "
                  "strain (thesis section 4.4.2).", _png(fig))


def draw_figures(content: ReportContent) -> list[Figure]:
    """Every figure of the report, in page order."""
    runs = content.runs
    figures = [_time_history(run, i) for i, run in enumerate(runs)]
    figures += [_bands(runs), _transmissibility(content), _currents(runs), _strain(runs)]
    return figures
