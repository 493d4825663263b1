"""Offline reference: the best current trajectory with full knowledge of the excitation.

What kind of bound
------------------
The current is restricted to a piecewise-constant trajectory over ``n_segments`` equal
segments of the record (open loop, knowing the whole floor motion in advance), and the
segment currents in ``[0, 2]`` A are optimised to minimise the Wk-weighted rms head
acceleration ``head_aw_m_s2`` with scipy's L-BFGS-B, started from the best constant current.
The gradient is a one-sided finite difference whose ``n_segments + 1`` perturbed
trajectories are simulated in one vectorised :func:`~mreseat_plant.simulation.batch.
simulate_batch` call.

The value returned is therefore **achievable** (it is the measured performance of an actual
trajectory) and is an *upper bound on the best performance achievable within the searched
class* (piecewise-constant currents on this segment grid). It is not a proof of global
optimality: L-BFGS-B finds a local optimum, and a faster-switching or feedback law outside
the class may do better. A controller measuring below the bound is possible and is
reported as such, never clipped to it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.optimize
import scipy.signal
from numpy.typing import NDArray

from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Measurement

if TYPE_CHECKING:
    from mreseat_plant.excitation.profiles import FloorExcitation
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["OfflineBound", "OfflineBoundController", "TrajectoryController",
           "offline_bound", "segment_controls"]


def segment_controls(segment_currents_a: NDArray[np.float64], n_samples: int
                     ) -> NDArray[np.float64]:
    """Per-sample commands (P, n) from segment currents (P, S): equal segments over n."""
    seg = np.atleast_2d(np.asarray(segment_currents_a, dtype=float))
    n_seg = seg.shape[1]
    index = np.minimum((np.arange(n_samples) * n_seg) // n_samples, n_seg - 1)
    return seg[:, index]


class TrajectoryController:
    """Open-loop replay of a per-sample current trajectory (the bound's realisation).

    ``step`` returns ``currents_a[k]`` for the ``k``-th call after :meth:`reset`.
    """

    def __init__(self, currents_a: NDArray[np.float64], name: str = "bound") -> None:
        self.currents_a = np.asarray(currents_a, dtype=float).ravel()
        if self.currents_a.size == 0 or not np.all(np.isfinite(self.currents_a)):
            msg = "currents_a must be a non-empty array of finite currents in A"
            raise ParameterError(msg)
        self.name = name
        self._k = 0

    def reset(self) -> None:
        """Restart the replay at sample 0."""
        self._k = 0

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """The next sample of the trajectory [A] (the last one is held)."""
        k = min(self._k, self.currents_a.size - 1)
        self._k += 1
        return float(self.currents_a[k])


@dataclass(frozen=True, slots=True)
class OfflineBound:
    """Outcome of :func:`offline_bound`."""

    segment_currents_a: NDArray[np.float64]
    """Optimised current per segment [A]."""
    currents_a: NDArray[np.float64]
    """Per-sample commands [A]."""
    head_aw_m_s2: float
    """Wk-weighted rms head acceleration of that trajectory [m/s^2] (the bound)."""
    start_head_aw_m_s2: float
    """The same at the start point (best constant current)."""
    start_current_a: float
    n_evaluations: int
    """Trajectories simulated."""
    success: bool
    message: str


def _aw_batch(head: NDArray[np.float64], fs_hz: float) -> NDArray[np.float64]:
    from mreseat_iso2631 import digital_sos

    aw = np.asarray(scipy.signal.sosfilt(digital_sos("Wk", fs_hz), head, axis=-1),
                    dtype=np.float64)
    rms: NDArray[np.float64] = np.sqrt(np.mean(aw * aw, axis=-1))
    return rms


def offline_bound(excitation: FloorExcitation, config: SimulationConfig | None = None, *,
                  n_segments: int = 50, max_current_a: float = COIL_MAX_CURRENT_A,
                  fd_step_a: float = 0.02, max_iter: int = 30,
                  start_current_a: float | None = None,
                  plant: DiscretePlant | None = None) -> OfflineBound:
    """Optimise a piecewise-constant current trajectory for ``excitation`` (see module doc).

    Parameters
    ----------
    excitation : FloorExcitation
        The whole floor record, known in advance.
    config : SimulationConfig, optional
        Simulation switches (fixed MRE frequency, as the batch path requires).
    n_segments : int
        Number of equal segments (default 50: 0.2 s each over 10 s).
    fd_step_a : float
        Finite-difference step [A]; well above the plant's 1 mA level quantum.
    max_iter : int
        L-BFGS-B iteration limit.
    start_current_a : float, optional
        Uniform start (default: the best constant current by sweep).
    plant : DiscretePlant, optional
        The seat to optimise for (default: the thesis seat).
    """
    from mreseat_control.best_constant import find_best_constant_current
    from mreseat_plant.simulation.batch import simulate_batch

    if int(n_segments) != n_segments or n_segments < 1:
        msg = f"n_segments={n_segments!r} is out of range; expected an integer >= 1"
        raise ParameterError(msg)
    n_seg = int(n_segments)
    n = excitation.n_samples
    if n_seg > n:
        msg = f"n_segments={n_seg} is out of range; expected <= the {n} samples of the record"
        raise ParameterError(msg)
    fs = 1.0 / excitation.dt_s
    if start_current_a is None:
        start_current_a = find_best_constant_current(excitation, config, n_grid=11,
                                                     max_current_a=max_current_a,
                                                     plant=plant).current_a
    count = [0]
    cache: dict[bytes, tuple[float, NDArray[np.float64]]] = {}

    def fun_grad(x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        x = np.clip(x, 0.0, max_current_a)
        key = x.tobytes()
        if key in cache:
            return cache[key]
        # One-sided steps that stay inside [0, max]: backward at the upper bound.
        h = np.where(x + fd_step_a <= max_current_a, fd_step_a, -fd_step_a)
        cand = np.vstack([x, x + np.diag(h)])
        result = simulate_batch(excitation, segment_controls(cand, n), config, plant=plant)
        count[0] += cand.shape[0]
        aw = _aw_batch(result.head_accel_m_per_s2, fs)
        out = (float(aw[0]), (aw[1:] - aw[0]) / h)
        cache[key] = out
        return out

    x0 = np.full(n_seg, float(start_current_a))
    f0, _ = fun_grad(x0)
    res = scipy.optimize.minimize(fun_grad, x0, jac=True, method="L-BFGS-B",
                                  bounds=[(0.0, max_current_a)] * n_seg,
                                  options={"maxiter": int(max_iter)})
    x_best = np.clip(res.x, 0.0, max_current_a)
    f_best, _ = fun_grad(x_best)
    if f_best > f0:  # never report worse than the start point
        x_best, f_best = x0, f0
    return OfflineBound(segment_currents_a=x_best,
                        currents_a=segment_controls(x_best, n)[0],
                        head_aw_m_s2=f_best, start_head_aw_m_s2=f0,
                        start_current_a=float(start_current_a), n_evaluations=count[0],
                        success=bool(res.success), message=str(res.message))


class OfflineBoundController(TrajectoryController):
    """Replays the :func:`offline_bound` trajectory of an excitation (registry ``"bound"``)."""

    def __init__(self, excitation: FloorExcitation | str = "bell412-noise", *,
                 duration_s: float = 10.0, seed: int = 0,
                 config: SimulationConfig | None = None, n_segments: int = 50,
                 max_iter: int = 30, plant: DiscretePlant | None = None) -> None:
        if isinstance(excitation, str):
            from mreseat_plant.excitation.profiles import make_excitation

            excitation = make_excitation(excitation, duration_s, 1000.0, seed)
        self.bound = offline_bound(excitation, config, n_segments=n_segments, max_iter=max_iter,
                                   plant=plant)
        super().__init__(self.bound.currents_a, name="bound")
