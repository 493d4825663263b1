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

__all__ = ["BlockLayout", "ltv_scan", "ltv_scan_loop", "scan_blocks", "scan_blocks_loop"]


class BlockLayout:
    """The chunking of ``N`` steps into ``C`` chunks of ``L`` steps, stored step-major.

    Slot ``(i, c)`` (row-major in an ``(L, C)`` array) holds step ``c L + i``; the last
    ``pad = C L - N`` steps are padding (identity matrices). Callers gather their per-step
    matrices straight into this order (``order``), which saves a transposed copy.
    """

    def __init__(self, n_steps: int, chunk_steps: int | None = None) -> None:
        if n_steps < 1:
            msg = f"n_steps={n_steps!r} is out of range; expected an integer >= 1"
            raise ParameterError(msg)
        length = int(chunk_steps) if chunk_steps else max(8, math.ceil(math.sqrt(n_steps)))
        self.n_steps = int(n_steps)
        self.length = min(max(length, 1), self.n_steps)
        self.chunks = math.ceil(self.n_steps / self.length)
        self.slots = self.chunks * self.length
        self.pad = self.slots - self.n_steps
        grid = np.arange(self.slots).reshape(self.chunks, self.length)
        self.order: NDArray[np.intp] = np.ascontiguousarray(grid.T).ravel()
        """Step of each slot (``>= n_steps``: padding)."""
        self.valid: NDArray[np.bool_] = self.order < self.n_steps

    def natural(self, states: NDArray[np.float64]) -> NDArray[np.float64]:
        """States ``x[0..C L]`` in time order from :func:`scan_blocks`' (L + 1, C, m)."""
        m = states.shape[-1]
        out = np.empty((self.slots + 1, m))
        out[:self.slots] = states[:self.length].transpose(1, 0, 2).reshape(self.slots, m)
        out[self.slots] = states[self.length, self.chunks - 1]
        return out


def scan_blocks(blocks: NDArray[np.float64], x0: NDArray[np.float64]) -> NDArray[np.float64]:
    """The recursion over matrices in :class:`BlockLayout` order, shape (L, C, m, m).

    Returns ``states`` of shape (L + 1, C, m): ``states[i, c] = x[c L + i]`` (and
    ``states[L, c] = x[(c + 1) L]``).
    """
    length, chunks, m = blocks.shape[0], blocks.shape[1], blocks.shape[2]
    prod = blocks[0].copy()
    spare = np.empty_like(prod)
    for i in range(1, length):
        np.matmul(blocks[i], prod, out=spare)
        prod, spare = spare, prod
    states = np.empty((length + 1, chunks, m, 1))
    x = np.asarray(x0, dtype=float).copy()
    for c in range(chunks):
        states[0, c, :, 0] = x
        x = prod[c] @ x
    for i in range(length):
        np.matmul(blocks[i], states[i], out=states[i + 1])
    return states[:, :, :, 0]


def scan_blocks_loop(blocks: NDArray[np.float64], x0: NDArray[np.float64]
                     ) -> NDArray[np.float64]:
    """:func:`scan_blocks` as a plain loop of matrix-vector products in time order (the
    reference of the benchmark: the same result, ``N`` numpy calls)."""
    length, chunks, m = blocks.shape[0], blocks.shape[1], blocks.shape[2]
    states = np.empty((length + 1, chunks, m))
    x = np.asarray(x0, dtype=float).copy()
    dot = np.dot
    for c in range(chunks):
        column = blocks[:, c]
        for i in range(length):
            states[i, c] = x
            x = dot(column[i], x)
    states[length, :chunks - 1] = states[0, 1:]
    states[length, chunks - 1] = x
    return states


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
    layout = BlockLayout(n_steps, chunk_steps)
    blocks = np.empty((layout.slots, m, m))
    blocks[layout.valid] = mats[layout.order[layout.valid]]
    blocks[~layout.valid] = np.eye(m)
    states = scan_blocks(blocks.reshape(layout.length, layout.chunks, m, m), x0)
    return layout.natural(states)[:n_steps + 1]


def ltv_scan_loop(matrices: NDArray[np.float64], x0: NDArray[np.float64]
                  ) -> NDArray[np.float64]:
    """The same recursion as a plain loop (the reference of the tests and the benchmark)."""
    n_steps = matrices.shape[0]
    out = np.empty((n_steps + 1, x0.shape[0]))
    out[0] = x0
    for k in range(n_steps):
        np.dot(matrices[k], out[k], out[k + 1])
    return out
