"""Frequency-scheduled controller: the best-current map applied to the dominant floor frequency.

Not in the thesis; a baseline that does, openly, what the PSO-FNN's back-propagation
target does (section 5.5.1 "desired current"): estimate the dominant excitation frequency
from the floor acceleration, causally, and command the current that minimises the
floor-to-head transmissibility at that frequency (:class:`~mreseat_plant.mre.suspension.
BestCurrentMap`, thesis Figure 4.14).

The estimator is a sliding-window spectrum: every ``update_interval_s`` it takes the last
``window_s`` of floor acceleration, removes the mean, applies a Hann window, FFTs it,
optionally multiplies the magnitude by the ISO 2631-1 Wk weighting (so "dominant" means
dominant in what the occupant feels), and takes the largest bin in
``[min_freq_hz, max_freq_hz]`` refined by parabolic interpolation of the log magnitude.
Only past samples are used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Measurement
from mreseat_core.validation import require_non_negative, require_positive

__all__ = [
    "DominantFrequencyEstimator",
    "EstimatorParameters",
    "ScheduledController",
    "default_best_current_map",
]


@lru_cache(maxsize=1)
def default_best_current_map() -> object:
    """The best-current map of the packaged isolator (built once per process, about 0.3 s).

    Controllers take it at construction, so that no control step (e.g. in a ROS callback)
    pays for building it.
    """
    from mreseat_plant.mre.suspension import best_current_map

    return best_current_map()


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


class DominantFrequencyEstimator:
    """Causal sliding-window estimate of the dominant floor frequency [Hz]."""

    def __init__(self, params: EstimatorParameters | None = None) -> None:
        self.params = params or EstimatorParameters()
        if self.params.weighting is not None:
            # Import and check the weighting now: the first import costs about a second,
            # which must not land in a control step.
            from mreseat_iso2631.weighting import weighting_magnitude

            weighting_magnitude(self.params.weighting, [1.0])
        self._dt_s = 0.0
        self._buffer: NDArray[np.float64] = np.zeros(0)
        self._count = 0
        self._since_update = 0
        self.freq_hz: float | None = None
        """Latest estimate [Hz], None until ``min_window_s`` of history exists."""
        self._cache: dict[int, tuple[NDArray[np.float64], NDArray[np.float64],
                                     NDArray[np.float64]]] = {}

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

    def _tables(self, n: int) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                       NDArray[np.float64]]:
        if n not in self._cache:
            freq = np.fft.rfftfreq(n, self._dt_s)
            gain = np.ones_like(freq)
            if self.params.weighting is not None:
                from mreseat_iso2631.weighting import weighting_magnitude

                gain = weighting_magnitude(self.params.weighting, freq)
            band = (freq >= self.params.min_freq_hz) & (freq <= self.params.max_freq_hz)
            gain = np.where(band, gain, 0.0)
            self._cache[n] = (freq, gain, np.hanning(n))
        return self._cache[n]

    def prewarm(self, dt_s: float) -> None:
        """Compute the tables of every history length :meth:`update` at ``dt_s`` [s] uses.

        While the window fills, each refresh analyses a new history length, whose
        frequency axis, ISO weighting and Hann window (:meth:`_tables`) cost ~0.5 ms the
        first time: inside a control step, a late command. This fills the same cache up
        front (a throw-away estimator fed zeros, sharing the cache); the estimator's own
        state and every later result are unchanged.
        """
        probe = DominantFrequencyEstimator.__new__(DominantFrequencyEstimator)
        probe.params = self.params
        probe._cache = self._cache
        probe._dt_s = 0.0
        probe._since_update = 0
        probe.freq_hz = None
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
            freq, gain, window = self._tables(size)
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
        freq, gain, window = self._tables(history.size)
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


class ScheduledController:
    """Command ``best_current_map.current_a(f_dominant)``; ``fallback_current_a`` before the
    first estimate.

    Parameters
    ----------
    best_current_map
        Object with ``current_a(freq_hz) -> A`` (e.g. :func:`mreseat_plant.mre.suspension.
        best_current_map`); default :func:`default_best_current_map`, taken at construction.
    estimator
        Settings of the dominant-frequency estimator.
    fallback_current_a
        Command before an estimate exists [A].
    """

    name = "scheduled"

    def __init__(self, best_current_map: object | None = None,
                 estimator: EstimatorParameters | None = None,
                 fallback_current_a: float = 0.0) -> None:
        self.fallback_current_a = require_non_negative("fallback_current_a",
                                                       fallback_current_a, "A")
        self.best_current_map = (best_current_map if best_current_map is not None
                                 else default_best_current_map())
        self.estimator = DominantFrequencyEstimator(estimator)
        self._freq_seen: float | None = None
        self._current_a = self.fallback_current_a

    def reset(self) -> None:
        """Forget the frequency history."""
        self.estimator.reset()
        self._freq_seen = None
        self._current_a = self.fallback_current_a

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """Update the estimate with the floor acceleration and return the scheduled current."""
        f = self.estimator.update(measurement.floor_accel_m_per_s2, dt_s)
        if f is not None and f != self._freq_seen:
            self._freq_seen = f
            self._current_a = float(self.best_current_map.current_a(f))  # type: ignore[attr-defined]
        return self._current_a
