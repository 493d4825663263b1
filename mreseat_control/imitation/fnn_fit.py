"""The thesis's FNN given the target it lacked: its layer-5 weights fitted to the limit.

The Mamdani FNN of sections 5.4-5.5 (:mod:`mreseat_control.fnn`) maps two inputs, the head
acceleration ``a4`` and the seat-floor relative velocity ``v_r``, to a current. With its
membership ranges ``alpha``, ``beta`` fixed its output is **linear** in the seven layer-5
weights (Eq. 5-27: ``O5 = sum_i w_i O4_i C_i / sum_i O4_i``), so the weights that best
reproduce the limit's currents on a set of pairs are a bounded linear least-squares problem
(``scipy.optimize.lsq_linear``, ``w >= 0``), solved exactly instead of by the thesis's
online gradient step (Eqs 5-28..5-31). ``alpha`` and ``beta`` are searched on a grid.

This measures what the thesis's controller structure can express of the limit's policy
(its fit on the pairs); ``v_r`` is taken from the observer's estimate (``dq_seat``), which
is within 1 % of the measured one in the simulated loop (docs/controllers.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from mreseat_control.fnn.parameters import (
    N_SETS,
    OUTPUT_CENTRES_A,
    FnnParameters,
    MembershipSets,
)
from mreseat_control.fnn.rules import RULES_BY_CONSEQUENT
from mreseat_control.limits import COIL_MAX_CURRENT_A

__all__ = ["FnnFit", "fit_fnn_weights", "fnn_design_matrix", "search_fnn"]


def fnn_design_matrix(params: FnnParameters, head_accel_m_s2: NDArray[np.float64],
                      relative_velocity_m_s: NDArray[np.float64]) -> NDArray[np.float64]:
    """``A`` with ``O5 = A w`` (N, 7): ``A[k, i] = O4_i C_i / sum O4`` (Eqs 5-23..5-27).

    Rows whose memberships all underflow keep the nearest rule alone, as the reference does.
    """
    sets = MembershipSets.from_parameters(params)
    x1 = np.asarray(head_accel_m_s2, dtype=float)[:, None]
    x2 = np.asarray(relative_velocity_m_s, dtype=float)[:, None]
    mu_a = np.exp(-((x1 - np.asarray(sets.centres_a)) ** 2) * sets.k_a)
    mu_b = np.exp(-((x2 - np.asarray(sets.centres_b)) ** 2) * sets.k_b)
    o3 = np.minimum(mu_a[:, :, None], mu_b[:, None, :])
    o4 = np.stack([np.max(np.stack([o3[:, n, m] for n, m in rules]), axis=0)
                   for rules in RULES_BY_CONSEQUENT], axis=1)
    total = o4.sum(axis=1, keepdims=True)
    dead = total[:, 0] <= 1e-300
    if np.any(dead):
        na = np.argmin(np.abs(x1[dead] - np.asarray(sets.centres_a)), axis=1)
        nb = np.argmin(np.abs(x2[dead] - np.asarray(sets.centres_b)), axis=1)
        lone = np.zeros((int(dead.sum()), N_SETS))
        for row, (a, b) in enumerate(zip(na, nb, strict=True)):
            for k, rules in enumerate(RULES_BY_CONSEQUENT):
                if (int(a), int(b)) in rules:
                    lone[row, k] = 1.0
        o4[dead] = lone
        total[dead] = 1.0
    return np.asarray(o4 * OUTPUT_CENTRES_A / total, dtype=float)


@dataclass(frozen=True, slots=True)
class FnnFit:
    """Fitted FNN parameters and their fit on the pairs they were fitted on."""

    params: FnnParameters
    rms_current_error_a: float
    agreement: float
    """On/off agreement ``(O5 > 1 A) == (I_limit > 1 A)``."""


def fit_fnn_weights(alpha_m_s2: float, beta_m_s: float, head_accel_m_s2: NDArray[np.float64],
                    relative_velocity_m_s: NDArray[np.float64],
                    currents_a: NDArray[np.float64],
                    sample_weights: NDArray[np.float64] | None = None) -> FnnFit:
    """The layer-5 weights (>= 0) of least weighted squared current error at fixed ranges."""
    base = FnnParameters(alpha_m_per_s2=alpha_m_s2, beta_m_per_s=beta_m_s)
    a = fnn_design_matrix(base, head_accel_m_s2, relative_velocity_m_s)
    y = np.asarray(currents_a, dtype=float)
    v = (np.full(y.size, 1.0 / y.size) if sample_weights is None
         else np.asarray(sample_weights, dtype=float) / float(np.sum(sample_weights)))
    root = np.sqrt(v)[:, None]
    res = scipy.optimize.lsq_linear(a * root, y * root[:, 0], bounds=(0.0, np.inf))
    weights = tuple(float(w) for w in res.x)
    out = np.clip(a @ res.x, 0.0, COIL_MAX_CURRENT_A)
    params = FnnParameters(alpha_m_per_s2=alpha_m_s2, beta_m_per_s=beta_m_s,
                           output_weights=weights)
    half = 0.5 * COIL_MAX_CURRENT_A
    return FnnFit(params, float(np.sqrt(v @ (out - y) ** 2)),
                  float(v @ ((out > half) == (y > half))))


def search_fnn(head_accel_m_s2: NDArray[np.float64], relative_velocity_m_s: NDArray[np.float64],
               currents_a: NDArray[np.float64], alphas_m_s2: NDArray[np.float64],
               betas_m_s: NDArray[np.float64],
               sample_weights: NDArray[np.float64] | None = None) -> FnnFit:
    """:func:`fit_fnn_weights` on every (alpha, beta) of the grid; the least rms error."""
    best: FnnFit | None = None
    for alpha in alphas_m_s2:
        for beta in betas_m_s:
            fit = fit_fnn_weights(float(alpha), float(beta), head_accel_m_s2,
                                  relative_velocity_m_s, currents_a, sample_weights)
            if best is None or fit.rms_current_error_a < best.rms_current_error_a:
                best = fit
    assert best is not None
    return best
