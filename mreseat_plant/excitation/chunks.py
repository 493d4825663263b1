"""Floor records as consecutive chunks, for runs at flat memory (``simulate_chunked``).

* :func:`harmonic_chunks` / :func:`bell412_chunks`: the closed form of
  :func:`~mreseat_plant.excitation.profiles.harmonic` (thesis Eqs 5-15..5-17) evaluated on each
  chunk's own sample times ``k / fs`` (the same times as the whole record's), so any length is
  generated a chunk at a time;
* :func:`slice_chunks`: a record already in memory, cut into chunks (any excitation: noise,
  bump, sweep, a CSV or bag record).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from numpy.typing import ArrayLike

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_positive
from mreseat_plant.excitation.profiles import (
    BELL412_AMPLITUDES_G,
    BELL412_FREQS_HZ,
    STANDARD_GRAVITY_M_PER_S2,
    FloorExcitation,
)

__all__ = ["DEFAULT_CHUNK_SAMPLES", "bell412_chunks", "harmonic_chunks", "slice_chunks"]

DEFAULT_CHUNK_SAMPLES = 60_000
"""Samples per chunk (60 s at 1 kHz: about 10 MB of work arrays)."""


def _bounds(n: int, chunk_samples: int) -> Iterator[tuple[int, int]]:
    size = int(chunk_samples)
    if size < 2:
        msg = f"chunk_samples={chunk_samples!r} is out of range; expected an integer >= 2"
        raise ParameterError(msg)
    start = 0
    while start < n:
        stop = min(start + size, n)
        if n - stop == 1:  # never leave a 1-sample tail (a FloorExcitation has >= 2)
            stop = n
        yield start, stop
        start = stop


def harmonic_chunks(freqs_hz: ArrayLike, amplitudes_m_per_s2: ArrayLike, duration_s: float,
                    fs_hz: float, *, chunk_samples: int = DEFAULT_CHUNK_SAMPLES,
                    name: str = "harmonic") -> Iterator[FloorExcitation]:
    """Superimposed sines in chunks (the values of ``harmonic(...)``, sample for sample)."""
    fs = require_positive("fs_hz", fs_hz, "Hz")
    n = round(require_positive("duration_s", duration_s, "s") * fs)
    if n < 2:
        msg = f"duration_s={duration_s!r} at fs_hz={fs_hz!r} gives {n} samples; expected >= 2"
        raise ParameterError(msg)
    freqs = require_finite_array("freqs_hz", freqs_hz)
    amps = require_finite_array("amplitudes_m_per_s2", amplitudes_m_per_s2)
    if freqs.size != amps.size or (freqs <= 0).any():
        msg = "freqs_hz and amplitudes_m_per_s2 must have the same size and frequencies > 0 Hz"
        raise ParameterError(msg)
    omega = 2.0 * np.pi * freqs
    for start, stop in _bounds(n, chunk_samples):
        t = np.arange(start, stop) / fs
        arg = np.outer(t, omega)
        s, c = np.sin(arg), np.cos(arg)
        yield FloorExcitation(name, fs, s @ amps, -(c @ (amps / omega)),
                              -(s @ (amps / omega**2)), t)


def bell412_chunks(duration_s: float, fs_hz: float, *, rotor_speed_scale: float = 1.0,
                   amplitude_scale: float = 1.0,
                   chunk_samples: int = DEFAULT_CHUNK_SAMPLES) -> Iterator[FloorExcitation]:
    """The Bell-412 floor of Table 5.1 in chunks (rotor speed and amplitude scaled)."""
    freqs = np.asarray(BELL412_FREQS_HZ) * float(rotor_speed_scale)
    amps = np.asarray(BELL412_AMPLITUDES_G) * STANDARD_GRAVITY_M_PER_S2 * float(amplitude_scale)
    return harmonic_chunks(freqs, amps, duration_s, fs_hz, chunk_samples=chunk_samples,
                           name="bell412")


def slice_chunks(excitation: FloorExcitation, *,
                 chunk_samples: int = DEFAULT_CHUNK_SAMPLES) -> Iterator[FloorExcitation]:
    """A record in memory cut into consecutive chunks."""
    for start, stop in _bounds(excitation.n_samples, chunk_samples):
        yield FloorExcitation(excitation.name, excitation.fs_hz,
                              excitation.accel_m_per_s2[start:stop],
                              excitation.velocity_m_per_s[start:stop],
                              excitation.displacement_m[start:stop],
                              excitation.time_s[start:stop])
