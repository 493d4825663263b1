"""The rule base of the Mamdani FNN: thesis Table 5.2, grouped by consequent.

``RULE_TABLE[m, n]`` is the consequent (0 = NB .. 6 = PB) of the rule "``v_r`` is set ``m``
and ``a4`` is set ``n``". Layer 4 aggregates the rule strengths of each consequent with
``max`` (Mamdani), so the evaluators walk the rules grouped by consequent
(:data:`RULES_BY_CONSEQUENT`); the fast kernel walks only the rules that can hold a group's
maximum for the given nearest sets (:func:`candidate_rules`).

References
----------
.. [1] Thesis ch. 5, section 5.5.1, Table 5.2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mreseat_control.fnn.parameters import LABELS, N_SETS

__all__ = ["RULES_BY_CONSEQUENT", "RULE_TABLE", "RuleGroups", "candidate_rules",
           "consequent_grouping"]

_TABLE_5_2_TEXT = (
    # Thesis Table 5.2: rows are v_r (NB..PB), columns a4 (NB..PB), entries the consequent.
    "PB PB PM PM PM PS PS",
    "PB PM PM PS PS PS ZO",
    "PM PM PS PS ZO NS NM",
    "PM PS PS ZO NS NS NM",
    "PM PS ZO NS NS NM NM",
    "ZO NS NS NS NM NM NB",
    "NS NS NM NM NM NB NB",
)

RULE_TABLE: NDArray[np.int64] = np.array(
    [[LABELS.index(label) for label in row.split()] for row in _TABLE_5_2_TEXT], dtype=np.int64
)
"""``RULE_TABLE[m, n]``: consequent index (0 = NB .. 6 = PB) for ``v_r`` set ``m`` and ``a4``
set ``n`` (thesis Table 5.2)."""
RULE_TABLE.setflags(write=False)

RuleGroups = tuple[tuple[tuple[int, int], ...], ...]
"""Per consequent ``k`` (NB..PB), the rules ``(a4 set n, v_r set m)`` that conclude it."""

RULES_BY_CONSEQUENT: RuleGroups = tuple(
    tuple((n, m) for m in range(N_SETS) for n in range(N_SETS) if RULE_TABLE[m, n] == k)
    for k in range(N_SETS)
)
"""All 49 rules of Table 5.2, grouped by consequent NB..PB."""


def _dominates(i: int, j: int, star: int) -> bool:
    """Set ``j`` is at least as close to the input as set ``i``, on the same side of ``star``.

    With equal widths and sorted centres, and ``star`` the set nearest to the input, this
    implies ``mu_j >= mu_i``.
    """
    return (i - star) * (j - star) >= 0 and abs(j - star) <= abs(i - star)


def _undominated(n_star: int, m_star: int) -> RuleGroups:
    groups = []
    for rules in RULES_BY_CONSEQUENT:
        groups.append(tuple(
            p for p in rules if not any(
                q != p and _dominates(p[0], q[0], n_star) and _dominates(p[1], q[1], m_star)
                for q in rules)))
    return tuple(groups)


_CANDIDATES: tuple[RuleGroups, ...] = tuple(
    _undominated(n_star, m_star) for n_star in range(N_SETS) for m_star in range(N_SETS))


def candidate_rules(n_star: int, m_star: int) -> RuleGroups:
    """The rules of each consequent that can hold its maximum strength, when ``n_star`` and
    ``m_star`` are the sets nearest to the inputs ``a4`` and ``v_r``.

    Notes
    -----
    The memberships of each input are unimodal around its nearest set: a set at least as
    close on the same side has at least the membership. A rule whose two sets are both
    dominated in this sense by another rule of the same consequent can never hold that
    consequent's maximum, so it is left out (7 to 24 rules remain of 49, 16 on average).
    The reasoning needs ``n_star``, ``m_star`` to be the nearest sets; for an input within
    rounding of the midpoint between two centres either neighbour may be taken, and a left
    out rule may then exceed the kept ones in the last bits.
    """
    return _CANDIDATES[N_SETS * n_star + m_star]


def consequent_grouping() -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Flat rule indices ``m * 7 + n`` sorted by consequent, and each group's start.

    The order and offsets of :func:`numpy.maximum.reduceat` over a ``(..., 49)`` array of
    rule strengths laid out as ``RULE_TABLE.ravel()``.
    """
    flat = RULE_TABLE.ravel()
    order = np.argsort(flat, kind="stable")
    counts = np.bincount(flat, minlength=N_SETS)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.intp)
    return order.astype(np.intp), starts
