"""The metrics of a run accumulated chunk by chunk (the streaming twin of ``compute_metrics``).

:class:`StreamingRunMetrics` takes the :class:`~mreseat_plant.simulation.chunked.RunChunk`
of each chunk and gives the :class:`~mreseat_plant.simulation.metrics.RunMetrics` that
:func:`~mreseat_plant.simulation.metrics.compute_metrics` gives on the whole run (ISO 2631
values through :class:`mreseat_iso2631.streaming.StreamingEvaluator`; sums, peaks and the
current means accumulated exactly as written there), holding a few numbers only.
"""

from __future__ import annotations

import math

import numpy as np

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_non_negative, require_positive
from mreseat_iso2631.streaming import StreamingEvaluator
from mreseat_plant.simulation.chunked import RunChunk
from mreseat_plant.simulation.metrics import RunMetrics

__all__ = ["StreamingRunMetrics"]


class StreamingRunMetrics:
    """Accumulate :class:`RunMetrics` over the chunks of a run (``discard_s`` as there)."""

    def __init__(self, fs_hz: float, *, discard_s: float = 0.0) -> None:
        self.fs_hz = require_positive("fs_hz", fs_hz, "Hz")
        self.discard_s = require_non_negative("discard_s", discard_s, "s")
        self._first = round(self.discard_s * self.fs_hz)
        self._iso = StreamingEvaluator(self.fs_hz, "Wk", discard_s=self.discard_s)
        self._n = 0
        self._sum_h2 = 0.0
        self._peak = 0.0
        self._strain = -math.inf
        self._n_coil = 0
        self._sum_i = 0.0
        self._sum_i2 = 0.0

    def update(self, chunk: RunChunk) -> None:
        """Add one chunk (chunks in run order)."""
        self._iso.update(chunk.head_accel_m_per_s2)
        lo = max(self._first - chunk.start, 0)
        h = chunk.head_accel_m_per_s2[lo:]
        if h.size:
            self._n += h.size
            self._sum_h2 += float(np.sum(h * h))
            self._peak = max(self._peak, float(np.max(np.abs(h))))
            self._strain = max(self._strain, float(np.max(chunk.mre_strain[lo:])))
        coil = chunk.coil_current_a[max(self._first, 1) - chunk.start:] if (
            max(self._first, 1) > chunk.start) else chunk.coil_current_a
        if coil.size:
            self._n_coil += coil.size
            self._sum_i += float(np.sum(coil))
            self._sum_i2 += float(np.sum(coil * coil))

    def result(self) -> RunMetrics:
        """The run's metrics (as ``compute_metrics`` of the whole run)."""
        iso = self._iso.result()
        if self._n_coil == 0:
            msg = "a run needs at least 2 samples after discard_s for its current metrics"
            raise ParameterError(msg)
        return RunMetrics(
            head_aw_m_s2=iso.aw_m_s2, head_mtvv_m_s2=iso.mtvv_m_s2,
            head_vdv_m_s175=iso.vdv_m_s175, head_rms_m_s2=math.sqrt(self._sum_h2 / self._n),
            head_peak_m_s2=self._peak, mre_strain_peak=self._strain,
            mean_current_a=self._sum_i / self._n_coil,
            current_sq_mean_a2=self._sum_i2 / self._n_coil)
