"""The reverse-mode adjoint of :func:`~mreseat_control.optimal.forward.forward`.

For an objective ``J`` of the head accelerations ``a_head[1..N]`` (and, optionally, of the
step-mean currents), with ``g[k] = dJ/da_head[k+1]``, the co-states ``lam[k] = dJ/dz[k]``
obey the transposed recursion, run backward from ``lam[N] = 0``::

    lam[k] = Phi(m[k])^T lam[k+1] + g[k] h_z(m[k])          (h = head row of S)

and the gradient with respect to the step-mean current is, with the surrogate's chord
slopes ``dS/dm = (S[l+1] - S[l]) / dI`` (:mod:`.tables`)::

    dJ/dm[k] = lam[k+1] . (dPhi z[k] + dGamma [u[k], u[k+1]]) / dI
               + g[k] dh . [z[k], u[k], u[k+1]] / dI  (+ the direct term of the objective)

then ``dJ/da = coil^T dJ/dm`` (:meth:`.coil_map.CoilMap.adjoint`). This is the exact
gradient of the surrogate (checked against central differences by the solver and by
``tests/test_optimal_limit.py``); one pass costs about what the forward pass costs.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mreseat_control.optimal.forward import BlockScan, Segment, Tape
from mreseat_control.optimal.scan import scan_blocks

__all__ = ["adjoint"]


def adjoint(segment: Segment, tape: Tape, grad_head: NDArray[np.float64],
            grad_mean: NDArray[np.float64] | None = None, *,
            scan: BlockScan = scan_blocks) -> NDArray[np.float64]:
    """``dJ/da`` [per A], shape (N,), from ``grad_head = dJ/da_head[1..N]`` (shape (N,)).

    ``grad_mean`` adds a direct ``dJ/dm`` (e.g. the coil-energy term).
    """
    table = segment.table
    layout, head_row = tape.layout, tape.head_row
    n_steps = head_row.shape[0]
    n = table.phi.shape[1]
    # Backward as a forward scan over reversed steps on the augmented co-state [lam, 1]:
    # slot (i, c) of the reversed layout is forward slot (L-1-i, C-1-c), forward step
    # C L - 1 - (c L + i); the forward's trailing padding becomes leading identities.
    rev = np.ascontiguousarray(tape.blocks[::-1, ::-1].transpose(0, 1, 3, 2))
    rev[:, :, n, :n] = 0.0
    drive = grad_head[:, None] * head_row[:, :n]
    step_of_slot = (layout.slots - 1 - layout.order).reshape(layout.length, layout.chunks)
    real = step_of_slot < n_steps
    rev[:, :, :n, n] = 0.0
    rev[real, :n, n] = drive[step_of_slot[real]]
    x0 = np.zeros(n + 1)
    x0[n] = 1.0
    co = layout.natural(scan(rev, x0))[:, :n]
    # co[j] = lam[N - (j - pad)]; lam[k + 1] for k = 0..N-1 is co[C L - 1 - k]
    lam_next = co[layout.slots - n_steps:layout.slots][::-1]
    z = tape.states[:-1]
    v = segment.inputs
    idx = tape.index
    d_state = (np.einsum("kij,kj->ki", np.take(table.d_phi, idx, axis=0), z)
               + np.einsum("kij,kj->ki", np.take(table.d_gamma, idx, axis=0), v))
    d_head = np.take(table.d_head, idx, axis=0)
    grad_m = (np.einsum("ki,ki->k", lam_next, d_state)
              + grad_head * (np.einsum("ki,ki->k", d_head[:, :n], z)
                             + np.einsum("ki,ki->k", d_head[:, n:], v)))
    grad_m /= table.current_resolution_a
    if grad_mean is not None:
        grad_m = grad_m + grad_mean
    return segment.coil.adjoint(grad_m)
