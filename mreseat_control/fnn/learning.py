"""Online back-propagation of the FNN's layer-5 weights (thesis Eqs 5-28..5-31).

Only the layer-5 weights learn; the memberships stay at the PSO's ``alpha``, ``beta``
(section 5.5.1, Step 7 of Figure 5.5)::

    E = (d - O^5)^2 / 2                                   (Eq. 5-28)
    delta^5 = dE/dO^5 = -(d - O^5)                        (Eq. 5-29)
    dE/dw_i = delta^5 O^4_i Centroid_i / sum_j O^4_j      (Eq. 5-30)
    w_i <- w_i - eta dE/dw_i,  eta = 0.1                  (Eq. 5-31)

References
----------
.. [1] Thesis ch. 5, section 5.5.1, Eqs 5-28..5-31.
"""

from __future__ import annotations

from collections.abc import MutableSequence, Sequence

from mreseat_control.fnn.parameters import OUTPUT_CENTRES

__all__ = ["THESIS_LEARNING_RATE", "backpropagate", "strength_sum"]

THESIS_LEARNING_RATE = 0.1
"""``eta`` of Eq. 5-31 (thesis section 5.5.1)."""


def strength_sum(strengths: Sequence[float]) -> float:
    """``sum O^4`` of the seven strengths, added left to right from NB to PB.

    The order every evaluator sums in (``builtins.sum`` compensates rounding from Python
    3.12 on, which would differ in the last bit).
    """
    nb, nm, ns, zo, ps, pm, pb = strengths
    return nb + nm + ns + zo + ps + pm + pb


_NONZERO_CENTRES: tuple[tuple[int, float], ...] = tuple(
    (k, c) for k, c in enumerate(OUTPUT_CENTRES) if c != 0.0)
"""``(i, Centroid_i)`` of the output sets off zero (ZO's term of Eq. 5-30 is exactly zero)."""


def backpropagate(weights: MutableSequence[float], strengths: Sequence[float],
                  desired_current_a: float, o5_a: float,
                  learning_rate: float = THESIS_LEARNING_RATE) -> None:
    """One gradient step of ``weights`` toward ``desired_current_a`` [A], in place.

    Parameters
    ----------
    weights
        Layer-5 weights ``w_1..7`` [-], updated in place (Eq. 5-31).
    strengths
        ``O^4_1..7`` of the evaluation that gave ``o5_a``.
    desired_current_a
        Target ``d`` [A].
    o5_a
        The unclamped output ``O^5`` [A] of that evaluation (Eq. 5-28 is written on ``O^5``).
    learning_rate
        ``eta`` [-].
    """
    delta = -(desired_current_a - o5_a)
    scale = learning_rate * delta / strength_sum(strengths)
    for k, centroid in _NONZERO_CENTRES:
        weights[k] -= scale * strengths[k] * centroid
