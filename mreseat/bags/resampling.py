"""Resampling a bag series onto the plant's uniform time grid (exact in integer nanoseconds)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from mreseat.bags.series import Series
from mreseat_core.errors import ParameterError

__all__ = ["resample"]


def resample(
    series: Series,
    fs_hz: float,
    *,
    duration_s: float | None = None,
    start_offset_s: float = 0.0,
    playback_rate: float = 1.0,
    loop: bool = False,
) -> NDArray[np.float64]:
    """Resample a series onto the uniform plant grid ``t_k = k / fs_hz``.

    Sample ``k`` is the series at source time ``start_offset_s + playback_rate * t_k``
    (relative to its first sample), by linear interpolation; a source sample exactly on that
    time is returned exactly (the arithmetic is done in integer nanoseconds), so a bag recorded
    at the plant rate replays bit for bit.

    Parameters
    ----------
    series : Series
        The samples (at least two, strictly increasing times).
    fs_hz : float
        Plant rate [Hz].
    duration_s : float, optional
        Output length [s] (``round(duration_s * fs_hz)`` samples); default: as much of the
        record as fits after the offset.
    start_offset_s : float
        Where in the record to start [s], >= 0.
    playback_rate : float
        Record seconds per output second (> 0): 2.0 plays twice as fast.
    loop : bool
        Wrap around at the end of the record (period = record span + one sample interval).

    Raises
    ------
    ParameterError
        Bad rate, offset or duration, or a duration longer than the record without ``loop``.
    """
    fs_hz = float(fs_hz)
    if not math.isfinite(fs_hz) or fs_hz <= 0.0:
        msg = f"fs_hz={fs_hz!r} is out of range; expected a finite value > 0 Hz"
        raise ParameterError(msg)
    if not math.isfinite(playback_rate) or playback_rate <= 0.0:
        msg = f"playback_rate={playback_rate!r} is out of range; expected a finite value > 0"
        raise ParameterError(msg)
    if not math.isfinite(start_offset_s) or start_offset_s < 0.0:
        msg = f"start_offset_s={start_offset_s!r} is out of range; expected a value >= 0 s"
        raise ParameterError(msg)
    rel_ns = series.stamp_ns - series.stamp_ns[0]
    if rel_ns.size < 2:
        msg = f"topic {series.topic!r} has {rel_ns.size} sample(s); expected at least 2"
        raise ParameterError(msg)
    span_ns = int(rel_ns[-1])
    offset_ns = round(start_offset_s * 1e9)
    values = series.values
    if loop:
        step_ns = int(np.median(np.diff(rel_ns)))
        period_ns = span_ns + step_ns
        rel_ns = np.append(rel_ns, period_ns)
        values = np.append(values, values[0])
    if duration_s is None:
        if loop:
            msg = "duration_s is required with loop=True (a looped record has no end)"
            raise ParameterError(msg)
        n = math.floor((span_ns - offset_ns) / playback_rate * fs_hz * 1e-9 + 1e-9) + 1
    else:
        if not math.isfinite(duration_s) or duration_s <= 0.0:
            msg = f"duration_s={duration_s!r} is out of range; expected a finite value > 0 s"
            raise ParameterError(msg)
        n = round(duration_s * fs_hz)
    if n < 1 or offset_ns > span_ns:
        msg = (
            f"start_offset_s={start_offset_s!r} is beyond the record of topic "
            f"{series.topic!r} ({span_ns * 1e-9:.6g} s long)"
        )
        raise ParameterError(msg)
    k = np.arange(n, dtype=np.int64)
    if playback_rate == 1.0 and (1e9 / fs_hz).is_integer():
        src_ns = offset_ns + k * int(1e9 / fs_hz)
    else:
        src_ns = offset_ns + np.round(k * (playback_rate * 1e9 / fs_hz)).astype(np.int64)
    if loop:
        src_ns = src_ns % period_ns
    elif src_ns[-1] > span_ns:
        msg = (
            f"duration_s={duration_s!r} needs {(src_ns[-1] - offset_ns) * 1e-9:.6g} s of record "
            f"from start_offset_s={start_offset_s!r}, but topic {series.topic!r} is "
            f"{span_ns * 1e-9:.6g} s long; shorten it or set loop"
        )
        raise ParameterError(msg)
    right = np.clip(np.searchsorted(rel_ns, src_ns, side="left"), 1, rel_ns.size - 1)
    left = right - 1
    exact = rel_ns[right] == src_ns
    frac = (src_ns - rel_ns[left]).astype(float) / (rel_ns[right] - rel_ns[left]).astype(float)
    out: NDArray[np.float64] = values[left] + frac * (values[right] - values[left])
    out[exact] = values[right][exact]
    out[src_ns == rel_ns[left]] = values[left][src_ns == rel_ns[left]]
    return out
