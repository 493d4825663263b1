"""Metrics of one run: ISO 2631-1 head values, unweighted rms/peak, MRE strain, coil effort."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from mreseat_core.validation import require_non_negative
from mreseat_iso2631 import evaluate
from mreseat_plant.simulation.results import SimulationResult

__all__ = ["RunMetrics", "compute_metrics"]


@dataclass(frozen=True, slots=True)
class RunMetrics:
    """The per-run figures of ``mreseat simulate --json`` (keys are the field names)."""

    head_aw_m_s2: float
    """Wk-weighted rms of the head acceleration [m/s^2] (ISO 2631-1 6.4.2, thesis Eq. 3-1)."""
    head_mtvv_m_s2: float
    """Maximum transient vibration value, 1 s running rms [m/s^2] (Eq. 3-2/3-3)."""
    head_vdv_m_s175: float
    """Vibration dose value [m/s^1.75] (Eq. 3-4)."""
    head_rms_m_s2: float
    """Unweighted rms of the head acceleration [m/s^2]."""
    head_peak_m_s2: float
    """Largest |head acceleration| [m/s^2]."""
    mre_strain_peak: float
    """Largest MRE shear strain [-] (limit 0.30)."""
    mean_current_a: float
    """Time mean of the coil current over the run's steps [A] (end-of-step currents)."""
    current_sq_mean_a2: float
    """Time mean of the coil current squared [A^2] (coil I^2 R effort per ohm)."""

    def as_dict(self) -> dict[str, float]:
        """Plain dict of the fields."""
        return asdict(self)


def compute_metrics(result: SimulationResult, *, discard_s: float = 0.0) -> RunMetrics:
    """Metrics of a run; ``discard_s`` [s] of the start are left out of every figure.

    The weighting filter runs over the whole record first (ISO 2631-1 evaluation via
    :func:`mreseat_iso2631.evaluate`, which drops ``discard_s`` after filtering).
    """
    discard = require_non_negative("discard_s", discard_s, "s")
    head = result.head_accel_m_per_s2
    iso = evaluate(head, result.fs_hz, "Wk", discard_s=discard)
    start = round(discard * result.fs_hz)
    h = head[start:]
    # The coil current at the end of each step (sample 0 is the state before the run).
    coil = result.coil_current_a[max(start, 1):]
    return RunMetrics(
        head_aw_m_s2=iso.aw_m_s2,
        head_mtvv_m_s2=iso.mtvv_m_s2,
        head_vdv_m_s175=iso.vdv_m_s175,
        head_rms_m_s2=float(np.sqrt(np.mean(h * h))),
        head_peak_m_s2=float(np.max(np.abs(h))),
        mre_strain_peak=float(np.max(result.mre_strain[start:])),
        mean_current_a=float(np.mean(coil)),
        current_sq_mean_a2=float(np.mean(coil * coil)),
    )
