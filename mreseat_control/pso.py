"""Particle swarm optimisation with linearly decreasing inertia (thesis section 5.5.2).

A generic, seeded, box-bounded minimiser whose fitness is evaluated for the whole swarm at
once, so that an expensive fitness (the closed-loop seat simulation of the PSO-FNN
training) can be vectorised across particles.

Notes
-----
Velocity and position updates, thesis Eqs 5-32 and 5-33::

    v(t+1) = w v(t) + c1 r1 (p_id(t) - x(t)) + c2 r2 (p_gd(t) - x(t))
    x(t+1) = x(t) + v(t+1)

with ``r1, r2 ~ U[0, 1]`` drawn per particle and dimension, and the inertia decreasing
linearly with the iteration number (Eq. 5-34)::

    w = w_max - iter (w_max - w_min) / iter_max

``c1 = c2 = 2`` ("usually taken as 2"). The thesis gives neither ``w_max``/``w_min`` nor a
velocity limit; we use the common 0.9 / 0.4 (Shi & Eberhart 1998) and limit each velocity
component to ``velocity_limit_fraction`` (default 0.2) of the box width, and keep positions in
the box by clipping (a particle that hits a wall loses that velocity component).

References
----------
.. [1] Thesis ch. 5, Eqs 5-32..5-34 and Figure 5.5.
.. [2] Y. Shi, R. Eberhart, "A modified particle swarm optimizer", IEEE ICEC 1998.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError, SimulationError
from mreseat_core.validation import require_non_negative, require_positive

__all__ = ["PsoOptions", "PsoResult", "inertia_weight", "minimize"]

BatchFitness = Callable[[NDArray[np.float64]], NDArray[np.float64]]
"""``f(positions (N, D)) -> fitness (N,)``, to be minimised."""


@dataclass(frozen=True, slots=True)
class PsoOptions:
    """Swarm settings (thesis section 5.5.2)."""

    n_particles: int = 50
    """Swarm size N (thesis: 50)."""
    n_iterations: int = 30
    """``iter_max`` (not stated in the thesis)."""
    inertia_max: float = 0.9
    """``w_max`` of Eq. 5-34 (not stated; Shi & Eberhart's value)."""
    inertia_min: float = 0.4
    """``w_min`` of Eq. 5-34 (not stated; Shi & Eberhart's value)."""
    c1: float = 2.0
    """Cognitive acceleration constant (thesis: "usually taken as 2")."""
    c2: float = 2.0
    """Social acceleration constant (thesis: "usually taken as 2")."""
    velocity_limit_fraction: float = 0.2
    """Velocity limit per dimension as a fraction of the box width (not stated)."""

    def __post_init__(self) -> None:
        if int(self.n_particles) != self.n_particles or self.n_particles < 2:
            msg = f"n_particles={self.n_particles!r} is out of range; expected an integer >= 2"
            raise ParameterError(msg)
        if int(self.n_iterations) != self.n_iterations or self.n_iterations < 1:
            msg = f"n_iterations={self.n_iterations!r} is out of range; expected an integer >= 1"
            raise ParameterError(msg)
        require_non_negative("inertia_min", self.inertia_min)
        if not self.inertia_min <= self.inertia_max < 2.0:
            msg = (
                f"inertia_max={self.inertia_max!r} is out of range; expected "
                f"inertia_min ({self.inertia_min}) <= value < 2"
            )
            raise ParameterError(msg)
        require_non_negative("c1", self.c1)
        require_non_negative("c2", self.c2)
        require_positive("velocity_limit_fraction", self.velocity_limit_fraction)


@dataclass(frozen=True, slots=True)
class PsoResult:
    """Outcome of :func:`minimize`."""

    best_position: NDArray[np.float64]
    """Global best ``p_gd`` (D,)."""
    best_fitness: float
    """Fitness at ``best_position``."""
    history: NDArray[np.float64]
    """Global best fitness after initialisation and after each iteration (n_iterations + 1,)."""
    n_evaluations: int
    """Number of particle fitness evaluations."""


def inertia_weight(iteration: int, n_iterations: int, inertia_max: float,
                   inertia_min: float) -> float:
    """Inertia ``w`` at ``iteration`` (0-based) of ``n_iterations`` (thesis Eq. 5-34)."""
    return inertia_max - iteration * (inertia_max - inertia_min) / n_iterations


def minimize(
    fitness: BatchFitness,
    lower: ArrayLike,
    upper: ArrayLike,
    rng: np.random.Generator,
    options: PsoOptions | None = None,
    *,
    progress: Callable[[int, float], None] | None = None,
) -> PsoResult:
    """Minimise ``fitness`` over the box ``[lower, upper]`` with a particle swarm.

    Parameters
    ----------
    fitness
        Batch fitness ``f(X) -> (N,)`` for positions ``X`` of shape (N, D).
    lower, upper
        Box bounds, shape (D,).
    rng
        Seeded generator; the result is a deterministic function of its state.
    options
        Swarm settings (:class:`PsoOptions`).
    progress
        Called after each iteration with ``(iteration, best_fitness)``.

    Returns
    -------
    PsoResult
    """
    opts = options or PsoOptions()
    lo = np.atleast_1d(np.asarray(lower, dtype=float))
    hi = np.atleast_1d(np.asarray(upper, dtype=float))
    if lo.shape != hi.shape or lo.ndim != 1:
        msg = f"lower {lo.shape} and upper {hi.shape} must be 1-D arrays of one shape"
        raise ParameterError(msg)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
        msg = f"bounds lower={lo.tolist()} upper={hi.tolist()} must be finite with upper > lower"
        raise ParameterError(msg)
    n, d = int(opts.n_particles), lo.size
    width = hi - lo
    v_max = opts.velocity_limit_fraction * width

    def evaluate(x: NDArray[np.float64]) -> NDArray[np.float64]:
        values = np.asarray(fitness(x), dtype=float)
        if values.shape != (n,):
            msg = f"fitness returned shape {values.shape}; expected ({n},)"
            raise SimulationError(msg)
        # A diverged candidate is simply the worst possible, not an error of the search.
        return np.where(np.isfinite(values), values, np.inf)

    x = lo + rng.random((n, d)) * width
    v = (rng.random((n, d)) * 2.0 - 1.0) * v_max
    f = evaluate(x)
    p_best, p_fit = x.copy(), f.copy()
    g = int(np.argmin(p_fit))
    history = [float(p_fit[g])]
    for it in range(int(opts.n_iterations)):
        w = inertia_weight(it, int(opts.n_iterations), opts.inertia_max, opts.inertia_min)
        r1 = rng.random((n, d))
        r2 = rng.random((n, d))
        v = w * v + opts.c1 * r1 * (p_best - x) + opts.c2 * r2 * (p_best[g] - x)
        np.clip(v, -v_max, v_max, out=v)
        x = x + v
        outside = (x < lo) | (x > hi)
        x = np.clip(x, lo, hi)
        v[outside] = 0.0
        f = evaluate(x)
        better = f < p_fit
        p_best[better] = x[better]
        p_fit[better] = f[better]
        g = int(np.argmin(p_fit))
        history.append(float(p_fit[g]))
        if progress is not None:
            progress(it + 1, history[-1])
    return PsoResult(
        best_position=p_best[g].copy(),
        best_fitness=float(p_fit[g]),
        history=np.asarray(history),
        n_evaluations=n * (int(opts.n_iterations) + 1),
    )
