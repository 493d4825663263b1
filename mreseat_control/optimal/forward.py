"""The forward pass: an open-loop current trajectory through the plant, as the engine runs it.

The recursion of :meth:`~mreseat_plant.simulation.stepper.PlantStepper.advance` (and of
``simulate_batch``) for a fixed MRE frequency, over one segment of a record (the whole
record, or one window of it):

* the *applied* current of step ``k`` is ``a[k]`` (the command of sample ``k - d`` after the
  delay line of ``d = control_delay_steps``; the first ``d`` steps of a record apply the
  initial current);
* the coil turns it into the step-mean current ``m[k]`` (:mod:`.coil_map`);
* the plant steps ``[z[k+1], a_head[k+1]] = S(m[k]) @ [z[k], u[k], u[k+1]]`` with ``S(m)``
  interpolated linearly between the neighbouring 1 mA levels (:mod:`.tables`; with
  ``quantise=True`` the nearest level instead, which *is* the engine's plant).

The states are computed by :func:`~mreseat_control.optimal.scan.scan_blocks` on the augmented
state ``[z, 1]`` (13), the input term folded into the last column. The :class:`Tape` keeps
what the adjoint pass (:mod:`.adjoint`) needs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mreseat_control.optimal.coil_map import CoilMap
from mreseat_control.optimal.scan import BlockLayout, scan_blocks
from mreseat_control.optimal.tables import LevelTable

__all__ = ["BlockScan", "Segment", "Tape", "forward"]

BlockScan = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]
"""A recursion over matrices in block layout (:func:`~mreseat_control.optimal.scan.scan_blocks`)."""


@dataclass(frozen=True, slots=True)
class Segment:
    """One stretch of a record the solver works on.

    ``inputs[k] = [u[k], u[k+1]]`` (shape (N, 4)) for the ``N`` steps; ``z0`` the plant state
    at the segment's first sample, ``coil_start_a`` the coil current there.
    """

    table: LevelTable
    inputs: NDArray[np.float64]
    z0: NDArray[np.float64]
    coil: CoilMap
    coil_start_a: float

    @property
    def n_steps(self) -> int:
        """Number of steps ``N`` (the segment has ``N + 1`` samples)."""
        return int(self.inputs.shape[0])


@dataclass(frozen=True, slots=True)
class Tape:
    """Everything the adjoint of one forward pass needs."""

    mean_current_a: NDArray[np.float64]
    """``m[k]`` [A], shape (N,)."""
    index: NDArray[np.intp]
    alpha: NDArray[np.float64]
    layout: BlockLayout
    blocks: NDArray[np.float64]
    """The augmented matrices ``[[Phi(m[k]), c[k]], [0, 1]]`` in ``layout`` order,
    shape (L, C, 13, 13)."""
    head_row: NDArray[np.float64]
    """Interpolated head rows, shape (N, 16)."""
    states: NDArray[np.float64]
    """``z[0..N]``, shape (N + 1, 12)."""
    head_m_s2: NDArray[np.float64]
    """``a_head[1..N]`` [m/s^2], shape (N,)."""
    coil_end_a: float
    """Coil current at the segment's last sample [A]."""


def forward(segment: Segment, applied_a: NDArray[np.float64], *, quantise: bool = False,
            chunk_steps: int | None = None, scan: BlockScan = scan_blocks) -> Tape:
    """Run ``applied_a`` (shape (N,), [A]) through the segment; see the module docstring.

    ``scan`` is the recursion (:func:`~mreseat_control.optimal.scan.scan_blocks`, or its
    loop reference ``scan_blocks_loop`` for the benchmark).
    """
    table = segment.table
    mean, coil_end = segment.coil.mean_current(applied_a, segment.coil_start_a)
    if quantise:
        index = np.rint(np.clip(mean, 0.0, table.max_current_a)
                        / table.current_resolution_a).astype(np.intp)
        alpha = np.zeros(index.shape)
    else:
        index, alpha = table.cell(mean)
    n_steps = index.size
    n = table.phi.shape[1]
    layout = BlockLayout(n_steps, chunk_steps)
    slot_step = np.where(layout.valid, layout.order, 0)
    slot_index = index[slot_step]
    blocks = np.take(table.phi_aug, slot_index, axis=0)
    gamma = np.take(table.gamma, index, axis=0)
    head_row = np.take(table.head, index, axis=0)
    if not quantise:
        slope = np.take(table.d_phi_aug, slot_index, axis=0)
        slope *= alpha[slot_step][:, None, None]
        blocks += slope
        gamma += alpha[:, None, None] * np.take(table.d_gamma, index, axis=0)
        head_row += alpha[:, None] * np.take(table.d_head, index, axis=0)
    drive = np.einsum("kij,kj->ki", gamma, segment.inputs)
    blocks[:, :n, n] = drive[slot_step]
    if layout.pad:
        blocks[~layout.valid] = np.eye(n + 1)
    x0 = np.append(segment.z0, 1.0)
    shaped = blocks.reshape(layout.length, layout.chunks, n + 1, n + 1)
    states = layout.natural(scan(shaped, x0))[:n_steps + 1, :n]
    head = (np.einsum("ki,ki->k", head_row[:, :n], states[:-1])
            + np.einsum("ki,ki->k", head_row[:, n:], segment.inputs))
    return Tape(mean_current_a=mean, index=index, alpha=alpha, layout=layout, blocks=shaped,
                head_row=head_row, states=states, head_m_s2=head, coil_end_a=coil_end)
