"""What a report says about its runs, computed without ROS or plotting (:func:`analyse`).

* ISO 2631-1 per channel (floor, seat, head; Wk, thesis Eqs 3-1..3-4): a_w, MTVV, VDV, crest
  factor, the method the standard asks for, the comfort reaction of Table 3.1.
* The comparison between runs: the change of each run's values against a reference run
  (the first, or a passive 0 A run).
* Transmissibility from the data (H1 = P_xy / P_xx, Welch/CSD; floor to seat and floor to
  head) beside the model's at the run's mean current.
* Flags: anything abnormal (WARN/ERROR in ``/diagnostics``, nonzero fault counters, lost
  messages, MRE strain beyond its tested range, empty topics) for the box at the top.

Which method (ISO 2631-1:1997 6.2.1 and 6.3.3): the basic method (weighted rms a_w) applies
for a crest factor <= 9; above 9 the standard asks for the additional methods (running rms /
MTVV and VDV). With a crest factor <= 9 it still advises them where MTVV / a_w > 1.5 or
VDV / (a_w T^1/4) > 1.75.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from mreseat.bags.diagnostics import last_by_node, worst_by_node
from mreseat.report.data import RunData
from mreseat_core.errors import ParameterError
from mreseat_iso2631 import Iso2631Result, evaluate

__all__ = ["CHANNELS", "ChannelRow", "ComparisonEntry", "Flag", "ReportContent",
           "Transmissibility", "analyse", "iso_method", "transmissibility"]

CHANNELS = ("floor", "seat", "head")
CREST_FACTOR_LIMIT = 9.0
MTVV_RATIO_LIMIT = 1.5
VDV_RATIO_LIMIT = 1.75
MODEL_MRE_FREQ_HZ = 10.0
"""MRE moduli frequency of the plant's constant k, c (SimulationConfig's default)."""

FAULT_COUNTERS = (
    "bad_messages", "deadline_misses", "late_replies", "late_command_replies",
    "late_commands", "expired_replies", "expired_commands", "unmatched_replies",
    "unmatched_commands", "floor_underruns", "overflow_samples", "rejected_floor_chunks",
    "rejected_floor_samples", "silences_coil_driver", "silences_controller",
    "silences_excitation", "over_limit_currents", "lost_states", "state_gaps", "bad_stamps",
    "rejected_commands", "out_of_range_commands", "non_finite_commands", "malformed_commands",
    "held_currents", "held_commands", "missing_commands",
)
"""``/diagnostics`` counters of the nodes that are 0 in a healthy run (and every
``<input>_rate_limited``: messages dropped over an input's rate)."""

Reference = Literal["first", "passive"]


@dataclass(frozen=True, slots=True)
class ChannelRow:
    """ISO 2631-1 values of one channel of one run."""

    run: str
    channel: str
    iso: Iso2631Result
    method: str


@dataclass(frozen=True, slots=True)
class ComparisonEntry:
    """One run against the reference run (negative change = less vibration)."""

    run: str
    reference: str
    head_aw_m_s2: float
    head_aw_change_pct: float
    seat_aw_change_pct: float
    head_vdv_change_pct: float
    head_mtvv_change_pct: float
    mean_current_a: float
    strain_peak: float


@dataclass(frozen=True, slots=True)
class Transmissibility:
    """Floor-to-seat and floor-to-head |H| estimated from the data and from the model."""

    run: str
    freq_hz: NDArray[np.float64]
    seat_data: NDArray[np.float64]
    head_data: NDArray[np.float64]
    seat_coherence: NDArray[np.float64]
    head_coherence: NDArray[np.float64]
    model_current_a: float
    seat_model: NDArray[np.float64]
    """|X_seat/X_floor| with the MRE's k, c at :data:`MODEL_MRE_FREQ_HZ` (as simulated)."""
    head_model: NDArray[np.float64]
    seat_model_dynamic: NDArray[np.float64]
    """The same with G'(f), G''(f) at every frequency (Figure 4.14's model)."""
    head_model_dynamic: NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Flag:
    """One abnormal finding for the box at the top of the report."""

    level: Literal["ERROR", "WARN", "NOTE"]
    run: str
    text: str


@dataclass(frozen=True, slots=True)
class ReportContent:
    """Everything the HTML and Markdown writers print (figures are drawn from ``runs``)."""

    runs: tuple[RunData, ...]
    channels: tuple[ChannelRow, ...]
    comparison: tuple[ComparisonEntry, ...]
    reference: str
    transmissibility: tuple[Transmissibility, ...]
    flags: tuple[Flag, ...]
    diagnostics: dict[str, list[dict[str, str]]]
    """Per run: one row per node (worst level, last message, latencies, counters)."""


def iso_method(iso: Iso2631Result) -> str:
    """The evaluation method ISO 2631-1 6.2.1/6.3.3 asks for (see the module docstring)."""
    if iso.crest_factor > CREST_FACTOR_LIMIT:
        return (f"additional methods (MTVV, VDV): crest factor {iso.crest_factor:.1f} > "
                f"{CREST_FACTOR_LIMIT:g}")
    reasons = []
    if iso.mtvv_ratio > MTVV_RATIO_LIMIT:
        reasons.append(f"MTVV/a_w {iso.mtvv_ratio:.2f} > {MTVV_RATIO_LIMIT:g}")
    if iso.vdv_ratio > VDV_RATIO_LIMIT:
        reasons.append(f"VDV/(a_w T^1/4) {iso.vdv_ratio:.2f} > {VDV_RATIO_LIMIT:g}")
    if reasons:
        return "basic (a_w) plus additional methods: " + ", ".join(reasons)
    return f"basic (a_w): crest factor {iso.crest_factor:.1f} <= {CREST_FACTOR_LIMIT:g}"


def _welch_segment(n: int, fs_hz: float) -> int:
    """Welch segment: the power of 2 of at least 4 s (<= 0.25 Hz resolution), halved until
    the record holds at least 4 half-overlapping segments."""
    nperseg = 1 << max(math.ceil(math.log2(4.0 * fs_hz)), 4)
    while nperseg > 16 and n < 2.5 * nperseg:
        nperseg //= 2
    return nperseg


def transmissibility(run: RunData, *, f_high_hz: float = 40.0) -> Transmissibility:
    """H1 estimates ``|P_floor,y / P_floor,floor|`` (Hann, 50 % overlap) beside the model.

    The model is the 6-DOF human/seat/MRE system of thesis section 4.4 at the run's mean
    measured current (clipped to the isolator's range).
    """
    from mreseat_plant.models.human import HEAD
    from mreseat_plant.models.seat import SEAT
    from mreseat_plant.mre.isolator import default_isolator
    from mreseat_plant.mre.suspension import (
        floor_to_head_transmissibility,
        floor_to_seat_transmissibility,
        mre_seat_at_current,
    )

    fs = run.fs_hz
    nperseg = _welch_segment(run.time_s.size, fs)
    x = run.floor_accel_m_per_s2
    freq, pxx = signal.welch(x, fs, nperseg=nperseg)
    keep = (freq > 0) & (freq <= f_high_hz)
    out: dict[str, NDArray[np.float64]] = {}
    for name, y in (("seat", run.seat_accel_m_per_s2), ("head", run.head_accel_m_per_s2)):
        _, pxy = signal.csd(x, y, fs, nperseg=nperseg)
        _, pyy = signal.welch(y, fs, nperseg=nperseg)
        with np.errstate(divide="ignore", invalid="ignore"):
            out[name] = np.abs(pxy / pxx)[keep]
            out[f"{name}_coh"] = (np.abs(pxy) ** 2 / (pxx * pyy))[keep]
    f = freq[keep]
    iso = default_isolator()
    current = float(np.clip(run.mean_current_a, 0.0, iso.max_current_a))
    model = mre_seat_at_current(current, MODEL_MRE_FREQ_HZ)
    response = model.frequency_response(f)
    return Transmissibility(
        run=run.label, freq_hz=f, seat_data=out["seat"], head_data=out["head"],
        seat_coherence=np.nan_to_num(out["seat_coh"]),
        head_coherence=np.nan_to_num(out["head_coh"]), model_current_a=current,
        seat_model=np.abs(response[:, model.index(SEAT)]),
        head_model=np.abs(response[:, model.index(HEAD)]),
        seat_model_dynamic=np.abs(floor_to_seat_transmissibility(current, f)),
        head_model_dynamic=np.abs(floor_to_head_transmissibility(current, f)))


def _change_pct(value: float, reference: float) -> float:
    return 100.0 * (value - reference) / reference if reference else math.nan


def _reference_index(runs: tuple[RunData, ...], reference: Reference) -> int:
    if reference == "passive":
        for i, run in enumerate(runs):
            if run.controller.startswith("passive") and abs(run.mean_current_a) < 1e-9:
                return i
    return 0


def _diagnostic_rows(run: RunData) -> list[dict[str, str]]:
    worst = worst_by_node(list(run.diagnostics))
    rows = []
    for node, last in last_by_node(list(run.diagnostics)).items():
        v = last.values
        faults = {key: value for key, value in v.items()
                  if (key in FAULT_COUNTERS or key.endswith("_rate_limited"))
                  and value not in ("0", "")}

        def ms(key: str, values: dict[str, str] = v) -> str:
            try:
                value = float(values.get(key, "nan"))
            except ValueError:
                return "-"
            return f"{1e3 * value:.3f}" if math.isfinite(value) else "-"

        rows.append({
            "node": node, "level": worst[node].level,
            "message": worst[node].message or last.message,
            "latency_p50_ms": ms("latency_p50_s"), "latency_p99_ms": ms("latency_p99_s"),
            "latency_max_ms": ms("latency_max_s"),
            "deadline_misses": v.get("deadline_misses", "-"),
            "late": str(sum(int(v.get(k, "0") or 0) for k in FAULT_COUNTERS
                            if k.startswith("late_") and v.get(k, "0").isdigit())),
            "bad_messages": v.get("bad_messages", "-"),
            "faults": ", ".join(f"{k}={n}" for k, n in faults.items()) or "none",
        })
    return rows


def _flags(run: RunData, rows: list[dict[str, str]], head: Iso2631Result) -> list[Flag]:
    flags: list[Flag] = []
    worst = worst_by_node(list(run.diagnostics))
    for node, entry in worst.items():
        if entry.level in ("WARN", "ERROR", "STALE") or entry.level.startswith("LEVEL"):
            level: Literal["ERROR", "WARN"] = "ERROR" if entry.level == "ERROR" else "WARN"
            at = (entry.log_time_ns - run.diagnostics[0].log_time_ns) * 1e-9
            flags.append(Flag(level, run.label, f"{node} reported {entry.level} "
                              f"({entry.message or 'no message'}) at t = {at:.2f} s"))
    for row in rows:
        if row["faults"] != "none":
            flags.append(Flag("WARN", run.label, f"{row['node']}: {row['faults']}"))
    if run.lost_states:
        flags.append(Flag("WARN", run.label, f"{run.lost_states} suspension/state messages "
                          "lost (gaps in the step stamps)"))
    strain_peak = float(np.max(run.mre_strain))
    if strain_peak > run.mre_strain_limit:
        flags.append(Flag("WARN", run.label, f"MRE strain peaks at {100 * strain_peak:.1f} %, "
                          f"beyond the {100 * run.mre_strain_limit:.0f} % tested range"))
    empty = sorted(name for name, count in run.topic_counts.items() if count == 0)
    if empty:
        flags.append(Flag("NOTE", run.label, f"topics recorded with 0 messages: "
                          f"{', '.join(empty)}"))
    if run.kind == "bag" and not run.diagnostics:
        flags.append(Flag("NOTE", run.label, "the bag holds no /diagnostics"))
    if head.crest_factor > CREST_FACTOR_LIMIT:
        flags.append(Flag("NOTE", run.label, f"head crest factor {head.crest_factor:.1f} > 9: "
                          "judge by MTVV and VDV (ISO 2631-1 6.3)"))
    return flags


def analyse(runs: Sequence[RunData], *,
            reference: Reference = "passive") -> ReportContent:
    """The content of the report of ``runs`` (``reference``: the run the others are compared
    with: ``"passive"`` = the first passive 0 A run, else the first run).

    Raises
    ------
    ParameterError
        No runs, or a run too short or too slowly sampled for ISO 2631 (>= 500 Hz for Wk).
    """
    all_runs = tuple(runs)
    if not all_runs:
        msg = "no runs to report; expected at least one RUN"
        raise ParameterError(msg)
    labels = [run.label for run in all_runs]
    if len(set(labels)) != len(labels):
        msg = f"run labels {labels} repeat; give each RUN a distinct name"
        raise ParameterError(msg)
    channels: list[ChannelRow] = []
    heads: list[Iso2631Result] = []
    seats: list[Iso2631Result] = []
    flags: list[Flag] = []
    diagnostics: dict[str, list[dict[str, str]]] = {}
    for run in all_runs:
        values = {"floor": run.floor_accel_m_per_s2, "seat": run.seat_accel_m_per_s2,
                  "head": run.head_accel_m_per_s2}
        for channel in CHANNELS:
            try:
                iso = evaluate(values[channel], run.fs_hz, "Wk")
            except ParameterError as err:
                msg = f"run {run.label!r}, {channel}: {err}"
                raise ParameterError(msg) from err
            channels.append(ChannelRow(run.label, channel, iso, iso_method(iso)))
        heads.append(channels[-1].iso)
        seats.append(channels[-2].iso)
        diagnostics[run.label] = _diagnostic_rows(run)
        flags += _flags(run, diagnostics[run.label], heads[-1])
    ref = _reference_index(all_runs, reference)
    comparison = tuple(
        ComparisonEntry(
            run=run.label, reference=all_runs[ref].label, head_aw_m_s2=head.aw_m_s2,
            head_aw_change_pct=_change_pct(head.aw_m_s2, heads[ref].aw_m_s2),
            seat_aw_change_pct=_change_pct(seat.aw_m_s2, seats[ref].aw_m_s2),
            head_vdv_change_pct=_change_pct(head.vdv_m_s175, heads[ref].vdv_m_s175),
            head_mtvv_change_pct=_change_pct(head.mtvv_m_s2, heads[ref].mtvv_m_s2),
            mean_current_a=run.mean_current_a, strain_peak=float(np.max(run.mre_strain)))
        for run, head, seat in zip(all_runs, heads, seats, strict=True))
    order = {"ERROR": 0, "WARN": 1, "NOTE": 2}
    return ReportContent(
        runs=all_runs, channels=tuple(channels), comparison=comparison,
        reference=all_runs[ref].label,
        transmissibility=tuple(transmissibility(run) for run in all_runs),
        flags=tuple(sorted(flags, key=lambda f: order[f.level])), diagnostics=diagnostics)
