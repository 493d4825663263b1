"""The constant-current plant solved over a whole horizon without a loop over samples.

At one level the plant is the LTI recursion ``z[k+1] = phi z[k] + gamma0 u[k] + gamma1 u[k+1]``
(thesis Eqs 5-1..5-11 discretised); :func:`constant_current_states` solves it in modal
coordinates. The constant and switching engines are built on it.
"""

from __future__ import annotations

import numpy as np
import scipy.signal
from numpy.typing import NDArray

from mreseat_core.errors import SimulationError
from mreseat_plant.simulation.plant import LevelMatrices

__all__ = ["constant_current_states"]

_SUBNORMAL_GUARD = 1e-150
"""Offset of the modal coordinates in :func:`constant_current_states` (see there)."""


def constant_current_states(level: LevelMatrices, inputs: NDArray[np.float64],
                            z0: NDArray[np.float64]) -> NDArray[np.float64]:
    """States of the LTI recursion at one level for the whole horizon, without a loop.

    ``z[k+1] = phi z[k] + gamma0 u[k] + gamma1 u[k+1]`` is diagonalised,
    ``phi = V diag(lam) V^-1``; each modal coordinate ``q[k+1] = lam q[k] + g[k]`` is one
    first-order ``scipy.signal.lfilter``, one per complex-conjugate pair (the partner is
    its conjugate) and per real mode.

    Parameters
    ----------
    level : LevelMatrices
        The discrete plant at the constant level.
    inputs : ndarray, shape (n, 2)
        ``u = [x0, x0']`` per sample.
    z0 : ndarray, shape (12,)
        State at sample 0.

    Returns
    -------
    ndarray, shape (n, 12)

    Raises
    ------
    SimulationError
        ``phi`` (nearly) defective: eigenvector matrix condition number above 1e9.
    """
    modal = level.modal()
    if not modal.usable:
        msg = (f"phi at {level.current_a:g} A is (nearly) defective (eigenvector condition "
               f"number {modal.condition:.3g}); use the step engine")
        raise SimulationError(msg)
    n = inputs.shape[0]
    states = np.empty((n, z0.size))
    states[0] = z0
    if n == 1:
        return states
    pair_inputs = np.empty((4, n - 1))
    pair_inputs[:2] = inputs[:-1].T
    pair_inputs[2:] = inputs[1:].T
    n_c = modal.lam_complex.size
    buffer = np.empty((n - 1, modal.output_matrix.shape[0]))
    # The modal coordinates are shifted by a negligible constant b so that fast decaying
    # modes never reach subnormal floats (slow arithmetic): q' = q + b solves the same
    # recursion with g + (1 - lam) b.
    if n_c:
        b = _SUBNORMAL_GUARD * (1.0 + 1.0j)
        g = modal.weights_complex @ pair_inputs
        g += ((1.0 - modal.lam_complex) * b)[:, None]
        q0 = modal.inv_complex @ z0 + b
        view = buffer[:, : 2 * n_c].view(np.complex128)
        for m, lam_m in enumerate(modal.lam_complex):
            view[:, m] = scipy.signal.lfilter([1.0], [1.0, -lam_m], g[m], zi=[lam_m * q0[m]])[0]
    if modal.lam_real.size:
        b_r = _SUBNORMAL_GUARD
        g_r = modal.weights_real @ pair_inputs
        g_r += ((1.0 - modal.lam_real) * b_r)[:, None]
        q0_r = modal.inv_real @ z0 + b_r
        for m, lam_m in enumerate(modal.lam_real):
            buffer[:, 2 * n_c + m] = scipy.signal.lfilter([1.0], [1.0, -lam_m], g_r[m],
                                                          zi=[lam_m * q0_r[m]])[0]
    # Remove the guard offset after the change of coordinates (one 12-vector).
    offset = np.empty(modal.output_matrix.shape[0])
    offset[0:2 * n_c:2] = _SUBNORMAL_GUARD
    offset[1:2 * n_c:2] = _SUBNORMAL_GUARD
    offset[2 * n_c:] = _SUBNORMAL_GUARD
    with np.errstate(over="ignore", invalid="ignore"):  # an unstable level is reported later
        np.matmul(buffer, modal.output_matrix, out=states[1:])
        states[1:] -= offset @ modal.output_matrix
    return states
