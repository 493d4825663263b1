"""The gradient check the solver reports: adjoint against central differences.

The gradient is checked in two parts whose product is the full chain rule:

* the plant and objective part ``dJ/dm`` (step-mean currents): along ``n_directions``
  random directions (uniform random magnitudes in ``[0, 1]`` with the signs of the adjoint
  gradient, so that ``g . d`` is far from zero even near an optimum, where a Gaussian
  direction's ``g . d`` nearly cancels and the relative error would measure only rounding
  of the objective), the central difference
  ``(J(m + h d) - J(m - h d)) / 2h`` with ``h = 0.4 dI`` at a point whose currents sit at the
  *midpoints* of their 1 mA cells (the given point moved by at most 0.5 mA), so that no
  perturbed current crosses a level: the surrogate is smooth there and the difference has
  no kink error (the relative error then measures the adjoint, ~1e-9 with rounding);
* the coil part ``dJ/da = coil^T dJ/dm``, a linear map: the dot-product test
  ``<coil(d a), g> = <d a, coil^T g>`` on random vectors (rounding level).

The reported error is the largest relative error of either part.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mreseat_control.optimal.adjoint import adjoint
from mreseat_control.optimal.coil_map import CoilMap
from mreseat_control.optimal.forward import Segment, forward
from mreseat_control.optimal.objective import Objective, PastSums

__all__ = ["gradient_check"]


def gradient_check(segment: Segment, objective: Objective, past: PastSums,
                   mean_current_a: NDArray[np.float64], *, n_directions: int = 3,
                   seed: int = 0) -> float:
    """Largest relative error of the adjoint gradient (see the module docstring)."""
    rng = np.random.default_rng(seed)
    table = segment.table
    di = table.current_resolution_a
    top = table.n_levels - 2
    cells = np.clip(np.floor(np.asarray(mean_current_a) / di), 0, top)
    point = (cells + 0.5) * di
    ideal = Segment(table=table, inputs=segment.inputs, z0=segment.z0,
                    coil=CoilMap(ideal=True), coil_start_a=segment.coil_start_a)

    def value(m: NDArray[np.float64]) -> float:
        tape = forward(ideal, m)
        return objective.value_and_grad(past, tape.head_m_s2, tape.mean_current_a)[0]

    tape = forward(ideal, point)
    _, grad_head, grad_mean = objective.value_and_grad(past, tape.head_m_s2,
                                                       tape.mean_current_a)
    grad = adjoint(ideal, tape, grad_head, grad_mean)
    step = 0.4 * di
    worst = 0.0
    for _ in range(int(n_directions)):
        d = rng.uniform(0.0, 1.0, point.size) * np.sign(grad)
        fd = (value(point + step * d) - value(point - step * d)) / (2.0 * step)
        ad = float(grad @ d)
        worst = max(worst, abs(fd - ad) / max(abs(fd), abs(ad), 1e-300))
    if not segment.coil.ideal:
        for _ in range(int(n_directions)):
            da = rng.standard_normal(point.size)
            g = rng.standard_normal(point.size)
            lhs = float(segment.coil.mean_current(da, 0.0)[0] @ g)
            rhs = float(da @ segment.coil.adjoint(g))
            worst = max(worst, abs(lhs - rhs) / max(abs(lhs), abs(rhs), 1e-300))
    return worst
