"""Causal estimate of the seated occupant from the seat and head accelerations.

Why
---
The model-based laws (``clipped-optimal``, ``shock-guard``) run the Table 2.1 occupant
(60.67 kg seated) inside themselves. On the held-out ``bell412-noise 98 kg`` the guarded law
got 0.50 of the limit, and 0.56 when told the occupant (docs/controllers.md, "What the
held-out misses lack"). The occupant is not a secret of the floor: the seat's motion drives
the body, and the head accelerometer measures the body's answer.

The estimate
------------
For each candidate occupant (Table 2.1 scaled to a total seated mass ``M_j``,
:meth:`~mreseat_plant.models.human.HumanParameters.scaled_to_mass`, the way the evaluation
builds its 55 and 98 kg occupants) the 4-DOF body of thesis Eqs 2-1..2-4 on the seat (the
human's base is the seat mass, Eq. 3-10) runs as a filter from the measured seat
acceleration ``a_s``: in coordinates relative to the seat, ``q'' = -M^-1 (C q' + K q) - 1 a_s``
(every element force depends on relative motion), discretised exactly with a first-order
hold of ``a_s``; the head's absolute acceleration is ``a_s + q_h'' = -[M^-1 (K q + C q')]_h``.
``e_j = a_head - a_head_j`` is the head acceleration the candidate does not explain, and
``J_j`` its running power (exponential, ``window_s``). The true occupant leaves only sensor
noise; a candidate one grid step (10 %) off leaves a few percent of the head's power.

The model's occupant moves to the candidate of least ``J`` when, for the whole last
``hold_s``, the same candidate won, its ``J`` is at most ``ratio_max`` (0.5) of the present
candidate's (half the power the present model leaves unexplained, noise included), and the
present candidate leaves more than sensor noise: ``J`` above ``noise_m_s2^2``, the power of
the head accelerometer's noise the observer assumes (0.01 m/s^2 rms,
:data:`~mreseat_control.causal_model.DEFAULT_MEASUREMENT_NOISE`), so a quiet floor (the
bump's first 0.6 s, where every ``J`` is zero) or noise that buries the differences leaves
the model as it is. Not before ``2 window_s``
after the reset (the filters start at rest, as the observer does), at most once per
``settle_s``.

The grid: ``M_j = M_0 1.1^j``, ``j = -4..6`` (41.4 to 107.5 kg from Table 2.1's 60.67 kg):
10 % steps, from about a 5th-percentile woman's seated mass to a 95th-percentile man's in
flight gear; the steps and the range are not the evaluation's masses.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from mreseat_control.causal_model import DEFAULT_MEASUREMENT_NOISE, discretise_relative
from mreseat_control.held_switch import HeldSwitch
from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_positive
from mreseat_plant.models.human import HEAD, HumanParameters, human_model

__all__ = ["OCCUPANT_GRID_STEPS", "OccupantEstimator", "occupant_grid"]

OCCUPANT_GRID_STEPS = tuple(range(-4, 7))
"""Exponents ``j`` of the grid ``M_0 1.1^j`` of seated masses."""


def occupant_grid(base: HumanParameters | None = None,
                  steps: tuple[int, ...] = OCCUPANT_GRID_STEPS) -> tuple[HumanParameters, ...]:
    """The candidate occupants: ``base`` (Table 2.1) scaled to ``M_0 1.1^j`` (``j = 0`` is
    ``base`` itself)."""
    person = base or HumanParameters()
    return tuple(person if j == 0 else person.scaled_to_mass(person.total_mass_kg * 1.1**j)
                 for j in steps)


def _body_filter(person: HumanParameters, dt_s: float
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                            NDArray[np.float64]]:
    """``(phi, gamma0, gamma1, c)``: the body relative to the seat, driven by ``a_s`` (FOH);
    ``c @ z`` is the head's absolute acceleration."""
    model = human_model(person)
    mats = model.matrices()
    n = model.n_dof
    minv = np.linalg.inv(mats.mass)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ mats.stiffness
    a[n:, n:] = -minv @ mats.damping
    e = np.zeros(2 * n)
    e[n:] = -1.0
    phi, gamma0, gamma1 = discretise_relative(a, e, dt_s)
    head_row = a[n + model.index(HEAD)].copy()  # q_h'' + a_s = -[M^-1 (K q + C q')]_h
    return phi, gamma0, gamma1, head_row


class OccupantEstimator(HeldSwitch):
    """The seated occupant on a grid, from the head acceleration the body models leave
    unexplained (module docstring).

    Parameters
    ----------
    dt_s
        Sample interval [s].
    base
        The occupant of the grid's ``j = 0`` (default Table 2.1).
    window_s
        Time constant of the unexplained powers' running mean [s].
    ratio_max
        A candidate wins when its unexplained power is at most this share of the present
        one's [-].
    noise_m_s2
        Rms noise of the head accelerometer [m/s^2]: the present model must leave more than
        its power unexplained before it is changed.
    hold_s, settle_s, check_s
        How long the same candidate must win, the least time between two changes, the
        interval of the decision [s].
    """

    def __init__(self, dt_s: float, *, base: HumanParameters | None = None,
                 window_s: float = 0.25, ratio_max: float = 0.5,
                 noise_m_s2: float = DEFAULT_MEASUREMENT_NOISE[2], hold_s: float = 0.25,
                 settle_s: float = 0.5, check_s: float = 0.01) -> None:
        self.dt_s = require_positive("dt_s", dt_s, "s")
        if not 0.0 < ratio_max < 1.0:
            msg = f"ratio_max={ratio_max!r} is out of range; expected 0 < it < 1"
            raise ParameterError(msg)
        self.ratio_max = float(ratio_max)
        self._floor = require_positive("noise_m_s2", noise_m_s2, "m/s^2") ** 2
        self.occupants = occupant_grid(base)
        self.masses_kg: NDArray[np.float64] = np.array([p.total_mass_kg for p in self.occupants])
        self.nominal_index = OCCUPANT_GRID_STEPS.index(0)
        filters = [_body_filter(p, dt_s) for p in self.occupants]
        # every candidate's filter in one block-diagonal product per step (one matrix-vector
        # product is cheaper than a batched one at this size)
        self._phi = scipy.linalg.block_diag(*(f[0] for f in filters))
        self._gamma0 = np.concatenate([f[1] for f in filters])
        self._gamma1 = np.concatenate([f[2] for f in filters])
        self._head = scipy.linalg.block_diag(*(f[3][None, :] for f in filters))
        self._keep = math.exp(-dt_s / require_positive("window_s", window_s, "s"))
        HeldSwitch.__init__(self, self.nominal_index, dt_s, check_s=check_s, hold_s=hold_s,
                            settle_s=settle_s, warmup_s=2.0 * window_s)

    def reset(self) -> None:
        """Back to the base occupant; the body filters at rest."""
        HeldSwitch.reset(self)
        self._z = np.zeros(self._phi.shape[0])
        self._unexplained = np.zeros(len(self.occupants))
        self._previous_seat = math.nan

    @property
    def occupant(self) -> HumanParameters:
        """The model's occupant now."""
        return self.occupants[self.index]

    @property
    def unexplained(self) -> NDArray[np.float64]:
        """``J_j``: running power of the head acceleration each candidate leaves
        [(m/s^2)^2]."""
        return self._unexplained

    def update(self, seat_accel_m_s2: float, head_accel_m_s2: float) -> int | None:
        """Take one sample of both accelerations; the new grid index when the occupant is to
        change now, else None."""
        if not (math.isfinite(seat_accel_m_s2) and math.isfinite(head_accel_m_s2)):
            return None  # a broken sensor says nothing about the occupant
        previous = self._previous_seat
        if math.isnan(previous):
            previous = seat_accel_m_s2
        self._previous_seat = seat_accel_m_s2
        z = self._phi @ self._z
        z += self._gamma0 * previous
        z += self._gamma1 * seat_accel_m_s2
        self._z = z
        error = head_accel_m_s2 - self._head @ z
        self._unexplained += (1.0 - self._keep) * (error * error - self._unexplained)
        if not self._count_sample():
            return None
        return self._check()

    def _check(self) -> int | None:
        powers = self._unexplained
        best = int(np.argmin(powers))
        present = powers[self.index]
        wins = present > self._floor and powers[best] <= self.ratio_max * present
        return self._decide(best, bool(wins))
