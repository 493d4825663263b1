"""The FNN's command for arrays of inputs and parameter sets at once (numpy).

The vectorised form of :mod:`mreseat_control.fnn.reference` that the PSO training needs
(every particle's FLC in one call per simulated step): the inputs are normalised by their
half ranges, ``u = x / alpha``, so that one set of unit centres ``[-1, 1]`` serves every
parameter set; the 49 rule strengths are routed through Table 5.2 and max-aggregated per
consequent with :func:`numpy.maximum.reduceat`. It agrees with the scalar reference to about
1e-15 (numpy's ``exp`` and the normalisation round differently), not to the last bit.

References
----------
.. [1] Thesis ch. 5, Eqs 5-23..5-27, Table 5.2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_control.fnn.parameters import N_SETS, OUTPUT_CENTRES_A, fwhm_sigma
from mreseat_control.fnn.reference import UNDERFLOW_STRENGTH
from mreseat_control.fnn.rules import RULE_TABLE, consequent_grouping
from mreseat_control.limits import COIL_MAX_CURRENT_A

__all__ = ["batch_command", "normalised_command"]

_UNIT_CENTRES: NDArray[np.float64] = np.linspace(-1.0, 1.0, N_SETS)
_K_UNIT = 1.0 / (2.0 * fwhm_sigma(1.0) ** 2)
_ORDER, _STARTS = consequent_grouping()


def normalised_command(u_a: NDArray[np.float64], u_b: NDArray[np.float64],
                       output_weights: ArrayLike | None = None) -> NDArray[np.float64]:
    """Clamped command [A] for normalised inputs ``u_a = a4 / alpha``, ``u_b = v_r / beta``.

    Parameters
    ----------
    u_a, u_b
        Normalised inputs of one shape ``S`` [-].
    output_weights
        Layer-5 weights, shape ``(..., 7)`` broadcasting against ``S`` (default all 1).

    Returns
    -------
    numpy.ndarray
        ``O^5`` clamped to ``[0, COIL_MAX_CURRENT_A]`` (section 5.4), shape ``S``.
    """
    da = u_a[..., None] - _UNIT_CENTRES
    db = u_b[..., None] - _UNIT_CENTRES
    mu_a = np.exp(-_K_UNIT * da * da)
    mu_b = np.exp(-_K_UNIT * db * db)
    strengths = np.minimum(mu_b[..., :, None], mu_a[..., None, :]).reshape((*u_a.shape, -1))
    o4 = np.maximum.reduceat(strengths[..., _ORDER], _STARTS, axis=-1)
    den = o4.sum(axis=-1)
    if output_weights is None:
        num = o4 @ OUTPUT_CENTRES_A
    else:
        num = (o4 * np.asarray(output_weights, dtype=float)) @ OUTPUT_CENTRES_A
    if den.size == 0 or den.min() > UNDERFLOW_STRENGTH:
        o5: NDArray[np.float64] = num / den
    else:
        # Memberships underflowed somewhere: there the nearest sets' rule alone fires (as
        # in the reference).
        fires = den > UNDERFLOW_STRENGTH
        weights = (np.ones(N_SETS) if output_weights is None
                   else np.asarray(output_weights, dtype=float))
        n = np.clip(np.rint((u_a + 1.0) * 3.0), 0, N_SETS - 1).astype(np.intp)
        m = np.clip(np.rint((u_b + 1.0) * 3.0), 0, N_SETS - 1).astype(np.intp)
        k = RULE_TABLE[m, n]
        w_k = np.take_along_axis(np.broadcast_to(weights, (*k.shape, N_SETS)), k[..., None],
                                 axis=-1)[..., 0]
        o5 = np.where(fires, num / np.where(fires, den, 1.0), w_k * OUTPUT_CENTRES_A[k])
    limited: NDArray[np.float64] = np.minimum(np.maximum(o5, 0.0), COIL_MAX_CURRENT_A)
    return limited


def batch_command(
    head_accel_m_per_s2: ArrayLike,
    relative_velocity_m_per_s: ArrayLike,
    alpha_m_per_s2: ArrayLike,
    beta_m_per_s: ArrayLike,
    output_weights: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Clamped FNN command [A] for arrays of inputs and (broadcast) parameters.

    All of ``a4`` [m/s^2], ``v_r`` [m/s], ``alpha`` [m/s^2] and ``beta`` [m/s] broadcast to
    one shape ``S``; ``output_weights`` has shape ``(..., 7)`` (default all ones). See
    :func:`normalised_command`.
    """
    x1, x2, alpha, beta = np.broadcast_arrays(
        np.asarray(head_accel_m_per_s2, dtype=float),
        np.asarray(relative_velocity_m_per_s, dtype=float),
        np.asarray(alpha_m_per_s2, dtype=float), np.asarray(beta_m_per_s, dtype=float))
    return normalised_command(x1 * (1.0 / alpha), x2 * (1.0 / beta), output_weights)
