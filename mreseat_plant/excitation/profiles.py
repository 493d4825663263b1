"""Floor excitations of thesis section 5.2 / 5.6: Bell-412 harmonics, noise, bump, sweep.

Every excitation is a :class:`FloorExcitation`: the floor acceleration, velocity and
displacement sampled at ``fs_hz``. The seat plant is driven by ``u = [x0, x0']`` and the
acceleration is the floor measurement. Where a closed form exists it is used (the
harmonics, Eqs 5-15..5-17; the bump, Eq. 5-52; the band-limited noise, which is a finite
sum of sines); an arbitrary record goes through the drift-free integration of
:mod:`mreseat_plant.excitation.integrate`.

Readings (docs/simulation.md):

``bell412``
    Table 5.1: eight N/rev harmonics of the 5.4 Hz rotor, amplitudes in g
    (``g = 9.80665 m/s^2``), all in sine phase at ``t = 0``:
    ``a0 = sum A sin(w t)``, ``x0 = -sum A sin(w t) / w^2``, ``v0 = -sum A cos(w t) / w``.
``noise``
    White noise of 0.223 m/s^2 rms (section 5.6.2), band-limited to the ISO 2631-1 Wk
    range 0.5-80 Hz by zeroing the Fourier coefficients of a seeded Gaussian sequence
    outside the band (an ideal zero-phase band-pass), then scaled to exactly 0.223 m/s^2
    rms over the returned record. Velocity and displacement are the exact integrals of
    the same Fourier series (``V = A / (j w)``, ``X = -A / w^2``), so there is no drift.
``bell412-noise``
    The sum of the two (section 5.6.3).
``bump``
    Eq. 5-52 read literally: ``x0 = h0 (1 - cos(2 pi w0 t)) / 2`` for
    ``6/w0 <= t <= 8/w0``, zero otherwise, ``h0 = 0.01 m``, ``w0 = 10``. The ``2 pi``
    in the argument makes ``w0`` act as a frequency in cycles per second, so the bump
    is two full 10 Hz raised-cosine cycles of 10 mm between 0.6 s and 0.8 s. This is
    the only reading in which the displacement is continuous at both ends (with
    ``cos(w0 t)``, ``w0 = 10 rad/s``, it would jump by 5.7 mm at 0.8 s, an infinite
    acceleration); velocity is continuous too, the acceleration steps by ``2 pi^2 w0^2 h0``.
``sweep``
    A logarithmic sine sweep of constant acceleration amplitude (default 1 Hz to 40 Hz,
    0.05 g), with 0.5 s cosine tapers at both ends, integrated by the drift-free method.

References
----------
.. [1] Y. Wang, thesis, Table 5.1, Eqs 5-15..5-17 and 5-52, sections 5.6.1-5.6.4.
.. [2] ISO 2631-1:1997, 6.4.1 (0.5-80 Hz frequency range).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import (
    require_finite_array,
    require_non_negative,
    require_positive,
    require_seed,
)
from mreseat_plant.excitation.integrate import DEFAULT_HIGHPASS_HZ, integrate_acceleration

__all__ = [
    "BELL412_AMPLITUDES_G",
    "BELL412_FREQS_HZ",
    "EXCITATION_NAMES",
    "NOISE_BAND_HZ",
    "NOISE_RMS_M_PER_S2",
    "STANDARD_GRAVITY_M_PER_S2",
    "FloorExcitation",
    "FloorSample",
    "bell412",
    "bump",
    "from_acceleration",
    "harmonic",
    "make_excitation",
    "noise",
    "sweep",
]

STANDARD_GRAVITY_M_PER_S2 = 9.80665
"""Standard gravity [m/s^2] converting Table 5.1's amplitudes in g."""

BELL412_FREQS_HZ = (5.4, 10.8, 16.2, 21.6, 27.0, 32.4, 37.8, 43.2)
"""Table 5.1: the 1/rev..8/rev harmonics [Hz] of the Bell-412 floor."""

BELL412_AMPLITUDES_G = (0.03, 0.03, 0.01, 0.03, 0.01, 0.01, 0.01, 0.03)
"""Table 5.1: acceleration amplitude of each harmonic [g]."""

NOISE_RMS_M_PER_S2 = 0.223
"""Section 5.6.2: rms of the random floor acceleration [m/s^2] (Fereidooni et al., 2017)."""

NOISE_BAND_HZ = (0.5, 80.0)
"""Band of the noise [Hz]: the ISO 2631-1 Wk range (our reading; the thesis says "white")."""

BUMP_HEIGHT_M = 0.01
"""Eq. 5-52: ``h0`` [m]."""

BUMP_OMEGA0 = 10.0
"""Eq. 5-52: ``w0`` (the thesis writes rad/s; see the module docstring)."""


@dataclass(frozen=True, slots=True)
class FloorSample:
    """The floor at one instant: what the plant stepper consumes per step.

    Parameters
    ----------
    time_s : float
        Time [s].
    displacement_m, velocity_m_per_s, accel_m_per_s2 : float
        Floor motion ``x0`` [m], ``x0'`` [m/s], ``x0''`` [m/s^2] (positive up).
    """

    time_s: float
    displacement_m: float
    velocity_m_per_s: float
    accel_m_per_s2: float

    def __post_init__(self) -> None:
        t, x, v, a = self.time_s, self.displacement_m, self.velocity_m_per_s, self.accel_m_per_s2
        isfinite = math.isfinite
        if (type(t) is float and type(x) is float and type(v) is float and type(a) is float
                and isfinite(t) and isfinite(x) and isfinite(v) and isfinite(a)):
            return  # the common case (the plant node builds one per step)
        for name in ("time_s", "displacement_m", "velocity_m_per_s", "accel_m_per_s2"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                msg = f"FloorSample.{name}={value!r} is not a finite number"
                raise ParameterError(msg)


@dataclass(frozen=True, slots=True)
class FloorExcitation:
    """A sampled floor motion.

    Parameters
    ----------
    name : str
        Label (``"bell412"``, ``"record"``, ...).
    fs_hz : float
        Sample rate [Hz].
    accel_m_per_s2, velocity_m_per_s, displacement_m : ndarray, shape (n,)
        Floor acceleration [m/s^2], velocity [m/s], displacement [m].
    time_s : ndarray, shape (n,)
        Sample times [s], ``k / fs_hz``.
    """

    name: str
    fs_hz: float
    accel_m_per_s2: NDArray[np.float64]
    velocity_m_per_s: NDArray[np.float64]
    displacement_m: NDArray[np.float64]
    time_s: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        require_positive("fs_hz", self.fs_hz, "Hz")
        a = require_finite_array("accel_m_per_s2", self.accel_m_per_s2)
        v = require_finite_array("velocity_m_per_s", self.velocity_m_per_s)
        x = require_finite_array("displacement_m", self.displacement_m)
        if not (a.size == v.size == x.size):
            msg = (f"accel_m_per_s2, velocity_m_per_s and displacement_m have {a.size}, "
                   f"{v.size} and {x.size} samples; expected the same length")
            raise ParameterError(msg)
        if a.size < 2:
            msg = f"a floor excitation needs at least 2 samples; got {a.size}"
            raise ParameterError(msg)
        t = np.asarray(self.time_s, dtype=float)
        if t.size == 0:
            t = np.arange(a.size) / float(self.fs_hz)
        elif t.shape != a.shape:
            msg = f"time_s has shape {t.shape}; expected {a.shape}"
            raise ParameterError(msg)
        for name, arr in (("accel_m_per_s2", a), ("velocity_m_per_s", v),
                          ("displacement_m", x), ("time_s", t)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.accel_m_per_s2.size)

    @property
    def dt_s(self) -> float:
        """Sample interval [s]."""
        return 1.0 / self.fs_hz

    @property
    def duration_s(self) -> float:
        """``n_samples / fs_hz`` [s]."""
        return self.n_samples / self.fs_hz

    def inputs(self) -> NDArray[np.float64]:
        """Plant input ``u = [x0, x0']`` per sample, shape (n, 2)."""
        return np.column_stack([self.displacement_m, self.velocity_m_per_s])

    def sample(self, index: int) -> FloorSample:
        """The :class:`FloorSample` at sample ``index``."""
        return FloorSample(float(self.time_s[index]), float(self.displacement_m[index]),
                           float(self.velocity_m_per_s[index]), float(self.accel_m_per_s2[index]))

    def samples(self) -> list[FloorSample]:
        """All samples as :class:`FloorSample` (what a ROS excitation node would publish)."""
        return [self.sample(i) for i in range(self.n_samples)]

    def head(self, n_samples: int) -> FloorExcitation:
        """The first ``n_samples`` samples (e.g. the 0.1 s PSO training window)."""
        n = int(n_samples)
        if not 2 <= n <= self.n_samples:
            msg = f"n_samples={n_samples!r} is out of range; expected 2..{self.n_samples}"
            raise ParameterError(msg)
        return FloorExcitation(self.name, self.fs_hz, self.accel_m_per_s2[:n],
                               self.velocity_m_per_s[:n], self.displacement_m[:n],
                               self.time_s[:n])

    def __add__(self, other: FloorExcitation) -> FloorExcitation:
        """Superpose two excitations of the same rate and length."""
        if not isinstance(other, FloorExcitation):
            return NotImplemented
        if other.fs_hz != self.fs_hz or other.n_samples != self.n_samples:
            msg = (f"cannot add {other.name!r} ({other.n_samples} samples at {other.fs_hz} Hz) "
                   f"to {self.name!r} ({self.n_samples} samples at {self.fs_hz} Hz)")
            raise ParameterError(msg)
        return FloorExcitation(f"{self.name}+{other.name}", self.fs_hz,
                               self.accel_m_per_s2 + other.accel_m_per_s2,
                               self.velocity_m_per_s + other.velocity_m_per_s,
                               self.displacement_m + other.displacement_m, self.time_s)


MAX_SAMPLES = 36_000_000
"""Most samples of one excitation: 10 h at 1 kHz. A run keeps about fifteen float64 arrays of
this length (excitation, states, currents, metrics: about 4 GB here); a longer record is
split (``mreseat sweep`` or several runs), not allocated until memory runs out."""


def _time(duration_s: float, fs_hz: float) -> NDArray[np.float64]:
    duration = require_positive("duration_s", duration_s, "s")
    fs = require_positive("fs_hz", fs_hz, "Hz")
    n = round(duration * fs)
    if not 2 <= n <= MAX_SAMPLES:
        msg = (f"duration_s={duration_s!r} at fs_hz={fs_hz!r} gives {n} samples; expected "
               f"2 to {MAX_SAMPLES} ({MAX_SAMPLES / 3.6e6:g} h at 1 kHz)")
        raise ParameterError(msg)
    return np.arange(n) / fs


def harmonic(
    freqs_hz: ArrayLike,
    amplitudes_m_per_s2: ArrayLike,
    duration_s: float,
    fs_hz: float,
    *,
    phases_rad: ArrayLike | None = None,
    name: str = "harmonic",
) -> FloorExcitation:
    """Superimposed sines, integrated analytically (thesis Eqs 5-15..5-17).

    ``a0 = sum A_i sin(w_i t + p_i)``, ``v0 = -sum A_i cos(w_i t + p_i) / w_i``,
    ``x0 = -sum A_i sin(w_i t + p_i) / w_i^2``, ``w_i = 2 pi f_i``.
    """
    t = _time(duration_s, fs_hz)
    freqs = require_finite_array("freqs_hz", freqs_hz)
    amps = require_finite_array("amplitudes_m_per_s2", amplitudes_m_per_s2)
    phases = np.zeros_like(freqs) if phases_rad is None else require_finite_array(
        "phases_rad", phases_rad)
    if not (freqs.size == amps.size == phases.size):
        msg = (f"freqs_hz, amplitudes_m_per_s2 and phases_rad have {freqs.size}, {amps.size} "
               f"and {phases.size} entries; expected the same number")
        raise ParameterError(msg)
    if (freqs <= 0).any():
        msg = f"freqs_hz={freqs.tolist()!r} contains a value <= 0; expected frequencies > 0 Hz"
        raise ParameterError(msg)
    omega = 2.0 * np.pi * freqs
    arg = np.outer(t, omega) + phases
    s, c = np.sin(arg), np.cos(arg)
    return FloorExcitation(name, float(fs_hz), s @ amps, -(c @ (amps / omega)),
                           -(s @ (amps / omega**2)), t)


def bell412(duration_s: float, fs_hz: float, *, scale: float = 1.0,
            rotor_speed_scale: float = 1.0) -> FloorExcitation:
    """Bell-412 N/rev floor vibration of thesis Table 5.1 (section 5.6.1).

    Parameters
    ----------
    duration_s, fs_hz : float
        Length [s] and rate [Hz].
    scale : float
        Factor on every Table 5.1 amplitude (default 1).
    rotor_speed_scale : float
        Factor on the rotor speed (default 1: the 5.4 Hz rotor of Table 5.1). The harmonics
        stay N/rev, so every frequency is multiplied by it (1.03 = rotor speed +3 %); their
        acceleration amplitudes are kept (the Table 5.1 values at the new frequencies).
    """
    gain = require_positive("scale", scale)
    speed = require_positive("rotor_speed_scale", rotor_speed_scale)
    amps = np.asarray(BELL412_AMPLITUDES_G) * STANDARD_GRAVITY_M_PER_S2 * gain
    freqs = np.asarray(BELL412_FREQS_HZ) * speed
    return harmonic(freqs, amps, duration_s, fs_hz, name="bell412")


def noise(
    duration_s: float,
    fs_hz: float,
    seed: int | np.random.Generator = 0,
    *,
    rms_m_per_s2: float = NOISE_RMS_M_PER_S2,
    band_hz: tuple[float, float] = NOISE_BAND_HZ,
    min_block_s: float = 8.0,
) -> FloorExcitation:
    """Seeded band-limited white floor acceleration of ``rms_m_per_s2`` (section 5.6.2).

    Parameters
    ----------
    duration_s, fs_hz : float
        Length [s] and rate [Hz].
    seed : int or numpy.random.Generator
        Seed of ``numpy.random.default_rng`` (or a generator to draw from).
    rms_m_per_s2 : float
        Rms of the returned acceleration [m/s^2] (default 0.223).
    band_hz : (float, float)
        Pass band [Hz] (default 0.5-80 Hz); the upper edge is capped at ``fs/2``.
    min_block_s : float
        The Fourier series is synthesised over ``max(duration, min_block_s)`` and cut to
        the duration, so that short records (the 0.1 s PSO window) still have the band's
        low frequencies; the first ``n`` samples are the same for every duration up to
        ``min_block_s`` apart from the rms scale.

    Notes
    -----
    ``a(t) = sum_k A_k exp(j w_k t)`` over the band's DFT bins; ``v = sum A_k/(j w_k) ...``
    and ``x = -sum A_k / w_k^2 ...`` are exact integrals, with zero mean over the block.
    """
    t = _time(duration_s, fs_hz)
    fs = float(fs_hz)
    rms = require_positive("rms_m_per_s2", rms_m_per_s2, "m/s^2")
    lo, hi = float(band_hz[0]), min(float(band_hz[1]), 0.5 * fs)
    if not (0.0 < lo < hi):
        msg = f"band_hz={band_hz!r} is out of range; expected 0 < low < high <= fs/2 Hz"
        raise ParameterError(msg)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(
        require_seed("seed", seed))
    n = t.size
    n_block = max(n, round(require_non_negative("min_block_s", min_block_s, "s") * fs))
    spectrum = np.fft.rfft(rng.standard_normal(n_block))
    freqs = np.fft.rfftfreq(n_block, 1.0 / fs)
    keep = (freqs >= lo) & (freqs <= hi)
    if not keep.any():
        msg = f"band_hz={band_hz!r} holds no frequency bin of a {n_block / fs:g} s record"
        raise ParameterError(msg)
    spectrum[~keep] = 0.0
    omega = 2.0 * np.pi * np.where(keep, freqs, 1.0)
    accel = np.fft.irfft(spectrum, n_block)[:n]
    vel = np.fft.irfft(spectrum / (1j * omega), n_block)[:n]
    disp = np.fft.irfft(-spectrum / omega**2, n_block)[:n]
    scale = rms / float(np.sqrt(np.mean(accel**2)))
    return FloorExcitation("noise", fs, accel * scale, vel * scale, disp * scale, t)


def bump(duration_s: float, fs_hz: float, *, height_m: float = BUMP_HEIGHT_M,
         omega0: float = BUMP_OMEGA0) -> FloorExcitation:
    """The bump of thesis Eq. 5-52 (section 5.6.4), in the literal reading of the docstring.

    ``x0 = h0 (1 - cos(2 pi w0 t)) / 2`` for ``6/w0 <= t <= 8/w0``; ``v0``, ``a0`` its
    exact derivatives.
    """
    t = _time(duration_s, fs_hz)
    h0 = require_positive("height_m", height_m, "m")
    w0 = require_positive("omega0", omega0)
    inside = (t >= 6.0 / w0) & (t <= 8.0 / w0)
    arg = 2.0 * np.pi * w0 * t
    disp = np.where(inside, 0.5 * h0 * (1.0 - np.cos(arg)), 0.0)
    vel = np.where(inside, h0 * np.pi * w0 * np.sin(arg), 0.0)
    accel = np.where(inside, 2.0 * h0 * (np.pi * w0) ** 2 * np.cos(arg), 0.0)
    return FloorExcitation("bump", float(fs_hz), accel, vel, disp, t)


def sweep(duration_s: float, fs_hz: float, *, f_start_hz: float = 1.0, f_stop_hz: float = 40.0,
          amplitude_m_per_s2: float = 0.05 * STANDARD_GRAVITY_M_PER_S2,
          taper_s: float = 0.5, highpass_hz: float = DEFAULT_HIGHPASS_HZ) -> FloorExcitation:
    """Logarithmic sine sweep of constant acceleration amplitude, drift-free integrated.

    ``a0 = A w(t) sin(2 pi f1 T (r^(t/T) - 1) / ln r)``, ``r = f2 / f1``, with a cosine
    taper ``w`` of ``taper_s`` at both ends.
    """
    t = _time(duration_s, fs_hz)
    f1 = require_positive("f_start_hz", f_start_hz, "Hz")
    f2 = require_positive("f_stop_hz", f_stop_hz, "Hz")
    amp = require_positive("amplitude_m_per_s2", amplitude_m_per_s2, "m/s^2")
    if f2 >= 0.5 * fs_hz:
        msg = f"f_stop_hz={f_stop_hz!r} is out of range; expected < fs_hz/2 = {0.5 * fs_hz:g} Hz"
        raise ParameterError(msg)
    duration = t.size / fs_hz
    ratio = f2 / f1
    if abs(ratio - 1.0) < 1e-12:
        phase = 2.0 * np.pi * f1 * t
    else:
        phase = 2.0 * np.pi * f1 * duration * (ratio ** (t / duration) - 1.0) / np.log(ratio)
    window = np.ones_like(t)
    n_taper = min(round(require_non_negative("taper_s", taper_s, "s") * fs_hz), t.size // 2)
    if n_taper > 0:
        ramp = 0.5 * (1.0 - np.cos(np.pi * np.arange(n_taper) / n_taper))
        window[:n_taper] = ramp
        window[-n_taper:] = ramp[::-1]
    exc = from_acceleration(amp * window * np.sin(phase), fs_hz, highpass_hz=highpass_hz)
    return FloorExcitation("sweep", exc.fs_hz, exc.accel_m_per_s2, exc.velocity_m_per_s,
                           exc.displacement_m, exc.time_s)


def from_acceleration(accel_m_per_s2: ArrayLike, fs_hz: float, *, name: str = "record",
                      highpass_hz: float = DEFAULT_HIGHPASS_HZ) -> FloorExcitation:
    """A sampled floor acceleration record, integrated without drift.

    See :func:`mreseat_plant.excitation.integrate.integrate_acceleration`.
    """
    accel, vel, disp = integrate_acceleration(accel_m_per_s2, fs_hz, highpass_hz=highpass_hz)
    return FloorExcitation(name, float(fs_hz), accel, vel, disp)


def _bell412_noise(duration_s: float, fs_hz: float, seed: int) -> FloorExcitation:
    total = bell412(duration_s, fs_hz) + noise(duration_s, fs_hz, seed)
    return FloorExcitation("bell412-noise", total.fs_hz, total.accel_m_per_s2,
                           total.velocity_m_per_s, total.displacement_m, total.time_s)


_FACTORIES: dict[str, Callable[[float, float, int], FloorExcitation]] = {
    "bell412": lambda d, fs, seed: bell412(d, fs),
    "noise": lambda d, fs, seed: noise(d, fs, seed),
    "bell412-noise": _bell412_noise,
    "bump": lambda d, fs, seed: bump(d, fs),
    "sweep": lambda d, fs, seed: sweep(d, fs),
}

EXCITATION_NAMES = tuple(_FACTORIES)
"""Names accepted by :func:`make_excitation`."""


def make_excitation(name: str, duration_s: float = 10.0, fs_hz: float = 1000.0,
                    seed: int = 0) -> FloorExcitation:
    """The named excitation (``bell412``, ``noise``, ``bell412-noise``, ``bump``, ``sweep``).

    Parameters
    ----------
    name : str
        One of :data:`EXCITATION_NAMES`.
    duration_s : float
        Length [s] (default 10 s).
    fs_hz : float
        Sample rate [Hz] (default 1 kHz, thesis section 5.4).
    seed : int
        Seed of the noise (ignored by deterministic excitations).
    """
    factory = _FACTORIES.get(name)
    if factory is None:
        msg = f"excitation={name!r} is unknown; expected one of {EXCITATION_NAMES}"
        raise ParameterError(msg)
    return factory(duration_s, fs_hz, require_seed("seed", seed))
