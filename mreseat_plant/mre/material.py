"""Field- and frequency-dependent shear moduli of the MRE (thesis Eqs 4-1/4-2, Tables 4.1/4.2).

The phenomenological model of thesis section 4.2.4 is a power law in frequency times
a logistic (sigmoid) saturation in flux density::

    G'(B, f)  = 2 a1 f**a2 / (1 + exp(-a3 (B + a4)))        (Eq. 4-1)
    G''(B, f) = 2 b1 f**b2 / (1 + exp(-b3 (B + b4)))        (Eq. 4-2)

with ``B`` in tesla, ``f`` in Hz and the moduli in Pa. The parameters were identified
from rheometer tests (0.2-10 Hz, 0-1 T) at two shear-strain amplitudes (15 % and 30 %).

References
----------
.. [1] Y. Wang, "Development of MRE-based Semi-Active Seat Suspension System for the
   Mitigation of Whole-Body Vibration", thesis, section 4.2.4, Tables 4.1 and 4.2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError

__all__ = [
    "CHARACTERISED_FREQ_RANGE_HZ",
    "TABLE_4_1_STRAIN_15",
    "TABLE_4_2_STRAIN_30",
    "MreMaterial",
    "loss_modulus_pa",
    "material_for_strain",
    "storage_modulus_pa",
]

CHARACTERISED_FREQ_RANGE_HZ = (0.2, 10.0)
"""Frequency range of the rheometer tests [Hz] (thesis section 4.2.2); outside it the
power law of Eqs 4-1/4-2 is an extrapolation."""


def _modulus(
    scale_pa: float, freq_exp: float, slope_per_t: float, offset_t: float,
    b_t: ArrayLike, freq_hz: ArrayLike,
) -> NDArray[np.float64] | float:
    b = np.asarray(b_t, dtype=float)
    f = np.asarray(freq_hz, dtype=float)
    if not np.all(np.isfinite(b)):
        msg = f"b_t={b_t!r} contains a non-finite value; expected finite flux densities in T"
        raise ParameterError(msg)
    if not np.all(np.isfinite(f)) or np.any(f <= 0.0):
        msg = f"freq_hz={freq_hz!r} is out of range; expected finite frequencies > 0 Hz"
        raise ParameterError(msg)
    value = 2.0 * scale_pa * f**freq_exp / (1.0 + np.exp(-slope_per_t * (b + offset_t)))
    return float(value) if value.ndim == 0 else value


@dataclass(frozen=True, slots=True)
class MreMaterial:
    """Parameters of Eqs 4-1/4-2 for one strain amplitude.

    Parameters
    ----------
    a1, b1 : float
        Modulus scales [Pa], > 0.
    a2, b2 : float
        Frequency exponents [-] (``f`` in Hz).
    a3, b3 : float
        Sigmoid slopes [1/T].
    a4, b4 : float
        Sigmoid offsets [T] (the sigmoid is centred at ``B = -a4``).
    strain : float
        Shear-strain amplitude [-] at which the parameters were identified (0.15 = 15 %).
    label : str
        Where the parameters come from, e.g. ``"Table 4.1"``.
    """

    a1: float
    a2: float
    a3: float
    a4: float
    b1: float
    b2: float
    b3: float
    b4: float
    strain: float = 0.15
    label: str = ""

    def __post_init__(self) -> None:
        for name in ("a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4", "strain"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value):
                msg = f"{name}={value!r} is not a finite number"
                raise ParameterError(msg)
        for name in ("a1", "b1"):
            if getattr(self, name) <= 0.0:
                msg = f"{name}={getattr(self, name)!r} is out of range; expected a value > 0 Pa"
                raise ParameterError(msg)
        if not 0.0 < self.strain <= 1.0:
            msg = f"strain={self.strain!r} is out of range; expected 0 < strain <= 1 (-)"
            raise ParameterError(msg)

    def storage_modulus_pa(self, b_t: ArrayLike, freq_hz: ArrayLike) -> NDArray[np.float64] | float:
        """Shear storage modulus ``G'(B, f)`` [Pa] (thesis Eq. 4-1); broadcasts arrays."""
        return _modulus(self.a1, self.a2, self.a3, self.a4, b_t, freq_hz)

    def loss_modulus_pa(self, b_t: ArrayLike, freq_hz: ArrayLike) -> NDArray[np.float64] | float:
        """Shear loss modulus ``G''(B, f)`` [Pa] (thesis Eq. 4-2); broadcasts arrays."""
        return _modulus(self.b1, self.b2, self.b3, self.b4, b_t, freq_hz)

    def as_dict(self) -> dict[str, float | str]:
        """Plain mapping (for YAML)."""
        return {name: getattr(self, name) for name in self.__slots__}


TABLE_4_1_STRAIN_15 = MreMaterial(
    a1=1.523e5, a2=0.078, a3=2.562, a4=-0.608,
    b1=3.760e4, b2=0.077, b3=3.751, b4=-0.452,
    strain=0.15, label="Table 4.1",
)
"""Identified parameters at 15 % shear strain (thesis Table 4.1)."""

TABLE_4_2_STRAIN_30 = MreMaterial(
    a1=1.066e5, a2=0.099, a3=2.290, a4=-0.563,
    b1=3.692e4, b2=0.018, b3=3.615, b4=-0.458,
    strain=0.30, label="Table 4.2",
)
"""Identified parameters at 30 % shear strain (thesis Table 4.2)."""


def material_for_strain(strain: float) -> MreMaterial:
    """The tabulated material whose strain amplitude is nearest ``strain``.

    Parameters
    ----------
    strain : float
        Shear-strain amplitude [-], 0 < strain <= 1 (0.15 = 15 %). Strains up to 0.225
        (the midpoint) get Table 4.1 (15 %), larger ones Table 4.2 (30 %). The thesis
        gives no interpolation law between the two, so none is invented here.
    """
    s = float(strain)
    if not math.isfinite(s) or not 0.0 < s <= 1.0:
        msg = f"strain={strain!r} is out of range; expected 0 < strain <= 1 (-)"
        raise ParameterError(msg)
    return TABLE_4_1_STRAIN_15 if s <= 0.225 else TABLE_4_2_STRAIN_30


def storage_modulus_pa(
    b_t: ArrayLike, freq_hz: ArrayLike, material: MreMaterial = TABLE_4_1_STRAIN_15
) -> NDArray[np.float64] | float:
    """``G'(B, f)`` [Pa] of Eq. 4-1 for ``material`` (default Table 4.1, 15 % strain)."""
    return material.storage_modulus_pa(b_t, freq_hz)


def loss_modulus_pa(
    b_t: ArrayLike, freq_hz: ArrayLike, material: MreMaterial = TABLE_4_1_STRAIN_15
) -> NDArray[np.float64] | float:
    """``G''(B, f)`` [Pa] of Eq. 4-2 for ``material`` (default Table 4.1, 15 % strain)."""
    return material.loss_modulus_pa(b_t, freq_hz)
