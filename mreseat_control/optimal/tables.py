"""The step-matrix table of every 1 mA current level, its chord slopes and its derivative.

The plant at a current level ``l`` is one step matrix ``S[l]`` (14 x 16,
:meth:`~mreseat_plant.simulation.plant.DiscretePlant.level_table`):
``[z[k+1], a_head[k+1], a_seat[k+1]] = S[l] @ [z[k], u[k], u[k+1]]``. The solver of the
semi-active limit works in **continuous** current: between the two neighbouring levels
``l = floor(I / dI)`` and ``l + 1`` the step matrix is interpolated linearly,

    S(I) = S[l] + alpha (S[l+1] - S[l]),   alpha = I / dI - l,

which is exact at every level (so a trajectory on the 1 mA grid is the engine's own plant)
and differentiable inside each 1 mA cell with ``dS/dI = (S[l+1] - S[l]) / dI`` (the *chord
slope*, the exact derivative of the surrogate, which the adjoint uses).

:func:`analytic_derivative` gives the derivative of the true, smooth ``S(I)``: the level
matrices come from one block matrix exponential of ``A(k, c)``, ``B(k, c)`` (thesis Eqs
5-1..5-11, :meth:`DiscretePlant._discretise_many`), and ``k(I)``, ``c(I)`` from the MRE law
(``B = 0.2705 T/A * I``, ``G'(B, f)``, ``G''(B, f)``, Eqs 4-1/4-2, 4-20/4-21/4-23). The law
is differentiated in ``I`` by a centred difference (step 1e-4 A; the sigmoid of Eqs
4-1/4-2 is smooth, the truncation error ~1e-9 relative) because :class:`MreLaw` exposes
values only; the matrix exponential is differentiated exactly by its Fréchet derivative
(:func:`scipy.linalg.expm_frechet`). The chord slope of the table equals this derivative at
the cell midpoint to second order in ``dI`` (``tests/test_optimal_limit.py`` checks it), so
the surrogate's gradient is the plant's gradient to ~1e-6 relative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["LevelTable", "analytic_derivative", "level_table"]

LAW_STEP_A = 1e-4
"""Step of the centred difference of ``k(I)``, ``c(I)`` [A]."""


@dataclass(frozen=True, slots=True)
class LevelTable:
    """The level table split into the parts the forward and adjoint passes gather.

    ``phi[l]`` (12 x 12), ``gamma[l]`` (12 x 4, acting on ``[u[k], u[k+1]]``), ``head[l]``
    (16: the head-acceleration row of ``S[l]``) and their forward differences ``d_*[l] =
    *[l+1] - *[l]`` (the last level's difference is zero: the top level is a cell edge).
    """

    current_resolution_a: float
    max_current_a: float
    freq_hz: float
    step: NDArray[np.float64]
    """``S`` of every level, shape (n_levels, 14, 16)."""
    phi: NDArray[np.float64]
    gamma: NDArray[np.float64]
    head: NDArray[np.float64]
    d_step: NDArray[np.float64]
    phi_aug: NDArray[np.float64]
    """``[[phi, 0], [0, 1]]`` (13 x 13) per level: the augmented recursion's matrix."""
    d_phi_aug: NDArray[np.float64]
    """Its level differences (zero last row and column)."""
    d_phi: NDArray[np.float64]
    d_gamma: NDArray[np.float64]
    d_head: NDArray[np.float64]

    @property
    def n_levels(self) -> int:
        """Number of levels (``max / dI + 1``)."""
        return int(self.step.shape[0])

    def cell(self, current_a: NDArray[np.float64]) -> tuple[NDArray[np.intp],
                                                            NDArray[np.float64]]:
        """Cell index ``l`` and weight ``alpha`` in ``[0, 1]`` of each current [A].

        ``I = (l + alpha) dI``; the top level ``max_current_a`` is ``l = n - 2``,
        ``alpha = 1``. Currents outside ``[0, max_current_a]`` are clamped (the coil does).
        """
        scaled = np.clip(np.asarray(current_a, dtype=float), 0.0,
                         self.max_current_a) / self.current_resolution_a
        index = np.minimum(np.floor(scaled).astype(np.intp), self.n_levels - 2)
        return index, scaled - index


def _difference(table: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.zeros_like(table)
    out[:-1] = table[1:] - table[:-1]
    return out


def level_table(plant: DiscretePlant, freq_hz: float) -> LevelTable:
    """The :class:`LevelTable` of ``plant`` at MRE evaluation frequency ``freq_hz`` [Hz].

    Uses (and fills) the plant's own table cache, so the matrices are the very ones the
    simulation engines use.
    """
    step, _, _ = plant.level_table(freq_hz)
    if step.shape[0] < 2:
        msg = (f"the plant has {step.shape[0]} current level(s); the limit solver needs at "
               "least 2 (max_current_a >= current_resolution_a)")
        raise ParameterError(msg)
    n = plant.n_state
    phi = np.ascontiguousarray(step[:, :n, :n])
    gamma = np.ascontiguousarray(step[:, :n, n:])
    head = np.ascontiguousarray(step[:, n, :])
    phi_aug = np.zeros((step.shape[0], n + 1, n + 1))
    phi_aug[:, :n, :n] = phi
    phi_aug[:, n, n] = 1.0
    d_phi = _difference(phi)
    d_phi_aug = np.zeros_like(phi_aug)
    d_phi_aug[:, :n, :n] = d_phi
    return LevelTable(current_resolution_a=plant.current_resolution_a,
                      max_current_a=plant.max_current_a,
                      freq_hz=round(freq_hz / plant.freq_resolution_hz) * plant.freq_resolution_hz,
                      step=step, phi=phi, gamma=gamma, head=head, d_step=_difference(step),
                      phi_aug=phi_aug, d_phi_aug=d_phi_aug, d_phi=d_phi, d_gamma=_difference(gamma),
                      d_head=_difference(head))


def _law_slopes(plant: DiscretePlant, currents: NDArray[np.float64], freq_hz: float
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``dk/dI`` [N/(m A)], ``dc/dI`` [N s/(m A)] by a centred difference, or a one-sided
    second-order one within ``LAW_STEP_A`` of ``0`` or ``max_current_a``."""
    h, top = LAW_STEP_A, plant.max_current_a

    def law(i: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.stack([np.asarray(plant.mre.stiffness_n_per_m(i, freq_hz), dtype=float),
                         np.asarray(plant.mre.damping_n_s_per_m(i, freq_hz), dtype=float)])

    inside = (currents - h >= 0.0) & (currents + h <= top)
    sign = np.where(currents < 0.5 * top, 1.0, -1.0)  # one-sided away from the near bound
    centred = (law(np.clip(currents + h, 0.0, top)) - law(np.clip(currents - h, 0.0, top))) / (
        2.0 * h)
    one_sided = sign * (-3.0 * law(currents) + 4.0 * law(np.clip(currents + sign * h, 0.0, top))
                        - law(np.clip(currents + 2.0 * sign * h, 0.0, top))) / (2.0 * h)
    slopes = np.where(inside, centred, one_sided)
    return slopes[0], slopes[1]


def analytic_derivative(plant: DiscretePlant, currents_a: NDArray[np.float64],
                        freq_hz: float) -> NDArray[np.float64]:
    """``dS/dI`` of the smooth plant at each current [A], shape (m, 14, 16), per ampere.

    For the "foh"/"zoh" discretisations the derivative of the block exponential
    ``expm([[A h, B h, 0], [0, 0, I], [0, 0, 0]])`` along ``d/dI`` of the block is its
    Fréchet derivative; for "euler" the step is affine in ``A``, ``B``. ``dA/dI``, ``dB/dI``
    touch the connector row only (Eq. 5-19: ``-k/m``, ``-c/m`` on the connector's
    displacement and velocity, ``+k/m``, ``+c/m`` on the floor's).
    """
    currents = np.atleast_1d(np.asarray(currents_a, dtype=float))
    if np.any(currents < 0.0) or np.any(currents > plant.max_current_a):
        msg = (f"currents_a={currents_a!r} is out of range; expected values in "
               f"[0, {plant.max_current_a}] A")
        raise ParameterError(msg)
    dk, dc = _law_slopes(plant, currents, freq_hz)
    n, m, h = plant.n_state, 2, plant.dt_s
    j, mass = plant.connector_index, plant.connector_mass_kg
    nj = plant.n_dof + j
    out = np.empty((currents.size, n + 2, n + 4))
    for i, current in enumerate(currents):
        k, c = plant.mre_coefficients(float(current), freq_hz)
        a, b = plant.continuous(k, c)
        da = np.zeros((n, n))
        db = np.zeros((n, m))
        da[nj, j] = -dk[i] / mass
        da[nj, nj] = -dc[i] / mass
        db[nj, 0] = dk[i] / mass
        db[nj, 1] = dc[i] / mass
        d_phi: NDArray[np.float64]
        d_g0: NDArray[np.float64]
        d_g1: NDArray[np.float64]
        if plant.discretisation == "euler":
            d_phi, d_g0, d_g1 = h * da, h * db, np.zeros((n, m))
        else:
            block = np.zeros((n + 2 * m, n + 2 * m))
            block[:n, :n] = a * h
            block[:n, n:n + m] = b * h
            block[n:n + m, n + m:] = np.eye(m)
            d_block = np.zeros_like(block)
            d_block[:n, :n] = da * h
            d_block[:n, n:n + m] = db * h
            d_e = np.asarray(scipy.linalg.expm_frechet(block, d_block, compute_expm=False),
                             dtype=np.float64)
            d_phi = d_e[:n, :n]
            d_g1_raw = d_e[:n, n:n + m]
            d_g2 = d_e[:n, n + m:]
            if plant.discretisation == "zoh":
                d_g0, d_g1 = d_g1_raw, np.zeros((n, m))
            else:
                d_g0, d_g1 = d_g1_raw - d_g2, d_g2
        top = np.concatenate([d_phi, d_g0, d_g1], axis=1)
        out[i, :n] = top
        # The head/seat rows: measured_from_state @ top (+ a constant input part).
        out[i, n:] = plant.measured_from_state @ top
    return out
