"""ISO 2631-1 evaluation of a record fed in chunks, at memory flat in the record length.

:class:`StreamingEvaluator` gives the same :class:`~mreseat_iso2631.evaluation.Iso2631Result`
as :func:`~mreseat_iso2631.evaluation.evaluate` on the concatenated record (tested to 1e-12
relative, ``tests/test_iso2631_streaming.py``) while holding only:

* the state of the weighting filter's second-order sections (``scipy.signal.sosfilt``'s
  ``zi``), carried from one chunk to the next, so the weighted signal is the one of a single
  causal pass from a zero initial state;
* the running sums of ``a_w^2`` (Eq 3-1) and ``a_w^4`` (Eq 3-4) and the peak ``|a_w|``;
* for MTVV (Eqs 3-2/3-3, linear integration): the last ``m - 1`` squared samples of the
  previous chunks (``m = round(tau fs)``), so every full window ending in a chunk is summed
  from its own samples; for the exponential averager, its one state value.

The windows are summed chunk by chunk (a cumulative sum that restarts at each chunk), not from
one record-long cumulative sum: the difference is rounding only, and smaller here (the
record-long sum loses digits as it grows).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_non_negative, require_positive
from mreseat_iso2631.comfort import comfort_label
from mreseat_iso2631.digital import digital_sos
from mreseat_iso2631.evaluation import Iso2631Result, RunningMethod

__all__ = ["StreamingEvaluator", "evaluate_chunks"]


class StreamingEvaluator:
    """Weight and evaluate an acceleration record chunk by chunk (ISO 2631-1:1997).

    Parameters are those of :func:`mreseat_iso2631.evaluation.evaluate`; feed the unweighted
    acceleration [m/s^2] with :meth:`update` in any chunk sizes, then call :meth:`result`.
    """

    def __init__(self, fs_hz: float, weighting: str = "Wk", *, tau_s: float = 1.0,
                 running: RunningMethod = "linear", discard_s: float = 0.0,
                 k_factor: float = 1.0) -> None:
        self.fs_hz = require_positive("fs_hz", fs_hz, "Hz")
        self.weighting = weighting
        self.tau_s = require_positive("tau_s", tau_s, "s")
        if running not in ("linear", "exponential"):
            msg = f"running={running!r} is unknown; expected 'linear' or 'exponential'"
            raise ParameterError(msg)
        self.running: RunningMethod = running
        self.discard_s = require_non_negative("discard_s", discard_s, "s")
        self.k_factor = require_positive("k_factor", k_factor)
        self._sos = digital_sos(weighting, self.fs_hz)
        self._zi = np.zeros((self._sos.shape[0], 2))
        self._n_discard = round(self.discard_s * self.fs_hz)
        self._m = round(self.tau_s * self.fs_hz)
        self._n_seen = 0  # raw samples fed
        self._n = 0  # weighted samples kept (after the discard)
        self._sum2 = 0.0
        self._sum4 = 0.0
        self._peak = 0.0
        self._tail = np.zeros(0)  # last m - 1 squared samples (linear running rms)
        self._max_window_ms = -math.inf
        self._decay = math.exp(-1.0 / (self.tau_s * self.fs_hz))
        self._exp_state = np.zeros(1)

    @property
    def n_samples(self) -> int:
        """Raw samples fed so far."""
        return self._n_seen

    def update(self, accel_m_per_s2: ArrayLike) -> None:
        """Feed the next chunk of unweighted acceleration [m/s^2] (finite, any length)."""
        if np.size(accel_m_per_s2) == 0:
            return
        accel = require_finite_array("accel_m_per_s2", accel_m_per_s2)
        weighted, self._zi = sig.sosfilt(self._sos, accel, zi=self._zi)
        start = self._n_discard - self._n_seen
        self._n_seen += accel.size
        if start >= accel.size:
            return
        aw = self.k_factor * np.asarray(weighted, dtype=float)[max(start, 0):]
        squared = aw * aw
        self._n += aw.size
        self._sum2 += float(np.sum(squared))
        self._sum4 += float(np.sum(squared * squared))
        self._peak = max(self._peak, float(np.max(np.abs(aw))))
        if self.running == "linear":
            joined = np.concatenate([self._tail, squared])
            m = self._m
            if m >= 1 and joined.size >= m:
                cumulative = np.concatenate([[0.0], np.cumsum(joined)])
                windows = (cumulative[m:] - cumulative[:-m]) / m
                self._max_window_ms = max(self._max_window_ms, float(np.max(windows)))
            self._tail = joined[-(m - 1):] if m > 1 else np.zeros(0)
        else:
            mean_square, self._exp_state = sig.lfilter(
                [1.0 - self._decay], [1.0, -self._decay], squared, zi=self._exp_state)
            self._max_window_ms = max(self._max_window_ms, float(np.max(mean_square)))

    def result(self) -> Iso2631Result:
        """The evaluation of everything fed so far (as :func:`evaluate` of the whole record).

        Raises
        ------
        ParameterError
            Fewer samples than ``discard_s + tau_s``, or an identically zero weighted signal.
        """
        fs = self.fs_hz
        n_needed = self._n_discard + max(self._m, 2)
        if self._n_seen < n_needed:
            msg = (f"accel_m_per_s2 has {self._n_seen} samples ({self._n_seen / fs:g} s at "
                   f"{fs:g} Hz); expected at least {n_needed} (discard_s={self.discard_s:g} s"
                   f" + tau_s={self.tau_s:g} s)")
            raise ParameterError(msg)
        rms = math.sqrt(self._sum2 / self._n)
        if rms == 0.0:
            msg = "weighted acceleration is identically zero; nothing to evaluate"
            raise ParameterError(msg)
        mtvv_value = math.sqrt(max(self._max_window_ms, 0.0))
        vdv_value = (self._sum4 / fs) ** 0.25
        duration = self._n / fs
        return Iso2631Result(
            aw_m_s2=rms, mtvv_m_s2=mtvv_value, vdv_m_s175=vdv_value,
            crest_factor=self._peak / rms, comfort=comfort_label(rms),
            weighting=self.weighting, fs_hz=fs, duration_s=duration,
            mtvv_ratio=mtvv_value / rms, vdv_ratio=vdv_value / (rms * duration**0.25))


def evaluate_chunks(accel_m_per_s2: NDArray[np.float64], fs_hz: float, weighting: str = "Wk",
                    *, chunk_samples: int = 65536, tau_s: float = 1.0,
                    running: RunningMethod = "linear", discard_s: float = 0.0,
                    k_factor: float = 1.0) -> Iso2631Result:
    """:class:`StreamingEvaluator` over an array in chunks of ``chunk_samples`` samples."""
    if int(chunk_samples) < 1:
        msg = f"chunk_samples={chunk_samples!r} is out of range; expected an integer >= 1"
        raise ParameterError(msg)
    evaluator = StreamingEvaluator(fs_hz, weighting, tau_s=tau_s, running=running,
                                   discard_s=discard_s, k_factor=k_factor)
    for start in range(0, accel_m_per_s2.size, int(chunk_samples)):
        evaluator.update(accel_m_per_s2[start:start + int(chunk_samples)])
    return evaluator.result()
