"""The passive seat's objective: 1/3-octave weighted seat acceleration, thesis Eq. 3-25 (ch. 3).

The 5-DOF human + seat model (thesis Eqs 3-10..3-22,
:func:`~mreseat_plant.models.seat.passive_seat_model`) is driven at the cab floor by
white-noise acceleration of constant one-sided PSD ``S`` = 0.2 (m/s^2)^2/Hz. The objective
is the frequency-weighted rms acceleration of the seat mass, i.e. of the input to the
occupant (thesis Eq. 3-25)::

    F = sqrt( sum_i |H_s(f_c,i)|^2 * BW_i * S * w(f_c,i)^2 )            [m/s^2]
    BW_i = f_u,i - f_l,i,  f_u,i = f_c,i 2^(1/6),  f_l,i = f_c,i / 2^(1/6)   (Eqs 3-26..3-28)

The design problem built on it (:mod:`mreseat_design.passive_optimiser`) is ``min F`` over
seat damping ``c_s`` and stiffness ``k_s``.

Readings (each justified and tested; see ``docs/passive_design.md``)
--------------------------------------------------------------------
* ``H_s`` is the floor-to-seat-mass acceleration transmissibility ``x_s/x_0`` of the
  coupled 5-DOF model ("acceleration out from seat mass", "transmissibility from cab-floor
  to seat"); the seat mass is where ISO 2631-1 measures (the seat surface under the occupant).
* Band centres are the nominal ISO 1/3-octave frequencies (0.1, 0.125, 0.16, ... 80, 100 Hz),
  the frequencies at which ISO 2631-1 tabulates its weighting factors (thesis Figure 3.7),
  with the base-2 edges of Eqs 3-27/3-28: band convention ``"nominal_base2"`` of
  :mod:`mreseat_iso2631.bands`. Band widths are in Hz (Eq. 3-26 uses ``f_u - f_l`` in Hz).
* The weighting is an input: a name known to
  :func:`~mreseat_iso2631.weighting.weighting_magnitude` (``"Wk"``, ``"Wan1985"``), a
  callable ``w(freq_hz)``, or the factors at the band centres.

References
----------
.. [1] Thesis ``000_4100525da173c66a``, section 3.3, Eqs 3-10..3-28.
.. [2] ISO 2631-1:1997, Table 3 (Wk at the 1/3-octave centre frequencies) and Annex A.
.. [3] IEC 61260-1:2014, nominal mid-band frequencies of 1/3-octave filters.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_positive
from mreseat_iso2631.bands import BandConvention, ThirdOctaveBands, third_octave_bands
from mreseat_iso2631.weighting import weighting_magnitude
from mreseat_plant.models.human import HEAD, HumanParameters
from mreseat_plant.models.seat import SEAT, passive_seat_model

__all__ = [
    "INPUT_PSD_M2_S4_PER_HZ",
    "SeatObjective",
    "WeightingLike",
    "seat_objective",
]

INPUT_PSD_M2_S4_PER_HZ = 0.2
"""``S`` of Eq. 3-24/3-25: constant one-sided PSD of the floor acceleration [(m/s^2)^2/Hz]."""

WeightingLike = str | Callable[[NDArray[np.float64]], ArrayLike] | ArrayLike
"""A weighting name, a callable ``w(freq_hz)``, or the factors at the band centres."""


def _weighting_factors(weighting: WeightingLike, bands: ThirdOctaveBands) -> NDArray[np.float64]:
    if isinstance(weighting, str):
        factors = weighting_magnitude(weighting, bands.centre_hz)
    elif callable(weighting):
        factors = np.asarray(weighting(bands.centre_hz), dtype=float)
    else:
        factors = np.asarray(weighting, dtype=float)
    factors = require_finite_array("weighting factors", np.ravel(factors))
    if factors.size != len(bands):
        msg = (f"weighting has {factors.size} factors for {len(bands)} bands; expected one "
               "factor per band centre")
        raise ParameterError(msg)
    if (factors < 0).any():
        msg = f"weighting factors contain {factors.min()!r}; expected factors >= 0"
        raise ParameterError(msg)
    return factors


@dataclass(frozen=True, slots=True, eq=False)
class SeatObjective:
    """The objective ``F`` of thesis Eq. 3-25 for one weighting and band set.

    Parameters
    ----------
    bands : ThirdOctaveBands
        The 1/3-octave bands (Eqs 3-26..3-28); the transmissibility and the weighting are
        evaluated at ``bands.centre_hz``.
    weighting : str, callable or array_like
        Weighting name for :func:`~mreseat_iso2631.weighting.weighting_magnitude`,
        a callable ``w(freq_hz)``, or one factor per band centre [-].
    input_psd_m2_s4_per_hz : float
        One-sided PSD ``S`` of the floor acceleration [(m/s^2)^2/Hz]; 0.2 in the thesis.
    response_dof : str
        Mass whose acceleration is weighted: ``"seat"`` (the thesis's ``H_s``) or
        ``"head"`` (for comparison only).
    human : HumanParameters, optional
        Occupant; Table 2.1 when omitted.
    """

    bands: ThirdOctaveBands
    weighting: WeightingLike
    input_psd_m2_s4_per_hz: float = INPUT_PSD_M2_S4_PER_HZ
    response_dof: str = SEAT
    human: HumanParameters | None = None
    weighting_factors: NDArray[np.float64] = field(init=False)

    def __post_init__(self) -> None:
        require_positive("input_psd_m2_s4_per_hz", self.input_psd_m2_s4_per_hz, "(m/s^2)^2/Hz")
        if self.response_dof not in (SEAT, HEAD):
            msg = f"response_dof={self.response_dof!r}; expected {SEAT!r} or {HEAD!r}"
            raise ParameterError(msg)
        object.__setattr__(self, "weighting_factors",
                           _weighting_factors(self.weighting, self.bands))

    def transmissibility(self, seat_mass_kg: float, stiffness_n_per_m: float,
                         damping_n_s_per_m: float) -> NDArray[np.float64]:
        """``|H(f_c)|`` [-] of the response mass at the band centres (Eq. 3-22)."""
        model = passive_seat_model(seat_mass_kg, stiffness_n_per_m, damping_n_s_per_m,
                                   self.human)
        response = model.frequency_response(self.bands.centre_hz)
        return np.abs(response[:, model.index(self.response_dof)])

    def band_mean_squares(self, seat_mass_kg: float, stiffness_n_per_m: float,
                          damping_n_s_per_m: float) -> NDArray[np.float64]:
        """Weighted mean-square acceleration of each band [(m/s^2)^2] (terms of Eq. 3-25)."""
        gain = self.transmissibility(seat_mass_kg, stiffness_n_per_m, damping_n_s_per_m)
        return (gain**2 * self.bands.width_hz * self.input_psd_m2_s4_per_hz
                * self.weighting_factors**2)

    def value(self, seat_mass_kg: float, stiffness_n_per_m: float,
              damping_n_s_per_m: float) -> float:
        """The objective ``F`` [m/s^2] of Eq. 3-25."""
        return float(np.sqrt(np.sum(self.band_mean_squares(
            seat_mass_kg, stiffness_n_per_m, damping_n_s_per_m))))


def seat_objective(
    weighting: WeightingLike,
    *,
    low_hz: float = 0.1,
    high_hz: float = 100.0,
    band_convention: BandConvention = "nominal_base2",
    input_psd_m2_s4_per_hz: float = INPUT_PSD_M2_S4_PER_HZ,
    response_dof: str = SEAT,
    human: HumanParameters | None = None,
) -> SeatObjective:
    """Build the Eq. 3-25 objective on the 1/3-octave bands ``low_hz``..``high_hz``.

    ``band_convention`` is ``"nominal_base2"`` (Eqs 3-26..3-28 on the nominal centres, the
    reading that reproduces Table 3.5) unless another convention of
    :mod:`mreseat_iso2631.bands` is compared. See :class:`SeatObjective` for the other
    parameters.
    """
    return SeatObjective(
        third_octave_bands(low_hz, high_hz, convention=band_convention),
        weighting,
        input_psd_m2_s4_per_hz=input_psd_m2_s4_per_hz,
        response_dof=response_dof,
        human=human,
    )
