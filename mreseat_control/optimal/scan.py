"""A linear time-varying recursion ``x[k+1] = M[k] x[k]`` over a whole record, in chunks.

The forward pass of the semi-active limit (the plant with an affine input folded into an
augmented 13 x 13 matrix) and its adjoint (the transposed matrices, run backward) are
both this recursion with 10 000 different matrices. A Python loop of 10 000 small matrix
products costs ~3 us per step in numpy call overhead; instead the record is cut into ``C``
chunks of ``L`` steps (``C L >= N``, ``L ~ sqrt(N)``) and

1. the chunk transition products ``P_c = M[cL + L - 1] ... M[cL]`` are formed by ``L``
   batched matrix products over all chunks at once,
2. the chunk start states follow sequentially, ``x[(c+1) L] = P_c x[cL]`` (``C`` products),
3. the states inside every chunk follow from its start state, again ``L`` batched
   matrix-vector products over all chunks at once.

This is the same recursion (an exact reordering of the products, not an approximation):
the states agree with the plain loop to rounding (~1e-14 relative for the plant's stable
matrices; ``tests/test_optimal_limit.py``). Cost ~ ``2 L`` numpy calls instead of ``N``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError

__all__ = ["ltv_scan", "ltv_scan_loop"]


def ltv_scan(matrices: NDArray[np.float64], x0: NDArray[np.float64], *,
             chunk_steps: int | None = None) -> NDArray[np.float64]:
    """States ``x[0..N]`` of ``x[k+1] = matrices[k] @ x[k]``, shape (N + 1, m).

    Parameters
    ----------
    matrices : ndarray, shape (N, m, m)
    x0 : ndarray, shape (m,)
    chunk_steps : int, optional
        Steps per chunk ``L`` (default ``ceil(sqrt(N))``, at least 8).
    """
    mats = np.asarray(matrices, dtype=float)
    if mats.ndim != 3 or mats.shape[1] != mats.shape[2] or x0.shape != (mats.shape[1],):
        msg = (f"matrices has shape {mats.shape} and x0 {x0.shape}; expected (N, m, m) "
               "and (m,)")
        raise ParameterError(msg)
    n_steps, m = mats.shape[0], mats.shape[1]
    if n_steps == 0:
        return np.asarray(x0, dtype=float)[None].copy()
    length = int(chunk_steps) if chunk_steps else max(8, math.ceil(math.sqrt(n_steps)))
    length = min(length, n_steps)
    chunks = math.ceil(n_steps / length)
    pad = chunks * length - n_steps
    if pad:
        eye = np.broadcast_to(np.eye(m), (pad, m, m))
        mats = np.concatenate([mats, eye])
    # (L, C, m, m): step i of every chunk contiguous
    blocks = np.ascontiguousarray(mats.reshape(chunks, length, m, m).transpose(1, 0, 2, 3))
    prod = blocks[0].copy()
    spare = np.empty_like(prod)
    for i in range(1, length):
        np.matmul(blocks[i], prod, out=spare)
        prod, spare = spare, prod
    starts = np.empty((chunks, m))
    x = np.asarray(x0, dtype=float).copy()
    for c in range(chunks):
        starts[c] = x
        x = prod[c] @ x
    states = np.empty((length + 1, chunks, m, 1))
    states[0, :, :, 0] = starts
    for i in range(length):
        np.matmul(blocks[i], states[i], out=states[i + 1])
    inner = states[1:, :, :, 0].transpose(1, 0, 2).reshape(chunks * length, m)
    out = np.empty((n_steps + 1, m))
    out[0] = x0
    out[1:] = inner[:n_steps]
    return out


def ltv_scan_loop(matrices: NDArray[np.float64], x0: NDArray[np.float64]
                  ) -> NDArray[np.float64]:
    """The same recursion as a plain loop (the reference of the tests and the benchmark)."""
    n_steps = matrices.shape[0]
    out = np.empty((n_steps + 1, x0.shape[0]))
    out[0] = x0
    for k in range(n_steps):
        np.dot(matrices[k], out[k], out[k + 1])
    return out
