"""Parameters and membership functions of the Mamdani FNN (thesis sections 5.4, 5.5.1).

Seven Gaussian sets per variable, NB, NM, NS, ZO, PS, PM, PB (Figure 5.3), with centres
equally spaced over ``[-alpha, alpha]`` (input 1, head acceleration ``a4`` [m/s^2]),
``[-beta, beta]`` (input 2, seat-floor velocity ``v_r`` [m/s]) and ``[-2, 2]`` A (output),
as section 5.4 states. The common width ``sigma`` is not given; we take the width at which
neighbouring functions cross at 0.5 (full width at half maximum = centre spacing,
``sigma = spacing / (2 sqrt(2 ln 2))``, see ``docs/controllers.md``).

References
----------
.. [1] Thesis ch. 5, section 5.4, section 5.5.1, Eqs 5-23, 5-24, Figure 5.3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_positive

__all__ = [
    "LABELS",
    "N_SETS",
    "OUTPUT_CENTRES",
    "OUTPUT_CENTRES_A",
    "OUTPUT_RANGE_A",
    "FnnParameters",
    "MembershipSets",
    "fwhm_sigma",
]

N_SETS = 7
"""Linguistic sets per variable: NB, NM, NS, ZO, PS, PM, PB (section 5.5.1)."""

LABELS: tuple[str, ...] = ("NB", "NM", "NS", "ZO", "PS", "PM", "PB")

OUTPUT_RANGE_A = 2.0
"""Half width of the output universe ``[-2, 2]`` A (section 5.4)."""

OUTPUT_CENTRES_A: NDArray[np.float64] = np.linspace(-OUTPUT_RANGE_A, OUTPUT_RANGE_A, N_SETS)
"""Centroids ``Centroid_1..7`` of the seven output sets [A] (Eq. 5-27)."""
OUTPUT_CENTRES_A.setflags(write=False)

OUTPUT_CENTRES: tuple[float, ...] = tuple(float(c) for c in OUTPUT_CENTRES_A)
""":data:`OUTPUT_CENTRES_A` as Python floats [A] (the scalar evaluators' arithmetic)."""


def fwhm_sigma(half_range: float) -> float:
    """Common Gaussian width for seven sets equally spaced over ``[-half_range, half_range]``.

    Neighbouring functions cross at membership 0.5: ``sigma = d / (2 sqrt(2 ln 2))`` with
    ``d = 2 half_range / 6`` the centre spacing.
    """
    spacing = 2.0 * half_range / (N_SETS - 1)
    return spacing / (2.0 * math.sqrt(2.0 * math.log(2.0)))


@dataclass(frozen=True, slots=True)
class FnnParameters:
    """Parameters of the Mamdani FNN.

    ``alpha`` and ``beta`` are the half ranges found by the PSO (section 5.5.2; the thesis
    reports alpha = 3.1810, beta = 0.1459). ``output_weights`` are the layer-5 weights
    ``omega^5_i`` (all 1 before back-propagation).
    """

    alpha_m_per_s2: float = 3.1810
    """Half range of input 1, head acceleration [m/s^2] (thesis section 5.5.2)."""
    beta_m_per_s: float = 0.1459
    """Half range of input 2, seat-floor relative velocity [m/s] (thesis section 5.5.2)."""
    output_weights: tuple[float, ...] = field(default=(1.0,) * N_SETS)
    """Layer-5 weights ``omega^5_1..7`` [-] (Eq. 5-27)."""

    def __post_init__(self) -> None:
        require_positive("alpha_m_per_s2", self.alpha_m_per_s2, "m/s^2")
        require_positive("beta_m_per_s", self.beta_m_per_s, "m/s")
        if len(self.output_weights) != N_SETS:
            msg = (
                f"output_weights has {len(self.output_weights)} entries; expected {N_SETS} "
                "(one per output set NB..PB)"
            )
            raise ParameterError(msg)
        if not all(math.isfinite(w) for w in self.output_weights):
            msg = f"output_weights={self.output_weights!r} contains a non-finite value"
            raise ParameterError(msg)


@dataclass(frozen=True, slots=True)
class MembershipSets:
    """The input membership functions of one :class:`FnnParameters`, as Python floats.

    ``mu_i(x) = exp(-(x - c_i)^2 k)`` with ``k = 1 / (2 sigma^2)`` (Eqs 5-23, 5-24); every
    scalar evaluator uses these numbers, so that they round alike.
    """

    centres_a: tuple[float, ...]
    """Centres of input 1's sets NB..PB [m/s^2]."""
    centres_b: tuple[float, ...]
    """Centres of input 2's sets NB..PB [m/s]."""
    k_a: float
    """``1 / (2 sigma_a^2)`` of input 1 [s^4/m^2]."""
    k_b: float
    """``1 / (2 sigma_b^2)`` of input 2 [s^2/m^2]."""
    inv_spacing_a: float
    """Inverse centre spacing of input 1 [s^2/m]."""
    inv_spacing_b: float
    """Inverse centre spacing of input 2 [s/m]."""

    @classmethod
    def from_parameters(cls, params: FnnParameters) -> MembershipSets:
        """The sets of ``params``: centres over ``[-alpha, alpha]`` and ``[-beta, beta]``."""
        alpha = params.alpha_m_per_s2
        beta = params.beta_m_per_s
        return cls(
            centres_a=tuple(float(c) for c in np.linspace(-alpha, alpha, N_SETS)),
            centres_b=tuple(float(c) for c in np.linspace(-beta, beta, N_SETS)),
            k_a=1.0 / (2.0 * fwhm_sigma(alpha) ** 2),
            k_b=1.0 / (2.0 * fwhm_sigma(beta) ** 2),
            inv_spacing_a=(N_SETS - 1) / (2.0 * alpha),
            inv_spacing_b=(N_SETS - 1) / (2.0 * beta),
        )
