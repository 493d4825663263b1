"""The reference evaluation of the Mamdani FNN, layer by layer (thesis Figure 5.4).

Two inputs, head acceleration ``a4`` [m/s^2] and seat-floor relative velocity ``v_r``
[m/s]; one output, the coil current [A]:

1. input layer, ``O^1 = x`` (Eqs 5-21, 5-22);
2. fuzzification, seven Gaussian memberships per input,
   ``O^2 = exp(-(x - c)^2 / (2 sigma^2))`` (Eqs 5-23, 5-24);
3. implication, ``O^3_{n,m} = min(mu_A_n, mu_B_m)`` for all 49 rules (Eq. 5-25);
4. inference, the rule strengths routed to their consequent by Table 5.2 and aggregated per
   consequent with ``max`` (Mamdani);
5. defuzzification, ``O^5 = sum(w_i O^4_i Centroid_i) / sum(O^4_i)`` (Eqs 5-26, 5-27).

Eq. 5-27 replaces the area of each output set by its strength ``O^4_i``: that is the
centre-of-sums COA of Eq. 5-26 for output Gaussians of equal width scaled (not clipped) by
their strength on an unbounded output axis, since each area is then ``O^4_i sigma sqrt(2 pi)``
and the common factor cancels (``tests/test_fnn.py`` integrates it numerically).

Deviation: far outside the universes every membership underflows and Eq. 5-27 is ``0 / 0``;
there the rule of the nearest sets fires alone (``O^4`` one-hot), the limit of Eq. 5-27 as
the inputs move out.

Everything is plain Python floats with :func:`math.exp`, in the order the fast kernel
(:mod:`mreseat_control.fnn.kernel`) rounds in, so the two agree to the last bit.

References
----------
.. [1] Thesis ch. 5, Eqs 5-21..5-27, Table 5.2, Figures 5.3-5.4.
.. [2] G. J. Klir, B. Yuan, Fuzzy Sets and Fuzzy Logic, Prentice Hall, 1995 (COA).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from mreseat_control.fnn.parameters import N_SETS, OUTPUT_CENTRES, MembershipSets
from mreseat_control.fnn.rules import RULE_TABLE, RULES_BY_CONSEQUENT

__all__ = ["UNDERFLOW_STRENGTH", "FnnLayers", "evaluate_layers", "lone_consequent",
           "nearest_centre"]

UNDERFLOW_STRENGTH = 1e-300
"""At or below this ``sum O^4`` the memberships count as underflowed (the limit rule fires)."""

_RULE_CONSEQUENT: tuple[tuple[int, ...], ...] = tuple(
    tuple(int(k) for k in row) for row in RULE_TABLE)


@dataclass(frozen=True, slots=True)
class FnnLayers:
    """The outputs of layers 1-5 for one input pair (thesis Figure 5.4)."""

    inputs: tuple[float, float]
    """``O^1 = (a4 [m/s^2], v_r [m/s])`` (Eqs 5-21, 5-22)."""
    memberships_a: tuple[float, ...]
    """``O^2`` of input 1, ``mu_A_1..7(a4)`` (Eq. 5-23)."""
    memberships_b: tuple[float, ...]
    """``O^2`` of input 2, ``mu_B_1..7(v_r)`` (Eq. 5-24)."""
    rule_strengths: tuple[tuple[float, ...], ...]
    """``O^3[n][m] = min(mu_A_n, mu_B_m)`` (Eq. 5-25)."""
    consequent_strengths: tuple[float, ...]
    """``O^4`` per consequent NB..PB: the largest ``O^3`` of its rules (Table 5.2)."""
    output_a: float
    """``O^5`` [A], unclamped (Eq. 5-27)."""


def nearest_centre(x: float, centres: Sequence[float]) -> int:
    """Index of the centre nearest to ``x`` (the lower one on a tie; ``+inf``: the last)."""
    if x == math.inf:
        return len(centres) - 1
    best = 0
    best_distance = abs(x - centres[0])
    for i in range(1, len(centres)):
        distance = abs(x - centres[i])
        if distance < best_distance:
            best, best_distance = i, distance
    return best


def lone_consequent(sets: MembershipSets, head_accel_m_per_s2: float,
                    relative_velocity_m_per_s: float) -> int:
    """The consequent whose rule fires alone when every membership has underflowed: that of
    the sets nearest to ``a4`` [m/s^2] and ``v_r`` [m/s] (module docstring, Deviation)."""
    n = nearest_centre(head_accel_m_per_s2, sets.centres_a)
    m = nearest_centre(relative_velocity_m_per_s, sets.centres_b)
    return _RULE_CONSEQUENT[m][n]


def evaluate_layers(sets: MembershipSets, weights: Sequence[float],
                    head_accel_m_per_s2: float, relative_velocity_m_per_s: float) -> FnnLayers:
    """Every layer's output for the inputs ``a4`` [m/s^2], ``v_r`` [m/s] (module docstring).

    Parameters
    ----------
    sets
        The membership functions (centres, widths) of the input variables.
    weights
        Layer-5 weights ``omega^5_1..7`` [-].
    head_accel_m_per_s2, relative_velocity_m_per_s
        The inputs ``a4`` and ``v_r``.
    """
    x1 = float(head_accel_m_per_s2)
    x2 = float(relative_velocity_m_per_s)
    exp = math.exp
    mu_a = tuple(exp(-((x1 - c) * (x1 - c) * sets.k_a)) for c in sets.centres_a)
    mu_b = tuple(exp(-((x2 - c) * (x2 - c) * sets.k_b)) for c in sets.centres_b)
    o3 = tuple(tuple(min(a, b) for b in mu_b) for a in mu_a)
    o4 = tuple(max(o3[n][m] for n, m in rules) for rules in RULES_BY_CONSEQUENT)
    num = 0.0
    den = 0.0
    for k in range(N_SETS):
        num += weights[k] * o4[k] * OUTPUT_CENTRES[k]
        den += o4[k]
    if den <= UNDERFLOW_STRENGTH:
        # Memberships underflowed: the rule of the nearest sets alone fires.
        k_fired = lone_consequent(sets, x1, x2)
        o4 = tuple(1.0 if k == k_fired else 0.0 for k in range(N_SETS))
        o5 = weights[k_fired] * OUTPUT_CENTRES[k_fired]
    else:
        o5 = num / den
    return FnnLayers(inputs=(x1, x2), memberships_a=mu_a, memberships_b=mu_b,
                     rule_strengths=o3, consequent_strengths=o4, output_a=o5)
