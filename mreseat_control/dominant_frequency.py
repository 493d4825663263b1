"""Causal estimate of the dominant floor frequency (the desired current's input, section 5.5.1).

A sliding-window spectrum: every ``update_interval_s`` the estimator takes the last
``window_s`` of floor acceleration, removes the mean, applies a Hann window, FFTs it,
optionally multiplies the magnitude by the ISO 2631-1 Wk weighting (so "dominant" means
dominant in what the occupant feels), and takes the largest bin in
``[min_freq_hz, max_freq_hz]`` refined by parabolic interpolation of the log magnitude.
Only past samples are used. Not in the thesis, which does not say how its desired current
finds the excitation frequency (``docs/controllers.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_non_negative, require_positive

__all__ = ["DominantFrequencyEstimator", "EstimatorParameters", "SpectralTables"]

_Tables = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


@dataclass(frozen=True, slots=True)
class EstimatorParameters:
    """Settings of the causal dominant-frequency estimator."""

    window_s: float = 1.0
    """Length of the analysed history [s] (frequency resolution ``1 / window_s``)."""
    update_interval_s: float = 0.05
    """How often the estimate is refreshed [s]."""
    min_window_s: float = 0.25
    """No estimate before this much history exists [s]."""
    min_freq_hz: float = 0.5
    """Lowest frequency searched [Hz]."""
    max_freq_hz: float = 80.0
    """Highest frequency searched [Hz] (ISO 2631-1 Wk range)."""
    weighting: str | None = "Wk"
    """Weight the floor spectrum before picking the peak (None: unweighted)."""

    def __post_init__(self) -> None:
        require_positive("window_s", self.window_s, "s")
        require_positive("update_interval_s", self.update_interval_s, "s")
        require_positive("min_window_s", self.min_window_s, "s")
        require_non_negative("min_freq_hz", self.min_freq_hz, "Hz")
        require_positive("max_freq_hz", self.max_freq_hz, "Hz")
        if self.min_window_s > self.window_s:
            msg = (f"min_window_s={self.min_window_s!r} is out of range; expected "
                   f"<= window_s ({self.window_s} s)")
            raise ParameterError(msg)
        if self.max_freq_hz <= self.min_freq_hz:
            msg = (f"max_freq_hz={self.max_freq_hz!r} is out of range; expected "
                   f"> min_freq_hz ({self.min_freq_hz} Hz)")
            raise ParameterError(msg)


class SpectralTables:
    """Frequency axis, band-limited weighting and Hann window per history length and step.

    Built on first use and kept: an estimator that shares its tables with another (see
    :meth:`DominantFrequencyEstimator.prewarm`) finds them ready.
    """

    def __init__(self, params: EstimatorParameters) -> None:
        self.params = params
        self._tables: dict[tuple[int, float], _Tables] = {}

    def get(self, n: int, dt_s: float) -> _Tables:
        """``(freq [Hz], gain [-], window [-])`` for ``n`` samples ``dt_s`` [s] apart."""
        key = (n, dt_s)
        tables = self._tables.get(key)
        if tables is None:
            freq = np.asarray(np.fft.rfftfreq(n, dt_s), dtype=np.float64)
            gain: NDArray[np.float64] = np.ones_like(freq)
            if self.params.weighting is not None:
                from mreseat_iso2631.weighting import weighting_magnitude

                gain = np.asarray(weighting_magnitude(self.params.weighting, freq),
                                  dtype=np.float64)
            band = (freq >= self.params.min_freq_hz) & (freq <= self.params.max_freq_hz)
            gain = np.where(band, gain, 0.0)
            window: NDArray[np.float64] = np.hanning(n)
            tables = (freq, gain, window)
            self._tables[key] = tables
        return tables


class DominantFrequencyEstimator:
    """Causal sliding-window estimate of the dominant floor frequency [Hz].

    Parameters
    ----------
    params
        Window, refresh interval and band (default :class:`EstimatorParameters`).
    tables
        Spectral tables to use and extend (default: new ones); they must have been made for
        the same ``params``.
    """

    def __init__(self, params: EstimatorParameters | None = None, *,
                 tables: SpectralTables | None = None) -> None:
        self.params = params or (tables.params if tables is not None
                                 else EstimatorParameters())
        if tables is not None and tables.params != self.params:
            msg = (f"tables were made for {tables.params!r}; expected tables for "
                   f"{self.params!r}")
            raise ParameterError(msg)
        if self.params.weighting is not None:
            # Import and check the weighting now (its first import is slow), not in a step.
            from mreseat_iso2631.weighting import weighting_magnitude

            weighting_magnitude(self.params.weighting, [1.0])
        self._tables = tables if tables is not None else SpectralTables(self.params)
        self._dt_s = 0.0
        self._buffer: NDArray[np.float64] = np.zeros(0)
        self._count = 0
        self._since_update = 0
        self._update_every = 1
        self._min_count = 4
        self.freq_hz: float | None = None
        """Latest estimate [Hz], None until ``min_window_s`` of history exists."""

    def reset(self) -> None:
        """Forget the history and the estimate."""
        self._buffer = np.zeros(0)
        self._count = 0
        self._since_update = 0
        self.freq_hz = None
        self._dt_s = 0.0

    def _setup(self, dt_s: float) -> None:
        self._dt_s = dt_s
        n = max(4, round(self.params.window_s / dt_s))
        self._buffer = np.zeros(n)
        self._count = 0
        self._update_every = max(1, round(self.params.update_interval_s / dt_s))
        self._min_count = max(4, round(self.params.min_window_s / dt_s))

    def prewarm(self, dt_s: float) -> None:
        """Compute the tables of every history length :meth:`update` at ``dt_s`` [s] uses.

        While the window fills, each refresh analyses a new history length, whose frequency
        axis, ISO weighting and Hann window are computed the first time it is seen: inside a
        control step, a late command. A throw-away estimator sharing this one's tables, fed
        zeros, fills them up front; this estimator's state and every later result are
        unchanged.
        """
        probe = DominantFrequencyEstimator(self.params, tables=self._tables)
        probe._setup(dt_s)
        for _ in range(probe._buffer.size + probe._update_every):
            probe.update(0.0, dt_s)

    def update(self, floor_accel_m_per_s2: float, dt_s: float) -> float | None:
        """Add one floor acceleration sample [m/s^2]; return the current estimate [Hz]."""
        if self._dt_s != dt_s:
            self._setup(dt_s)
        buf = self._buffer
        n = buf.size
        buf[self._count % n] = floor_accel_m_per_s2
        self._count += 1
        self._since_update += 1
        if self._count >= self._min_count and self._since_update >= self._update_every:
            self._since_update = 0
            self.freq_hz = self._estimate()
        return self.freq_hz

    def run(self, floor_accel_m_per_s2: ArrayLike, dt_s: float) -> list[float | None]:
        """:meth:`update` for every sample of a record at once: the estimate after each.

        Equal, to the last bit, to ``[update(a, dt_s) for a in floor_accel_m_per_s2]``
        (``tests/test_fast_closed_loop.py``), and leaves the estimator in the same state;
        the spectra of all full windows are computed in one batched FFT. Used by the
        offline closed loop, where the floor record is known before the run (the estimate
        at each sample still uses only the samples up to it).
        """
        first, changes = self.run_changes(floor_accel_m_per_s2, dt_s)
        total = int(np.asarray(floor_accel_m_per_s2).size)
        estimates: list[float | None] = []
        value, last = first, 0
        for index, new in changes:
            estimates.extend([value] * (index - last))
            value, last = new, index
        estimates.extend([value] * (total - last))
        return estimates

    def run_changes(self, floor_accel_m_per_s2: ArrayLike, dt_s: float
                    ) -> tuple[float | None, list[tuple[int, float | None]]]:
        """:meth:`run` in compressed form: ``(before, [(i, estimate from sample i on)])``.

        ``before`` is the estimate before the first refresh; each pair gives the sample
        index of a refresh and the estimate it produced (every ``update_interval_s``).
        """
        samples = np.asarray(floor_accel_m_per_s2, dtype=float).ravel()
        if self._dt_s != dt_s:
            self._setup(dt_s)
        before = self.freq_hz
        if self._count or self._since_update or samples.size == 0:
            changes: list[tuple[int, float | None]] = []
            for i, a in enumerate(samples.tolist()):
                since = self._since_update
                value = self.update(a, dt_s)
                if self._since_update == 0 and since != 0:
                    changes.append((i, value))
            return before, changes
        total = samples.size
        size = self._buffer.size
        every = self._update_every
        at = np.arange(max(self._min_count, every) - 1, total, every)
        values: list[float | None] = [self._estimate_history(samples[: i + 1])
                                      for i in at[at + 1 < size].tolist()]
        full = at[at + 1 >= size]
        if full.size:
            freq, gain, window = self._tables.get(size, self._dt_s)
            windows = np.lib.stride_tricks.sliding_window_view(samples, size)
            for chunk in range(0, full.size, 256):
                rows = windows[full[chunk:chunk + 256] + 1 - size]
                x = rows - rows.mean(axis=1, keepdims=True)
                x *= window
                mags = np.abs(np.fft.rfft(x, axis=1))
                mags *= gain
                values.extend(self._refine(freq, mag) for mag in mags)
        # The state that ``total`` update() calls leave behind.
        self._buffer[:] = 0.0
        kept = samples[-size:]
        self._buffer[np.arange(total - kept.size, total) % size] = kept
        self._count = total
        self._since_update = total - 1 - int(at[-1]) if at.size else total
        if at.size:
            self.freq_hz = values[-1]
        return before, list(zip(at.tolist(), values, strict=True))

    def _estimate(self) -> float | None:
        buf = self._buffer
        n_have = min(self._count, buf.size)
        start = self._count % buf.size
        history = np.concatenate([buf[start:], buf[:start]]) if n_have == buf.size \
            else buf[:n_have]
        return self._estimate_history(history)

    def _estimate_history(self, history: NDArray[np.float64]) -> float | None:
        """Dominant frequency [Hz] of a chronological history (None: no energy in band)."""
        freq, gain, window = self._tables.get(history.size, self._dt_s)
        x = (history - history.mean()) * window
        mag = np.abs(np.fft.rfft(x)) * gain
        return self._refine(freq, mag)

    @staticmethod
    def _refine(freq: NDArray[np.float64], mag: NDArray[np.float64]) -> float | None:
        """Largest bin, refined by parabolic interpolation of the log magnitude."""
        k = int(np.argmax(mag))
        if mag[k] <= 0.0:
            return None
        df = freq[1] - freq[0]
        f_peak = freq[k]
        if 0 < k < mag.size - 1 and mag[k - 1] > 0 and mag[k + 1] > 0:
            a, b, c = math.log(mag[k - 1]), math.log(mag[k]), math.log(mag[k + 1])
            denom = a - 2.0 * b + c
            if denom < 0.0:
                f_peak += 0.5 * (a - c) / denom * df
        return float(max(f_peak, freq[1]))
