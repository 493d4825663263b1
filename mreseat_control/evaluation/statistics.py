"""Paired reductions against passive 0 A, their Student-t interval, the share of the limit.

Per (case, controller) and seed ``i`` the reduction is paired: the controller and passive
0 A run on the same record, ``r_i = 100 (p_i - c_i) / p_i`` [%] (``p``, ``c`` the Wk-weighted
rms head accelerations; positive = better than passive). Over ``n`` seeds the mean
``r = sum r_i / n`` has the two-sided 95 % Student-t interval
``r -+ t(0.975, n - 1) s / sqrt(n)``, ``s`` the sample standard deviation of the ``r_i``
(scipy.stats.t). A law *helps* only where the whole interval lies above zero, *harms* where it
lies below; "zero" is :data:`ZERO_TOLERANCE_PCT` wide, so a law equal to passive up to the
engines' rounding (constant-current and lean engines agree to 1e-9 relative) is neither.
A deterministic case (one record) has no sampling spread: its interval is the point itself.

The share of the limit over the seeds where the limit was computed is
``sum (p_i - c_i) / sum (p_i - l_i)`` (a ratio of the mean gains, so one record with a small
limit gain does not dominate): 1 for the limit, 0 for passive, undefined (None) where the
limit gains nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.stats
from numpy.typing import ArrayLike

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array

__all__ = ["CONFIDENCE", "ZERO_TOLERANCE_PCT", "ReductionStats", "paired_reductions_pct",
           "reduction_stats", "share_of_limit", "t_interval"]

CONFIDENCE = 0.95
"""Level of the reported interval."""

ZERO_TOLERANCE_PCT = 1e-6
"""Reductions within this of zero [%] are zero (1e-8 relative: above the engines' rounding)."""


@dataclass(frozen=True, slots=True)
class ReductionStats:
    """Mean paired reduction [%] over ``n_seeds`` seeds and its interval."""

    mean_pct: float
    low_pct: float
    high_pct: float
    n_seeds: int

    @property
    def helps(self) -> bool:
        """The interval lies above zero (better than passive on these seeds)."""
        return self.low_pct > ZERO_TOLERANCE_PCT

    @property
    def harms(self) -> bool:
        """The interval lies below zero (worse than passive)."""
        return self.high_pct < -ZERO_TOLERANCE_PCT


def _same_length(passive: ArrayLike, controller: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    p = require_finite_array("passive_head_aw_m_s2", passive)
    c = require_finite_array("controller_head_aw_m_s2", controller)
    if p.ndim != 1 or p.shape != c.shape or p.size == 0:
        msg = (f"passive and controller values have shapes {p.shape} and {c.shape}; expected "
               "two equal non-empty 1-D arrays, one value per seed")
        raise ParameterError(msg)
    return p, c


def paired_reductions_pct(passive_head_aw_m_s2: ArrayLike,
                          controller_head_aw_m_s2: ArrayLike) -> np.ndarray:
    """``100 (p_i - c_i) / p_i`` per seed [%], the same seeds in the same order."""
    p, c = _same_length(passive_head_aw_m_s2, controller_head_aw_m_s2)
    if (p <= 0.0).any():
        msg = f"passive_head_aw_m_s2={p.tolist()!r} holds a value <= 0; expected > 0 m/s^2"
        raise ParameterError(msg)
    out: np.ndarray = 100.0 * (p - c) / p
    return out


def t_interval(values: ArrayLike, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """Mean and two-sided Student-t ``confidence`` interval of the mean of ``values``.

    One value: the interval is the value itself (a deterministic case).
    """
    x = require_finite_array("values", values)
    if x.ndim != 1 or x.size == 0:
        msg = f"values has shape {x.shape}; expected a non-empty 1-D array"
        raise ParameterError(msg)
    if not 0.0 < confidence < 1.0:
        msg = f"confidence={confidence!r} is out of range; expected 0 < confidence < 1"
        raise ParameterError(msg)
    mean = float(x.mean())
    if x.size == 1:
        return mean, mean, mean
    half = float(scipy.stats.t.ppf(0.5 + 0.5 * confidence, x.size - 1)
                 * x.std(ddof=1) / math.sqrt(x.size))
    return mean, mean - half, mean + half


def reduction_stats(passive_head_aw_m_s2: ArrayLike,
                    controller_head_aw_m_s2: ArrayLike) -> ReductionStats:
    """:class:`ReductionStats` of the paired reductions (see the module docstring)."""
    r = paired_reductions_pct(passive_head_aw_m_s2, controller_head_aw_m_s2)
    mean, low, high = t_interval(r)
    return ReductionStats(mean, low, high, int(r.size))


def share_of_limit(passive_head_aw_m_s2: ArrayLike, controller_head_aw_m_s2: ArrayLike,
                   limit_head_aw_m_s2: ArrayLike) -> float | None:
    """``sum (p - c) / sum (p - l)`` over the same seeds; None where the limit gains nothing."""
    p, c = _same_length(passive_head_aw_m_s2, controller_head_aw_m_s2)
    _, lim = _same_length(p, limit_head_aw_m_s2)
    gain = float(np.sum(p - lim))
    if not gain > 1e-12 * float(np.sum(p)):
        return None
    return float(np.sum(p - c)) / gain
