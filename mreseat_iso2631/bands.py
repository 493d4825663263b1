"""One-third-octave bands: the band conventions the evaluation and the seat design use.

A band is numbered ``n``, its exact base-10 mid-band frequency being ``10^(n/10)`` Hz (band
``n = 30`` is the 1 kHz reference band of IEC 61260-1, ``x = n - 30`` there). Every band also
carries its *nominal* (preferred) centre frequency, the rounded number of IEC 61260-1
Annex E / ISO 266 (R10 series: 0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1 Hz
and so on), which is how the bands are labelled and where ISO 2631-1 Table 3 tabulates the
weighting factors. Where the band sits is fixed by its convention:

``"base10_exact"``
    IEC 61260-1 base-10 bands: centre ``f_m = 10^(n/10)`` Hz, edges ``f_m 10^(-1/20)`` and
    ``f_m 10^(+1/20)``; neighbouring bands share an edge. The band rms of sampled
    acceleration (:mod:`mreseat_iso2631.band_rms`, thesis Figs 3.3 and 3.5) uses these.
``"nominal_base2"``
    The thesis's objective (Eq. 3-25): centre ``f_c`` = the nominal frequency, edges
    ``f_u = f_c 2^(1/6)`` and ``f_l = f_c / 2^(1/6)`` (Eqs 3-27, 3-28). With rounded centres
    the bands neither tile nor touch exactly; the thesis's Table 3.5 follows from these
    (``docs/passive_design.md``).
``"exact_base2"``
    Eqs 3-27/3-28 around the exact centres ``10^(n/10)``: an alternative reading of Eq. 3-25
    that misses Table 3.5 (kept to show it does; the 2^(1/3) band ratio differs from
    10^(1/10) by 0.08 %, so neighbours overlap slightly).

References
----------
.. [1] IEC 61260-1:2014, Electroacoustics - Octave-band and fractional-octave-band filters,
   clause 5.2 (base-10 mid-band frequencies and edges) and Annex E (nominal frequencies).
.. [2] ISO 266:1997, Acoustics - Preferred frequencies.
.. [3] Thesis ``000_4100525da173c66a``, Eqs 3-25..3-28.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_positive

__all__ = [
    "BAND_CONVENTIONS",
    "PREFERRED_CENTRES_HZ",
    "BandConvention",
    "ThirdOctaveBands",
    "band_numbers",
    "third_octave_bands",
]

BandConvention = Literal["base10_exact", "nominal_base2", "exact_base2"]
"""Where a band's centre and edges sit (see the module docstring)."""
BAND_CONVENTIONS: tuple[BandConvention, ...] = get_args(BandConvention)

# Nominal one-third-octave centre frequencies of one decade (IEC 61260-1 Annex E, ISO 266 R10).
_DECADE = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)
PREFERRED_CENTRES_HZ: dict[int, float] = {
    10 * decade + i: round(value * 10.0**decade, 6)
    for decade in range(-2, 3) for i, value in enumerate(_DECADE)
}
"""Nominal centre frequency [Hz] of band ``n`` (exact centre ``10^(n/10)`` Hz), 0.01-800 Hz."""

_BASE10_LOWER, _BASE10_UPPER = 10.0**-0.05, 10.0**0.05
"""``10^(-1/20)``, ``10^(1/20)``: base-10 edge factors of IEC 61260-1."""
_BASE2_HALF_BAND = 2.0 ** (1.0 / 6.0)
"""``2^(1/6)``: half-band factor of thesis Eqs 3-27/3-28."""


def band_numbers(f_low_hz: float, f_high_hz: float) -> NDArray[np.int64]:
    """Band numbers ``n`` (exact centre ``10^(n/10)`` Hz) from ``f_low_hz`` to ``f_high_hz``.

    Each limit is snapped to the nearest band (``round(10 log10 f)``), so nominal and exact
    centres name the same band.

    Raises
    ------
    ParameterError
        A limit that is not positive, ``f_high_hz`` below ``f_low_hz``, or a band outside the
        tabulated nominal centres 0.01-800 Hz.
    """
    low = require_positive("f_low_hz", f_low_hz, "Hz")
    high = require_positive("f_high_hz", f_high_hz, "Hz")
    n_low, n_high = round(10.0 * math.log10(low)), round(10.0 * math.log10(high))
    if n_high < n_low or n_low not in PREFERRED_CENTRES_HZ or n_high not in PREFERRED_CENTRES_HZ:
        msg = (f"band range f_low_hz={f_low_hz!r} .. f_high_hz={f_high_hz!r} is out of range; "
               "expected 0.01 Hz <= f_low_hz <= f_high_hz <= 800 Hz")
        raise ParameterError(msg)
    return np.arange(n_low, n_high + 1, dtype=np.int64)


@dataclass(frozen=True, slots=True, eq=False)
class ThirdOctaveBands:
    """A contiguous run of one-third-octave bands in one convention.

    Attributes
    ----------
    convention : {"base10_exact", "nominal_base2", "exact_base2"}
        Where centres and edges sit (module docstring).
    band_number : ndarray of int
        ``n``: the exact mid-band frequency is ``10^(n/10)`` Hz.
    nominal_centre_hz : ndarray
        Nominal (preferred) centre frequencies [Hz], the bands' labels.
    centre_hz : ndarray
        The centre the edges are placed around [Hz] (``sqrt(lower_hz * upper_hz)``): exact
        for ``base10_exact`` and ``exact_base2``, nominal for ``nominal_base2``.
    lower_hz, upper_hz : ndarray
        Band edges [Hz].
    """

    convention: BandConvention
    band_number: NDArray[np.int64]
    nominal_centre_hz: NDArray[np.float64]
    centre_hz: NDArray[np.float64]
    lower_hz: NDArray[np.float64]
    upper_hz: NDArray[np.float64]

    @property
    def width_hz(self) -> NDArray[np.float64]:
        """Band widths ``upper_hz - lower_hz`` [Hz] (thesis Eq. 3-26)."""
        return self.upper_hz - self.lower_hz

    def __len__(self) -> int:
        return int(self.band_number.size)


def third_octave_bands(f_low_hz: float, f_high_hz: float, *,
                       convention: BandConvention) -> ThirdOctaveBands:
    """The bands with centres from ``f_low_hz`` to ``f_high_hz`` inclusive.

    Parameters
    ----------
    f_low_hz, f_high_hz : float
        First and last band [Hz]; each snaps to the nearest band (:func:`band_numbers`).
    convention : {"base10_exact", "nominal_base2", "exact_base2"}
        Band convention (module docstring); there is no default, so each caller names it.

    Returns
    -------
    ThirdOctaveBands
    """
    if convention not in BAND_CONVENTIONS:
        msg = f"convention={convention!r} is invalid; expected one of {list(BAND_CONVENTIONS)}"
        raise ParameterError(msg)
    numbers = band_numbers(f_low_hz, f_high_hz)
    nominal = np.array([PREFERRED_CENTRES_HZ[int(n)] for n in numbers], dtype=float)
    exact = 10.0 ** (numbers / 10.0)
    if convention == "base10_exact":
        centre = exact
        lower, upper = centre * _BASE10_LOWER, centre * _BASE10_UPPER
    else:
        centre = nominal if convention == "nominal_base2" else exact
        lower, upper = centre / _BASE2_HALF_BAND, centre * _BASE2_HALF_BAND
    return ThirdOctaveBands(convention, numbers, nominal, centre, lower, upper)
