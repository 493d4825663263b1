"""One window of a receding-horizon solve: its optimum, and the past it commits.

Shared by the receding-horizon optimum with a limited preview (:mod:`.preview`) and the
DAgger relabelling of the learned policy (:mod:`mreseat_control.imitation.dagger`): both
re-plan the per-step currents over a window with the committed past as constants (the
objective's running sums, :class:`~.objective.PastSums`), then apply the first part.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from mreseat_control.optimal.adjoint import adjoint
from mreseat_control.optimal.forward import Segment, forward
from mreseat_control.optimal.objective import Objective, PastSums
from mreseat_control.optimal.problem import RecordProblem

__all__ = ["commit", "solve_window"]


def solve_window(segment: Segment, objective: Objective, past: PastSums,
                 x0: NDArray[np.float64], top_a: float,
                 max_iter: int) -> tuple[NDArray[np.float64], int]:
    """The currents [A] of ``segment`` (box ``0..top_a``) that minimise ``objective`` after
    ``past``: L-BFGS-B from ``x0`` with the adjoint gradient, at most ``max_iter``
    iterations; the better of its result and ``x0`` (it may stop above its start), and the
    iterations it took."""

    def fun(x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        tape = forward(segment, np.clip(x, 0.0, top_a))
        value, gh, gm = objective.value_and_grad(past, tape.head_m_s2, tape.mean_current_a)
        return value, adjoint(segment, tape, gh, gm)

    res = scipy.optimize.minimize(fun, x0, jac=True, method="L-BFGS-B",
                                  bounds=[(0.0, top_a)] * x0.size,
                                  options={"maxiter": int(max_iter),
                                           "maxfun": 3 * int(max_iter),
                                           "ftol": 0.0, "gtol": 1e-12})
    best = np.clip(res.x, 0.0, top_a) if float(res.fun) <= fun(x0)[0] else x0
    return best, int(res.nit)


def commit(problem: RecordProblem, objective: Objective, past: PastSums, start: int, end: int,
           state: NDArray[np.float64], coil_a: float, applied_a: NDArray[np.float64]
           ) -> tuple[PastSums, NDArray[np.float64], float]:
    """Apply ``applied_a`` over steps ``start..end`` from ``state`` and coil current
    ``coil_a``: the objective's past after them, the state and the coil current at ``end``."""
    committed = forward(problem.segment(start, end, state, coil_a), applied_a)
    return (objective.advance(past, committed.head_m_s2, committed.mean_current_a),
            committed.states[-1], committed.coil_end_a)
