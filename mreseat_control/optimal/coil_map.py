"""The coil between the applied command and the current the MRE sees, and its adjoint.

The engine (:mod:`mreseat_plant.simulation.coil`) holds the command ``a[k]`` over step
``k`` and uses the step-mean current ``m[k]`` for the plant level:

* ideal coil: ``m[k] = a[k]`` (the command clamped to ``[0, I_max]``; the limit solver
  keeps it in that box, so the clamp is inactive);
* first-order lag (``tau = L/R``): ``I[k+1] = e I[k] + (1 - e) a[k]``, ``m[k] = beta I[k] +
  (1 - beta) a[k]`` with ``e = exp(-dt/tau)``, ``beta = (tau/dt)(1 - e)``.

Both are linear in ``a``, so the adjoint is the transposed recursion (run backward). The
lag model's slew limit and clamps are nonlinear; within the box ``[0, I_max]`` the clamps
never act (the lag is a convex combination), and the slew limit never binds when
``I_max (1 - e) <= slew dt`` (the default 20 ms, 200 A/s coil: 0.098 A <= 0.2 A per 1 ms
step). :func:`coil_map_for` refuses a coil whose slew limit could bind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.signal
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError
from mreseat_plant.simulation.coil import CoilDriverParameters

__all__ = ["CoilMap", "coil_map_for"]


@dataclass(frozen=True, slots=True)
class CoilMap:
    """``a -> m`` of one coil model (see the module docstring); ``decay = e``, ``beta``."""

    ideal: bool
    decay: float = 0.0
    beta: float = 0.0

    def mean_current(self, applied_a: NDArray[np.float64], start_current_a: float
                     ) -> tuple[NDArray[np.float64], float]:
        """Step-mean currents ``m`` [A] of the applied commands, and the end current [A]."""
        a = np.asarray(applied_a, dtype=float)
        if self.ideal or a.size == 0:
            return a.copy(), float(a[-1]) if a.size else start_current_a
        e, beta = self.decay, self.beta
        # I[k+1] = e I[k] + (1 - e) a[k], I[0] = start
        end = scipy.signal.lfilter([1.0 - e], [1.0, -e], a, zi=[e * start_current_a])[0]
        start = np.empty_like(a)
        start[0] = start_current_a
        start[1:] = end[:-1]
        return beta * start + (1.0 - beta) * a, float(end[-1])

    def adjoint(self, grad_mean: NDArray[np.float64]) -> NDArray[np.float64]:
        """``dJ/da`` from ``dJ/dm`` (the transposed map)."""
        g = np.asarray(grad_mean, dtype=float)
        if self.ideal or g.size == 0:
            return g.copy()
        e, beta = self.decay, self.beta
        # r[k] = dJ/dI[k+1] = beta g[k+1] + e r[k+1], r[N-1] = 0 (the last end current is unused)
        src = np.zeros_like(g)
        src[:-1] = beta * g[1:]
        r = scipy.signal.lfilter([1.0], [1.0, -e], src[::-1])[::-1]
        out: NDArray[np.float64] = (1.0 - beta) * g + (1.0 - e) * r
        return out


def coil_map_for(coil: CoilDriverParameters | None, max_current_a: float, dt_s: float
                 ) -> CoilMap:
    """The :class:`CoilMap` of a simulation config's coil (``None`` = ideal).

    Raises
    ------
    ParameterError
        A lag coil whose slew limit could bind within ``[0, max_current_a]`` (the limit
        solver needs a linear coil), or whose current limit is below the isolator's.
    """
    if coil is None:
        return CoilMap(ideal=True)
    tau = coil.time_constant_s
    decay = math.exp(-dt_s / tau) if tau > 0.0 else 0.0
    largest_step = max_current_a * (1.0 - decay)
    if largest_step > coil.slew_rate_a_per_s * dt_s:
        msg = (f"coil slew_rate_a_per_s={coil.slew_rate_a_per_s!r} could bind (a step of "
               f"{largest_step:.4g} A in {dt_s:g} s with time_constant_s={tau!r}); the limit "
               "solver needs a linear coil: expected slew_rate_a_per_s >= "
               f"{largest_step / dt_s:.4g} A/s")
        raise ParameterError(msg)
    if coil.max_current_a < max_current_a:
        msg = (f"coil max_current_a={coil.max_current_a!r} is below the box "
               f"{max_current_a!r} A of the limit solver; expected them equal")
        raise ParameterError(msg)
    if tau <= 0.0:
        return CoilMap(ideal=True)
    beta = (tau / dt_s) * (1.0 - decay)
    return CoilMap(ideal=False, decay=decay, beta=beta)
