"""ISO 2631-1:1997 evaluation of weighted acceleration (thesis section 3.2.2, Eqs 3-1..3-4).

* weighted rms ``a_w = [1/T int a_w(t)^2 dt]^(1/2)`` (Eq 3-1);
* running rms with integration time ``tau`` (Eq 3-2) and its maximum, MTVV (Eq 3-3);
* fourth-power vibration dose value ``VDV = [int a_w(t)^4 dt]^(1/4)`` (Eq 3-4);
* crest factor ``max |a_w(t)| / a_w`` (ISO 2631-1:1997, 6.2.1);
* the comfort reaction of Table 3.1 (:mod:`mreseat_iso2631.comfort`).

Integrals are rectangle sums over the samples (``dt = 1/fs``). The running rms uses LINEAR
integration over the last ``tau`` seconds (thesis Eq 3-2 = ISO 2631-1 Eq. (2)) by default and
is evaluated only where the window is full (``t0 >= tau``); the exponential form of ISO 8041
is available with ``running="exponential"``. :func:`evaluate` takes raw (unweighted)
acceleration, weights it with the causal digital filter of
:mod:`mreseat_iso2631.digital` and reports every quantity; it knows nothing about where
the samples came from (CSV, bag, simulation).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_non_negative, require_positive
from mreseat_iso2631.comfort import comfort_label
from mreseat_iso2631.digital import apply_weighting

__all__ = [
    "Iso2631Result",
    "crest_factor",
    "evaluate",
    "mtvv",
    "running_rms",
    "vdv",
    "weighted_rms",
]

RunningMethod = Literal["linear", "exponential"]


def _signal(name: str, values: ArrayLike, min_samples: int = 1) -> NDArray[np.float64]:
    array = require_finite_array(name, values)
    if array.size < min_samples:
        msg = f"{name} has {array.size} samples; expected at least {min_samples}"
        raise ParameterError(msg)
    return array


def weighted_rms(aw_m_per_s2: ArrayLike) -> float:
    """Weighted rms acceleration ``a_w`` [m/s^2] of weighted samples (thesis Eq 3-1)."""
    aw = _signal("aw_m_per_s2", aw_m_per_s2)
    return float(np.sqrt(np.mean(aw * aw)))


def running_rms(aw_m_per_s2: ArrayLike, fs_hz: float, *, tau_s: float = 1.0,
                running: RunningMethod = "linear") -> NDArray[np.float64]:
    """Running rms ``a_w(t0)`` [m/s^2] of weighted samples (thesis Eq 3-2).

    Parameters
    ----------
    aw_m_per_s2 : array_like, shape (n,)
        Frequency-weighted acceleration [m/s^2].
    fs_hz : float
        Sample rate [Hz].
    tau_s : float
        Integration time [s] (ISO 2631-1 recommends 1 s).
    running : {"linear", "exponential"}
        ``"linear"``: mean square over the last ``round(tau*fs)`` samples, returned only for
        full windows (``n - m + 1`` values, the first at ``t0 = tau``); ``"exponential"``:
        ``1/tau int a_w^2(t) exp((t - t0)/tau) dt`` from a zero initial state (``n`` values,
        exact discretisation of the first-order averager).

    Returns
    -------
    ndarray
        Running rms [m/s^2].
    """
    aw = _signal("aw_m_per_s2", aw_m_per_s2)
    fs = require_positive("fs_hz", fs_hz, "Hz")
    tau = require_positive("tau_s", tau_s, "s")
    squared = aw * aw
    if running == "linear":
        m = round(tau * fs)
        if m < 1 or aw.size < m:
            msg = (f"signal of {aw.size} samples ({aw.size / fs:g} s) is too short for a "
                   f"running rms with tau_s={tau_s!r}; expected at least {max(m, 1)} samples")
            raise ParameterError(msg)
        cumulative = np.concatenate([[0.0], np.cumsum(squared)])
        window_mean_square: NDArray[np.float64] = (cumulative[m:] - cumulative[:-m]) / m
        return np.sqrt(np.maximum(window_mean_square, 0.0))
    if running == "exponential":
        decay = math.exp(-1.0 / (tau * fs))
        mean_square = sig.lfilter([1.0 - decay], [1.0, -decay], squared)
        return np.sqrt(np.maximum(mean_square, 0.0))
    msg = f"running={running!r} is unknown; expected 'linear' or 'exponential'"
    raise ParameterError(msg)


def mtvv(aw_m_per_s2: ArrayLike, fs_hz: float, *, tau_s: float = 1.0,
         running: RunningMethod = "linear") -> float:
    """Maximum transient vibration value [m/s^2]: max of :func:`running_rms` (Eq 3-3)."""
    return float(np.max(running_rms(aw_m_per_s2, fs_hz, tau_s=tau_s, running=running)))


def vdv(aw_m_per_s2: ArrayLike, fs_hz: float) -> float:
    """Fourth-power vibration dose value [m/s^1.75] (thesis Eq 3-4), ``dt = 1/fs``."""
    aw = _signal("aw_m_per_s2", aw_m_per_s2)
    fs = require_positive("fs_hz", fs_hz, "Hz")
    return float((np.sum(aw**4) / fs) ** 0.25)


def crest_factor(aw_m_per_s2: ArrayLike) -> float:
    """Crest factor [-]: peak ``|a_w|`` over weighted rms (ISO 2631-1:1997, 6.2.1)."""
    aw = _signal("aw_m_per_s2", aw_m_per_s2)
    rms = float(np.sqrt(np.mean(aw * aw)))
    if rms == 0.0:
        msg = "aw_m_per_s2 is identically zero; the crest factor (peak/rms) is undefined"
        raise ParameterError(msg)
    return float(np.max(np.abs(aw)) / rms)


@dataclass(frozen=True, slots=True)
class Iso2631Result:
    """Result of :func:`evaluate` (thesis Eqs 3-1..3-4, Table 3.1).

    Attributes
    ----------
    aw_m_s2 : float
        Weighted rms acceleration [m/s^2] (times ``k_factor``).
    mtvv_m_s2 : float
        Maximum transient vibration value [m/s^2].
    vdv_m_s175 : float
        Vibration dose value [m/s^1.75].
    crest_factor : float
        Peak over rms of the weighted signal [-].
    comfort : str
        Table 3.1 reaction(s) for ``aw_m_s2`` (both labels in an overlap).
    weighting : str
        Weighting used.
    fs_hz : float
        Sample rate [Hz].
    duration_s : float
        Duration of the evaluated part [s] (after ``discard_s``).
    mtvv_ratio : float
        ``MTVV / a_w``; ISO 2631-1 6.3.3 advises the additional methods above 1.5.
    vdv_ratio : float
        ``VDV / (a_w T^(1/4))``; ISO 2631-1 6.3.3 advises the additional methods above 1.75.
    """

    aw_m_s2: float
    mtvv_m_s2: float
    vdv_m_s175: float
    crest_factor: float
    comfort: str
    weighting: str
    fs_hz: float
    duration_s: float
    mtvv_ratio: float
    vdv_ratio: float

    def summary(self) -> dict[str, float | str]:
        """The five headline values (the ``--json`` document of ``mreseat iso2631 evaluate``)."""
        return {"aw_m_s2": self.aw_m_s2, "mtvv_m_s2": self.mtvv_m_s2,
                "vdv_m_s175": self.vdv_m_s175, "crest_factor": self.crest_factor,
                "comfort": self.comfort}

    def as_dict(self) -> dict[str, float | str]:
        """Every field as a plain dict."""
        return asdict(self)


def evaluate(accel_m_per_s2: ArrayLike, fs_hz: float, weighting: str = "Wk", *,
             tau_s: float = 1.0, running: RunningMethod = "linear", discard_s: float = 0.0,
             k_factor: float = 1.0) -> Iso2631Result:
    """Weight a sampled acceleration and evaluate it per ISO 2631-1:1997.

    Parameters
    ----------
    accel_m_per_s2 : array_like, shape (n,)
        Unweighted acceleration [m/s^2] at ``fs_hz``.
    fs_hz : float
        Sample rate [Hz]; at least 5x the weighting's top stage frequency (500 Hz for Wk).
    weighting : str
        ``"Wk"`` (default, z-axis seat), ``"Wd"``, ``"Wc"``, ``"We"``, ``"Wf"``, ``"Wj"``.
    tau_s : float
        Running-rms integration time [s] (default 1 s).
    running : {"linear", "exponential"}
        Running-rms integration (default linear, Eq 3-2).
    discard_s : float
        Initial time [s] dropped after filtering (filter settling) before any statistic.
    k_factor : float
        Multiplying factor of thesis Table 3.3 (1 for the seat surface z axis).

    Returns
    -------
    Iso2631Result

    Raises
    ------
    ParameterError
        NaN/inf or empty input, a sample rate too low for the weighting, a record shorter
        than ``discard_s + tau_s``, an identically zero weighted signal.
    """
    accel = require_finite_array("accel_m_per_s2", accel_m_per_s2)
    fs = require_positive("fs_hz", fs_hz, "Hz")
    discard = require_non_negative("discard_s", discard_s, "s")
    tau = require_positive("tau_s", tau_s, "s")
    k = require_positive("k_factor", k_factor)
    n_discard = round(discard * fs)
    n_needed = n_discard + max(round(tau * fs), 2)
    if accel.size < n_needed:
        msg = (f"accel_m_per_s2 has {accel.size} samples ({accel.size / fs:g} s at "
               f"{fs:g} Hz); expected at least {n_needed} (discard_s={discard:g} s + "
               f"tau_s={tau:g} s)")
        raise ParameterError(msg)
    aw = k * apply_weighting(accel, fs, weighting)[n_discard:]
    rms = weighted_rms(aw)
    if rms == 0.0:
        msg = "weighted acceleration is identically zero; nothing to evaluate"
        raise ParameterError(msg)
    mtvv_value = mtvv(aw, fs, tau_s=tau, running=running)
    vdv_value = vdv(aw, fs)
    duration = aw.size / fs
    return Iso2631Result(
        aw_m_s2=rms,
        mtvv_m_s2=mtvv_value,
        vdv_m_s175=vdv_value,
        crest_factor=crest_factor(aw),
        comfort=comfort_label(rms),
        weighting=weighting,
        fs_hz=fs,
        duration_s=duration,
        mtvv_ratio=mtvv_value / rms,
        vdv_ratio=vdv_value / (rms * duration**0.25),
    )
