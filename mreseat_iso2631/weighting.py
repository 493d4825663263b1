"""Analog frequency weightings of ISO 2631-1:1997, Annex A (Wk, Wd, Wc, We, Wf, Wj).

Each weighting is the product of four second-order stages (thesis Eqs 3-5..3-9,
ISO 2631-1:1997 Annex A, Table A.2), with ``s = j*omega`` and ``omega_i = 2*pi*f_i``:

* high-pass (band limiting)  ``H_h(s) = s^2 / (s^2 + omega_1/Q_1 s + omega_1^2)``;
* low-pass (band limiting)   ``H_l(s) = omega_2^2 / (s^2 + omega_2/Q_2 s + omega_2^2)``;
* acceleration-velocity transition
  ``H_t(s) = (omega_4^2/omega_3 s + omega_4^2) / (s^2 + omega_4/Q_4 s + omega_4^2)``;
* upward step ``H_s(s) = (s^2 + omega_5/Q_5 s + omega_5^2) / (s^2 + omega_6/Q_6 s + omega_6^2)``.

A stage whose frequencies are infinite is absent (factor 1): ``f3 = inf`` turns the
transition into a plain second-order low-pass (``Wf``), ``f3 = f4 = inf`` removes it
(``Wj``), ``f5 = f6 = inf`` removes the upward step (``Wd``, ``Wc``, ``We``). ``f1 = 0`` or
``f2 = inf`` would remove a band-limiting stage (not used by the standard weightings).
The standard has no ``Q3``: the transition numerator is first order.

Note the upward step as written (thesis Eq 3-8, same as Annex A) has gain
``(f5/f6)^2`` at low and 1 at high frequency, so ``Wk`` is ~0.5 below 2 Hz and ~1 at 4-10 Hz,
as in ISO 2631-1:1997 Table 3.

References
----------
.. [1] ISO 2631-1:1997, Mechanical vibration and shock -- Evaluation of human exposure to
   whole-body vibration -- Part 1: General requirements, Annex A (Table A.2).
.. [2] Thesis ``000_4100525da173c66a``, section 3.2.2.1, Eqs 3-5..3-9 and Table 3.2.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError

__all__ = [
    "WEIGHTINGS",
    "AnalogStage",
    "WeightingParameters",
    "analog_ba",
    "analog_stages",
    "analog_zpk",
    "available_weightings",
    "get_weighting",
    "register_magnitude_weighting",
    "weighting_magnitude",
    "weighting_response",
]

_INF = math.inf
_Q_BUTTERWORTH = 1.0 / math.sqrt(2.0)


@dataclass(frozen=True, slots=True)
class WeightingParameters:
    """Parameters of one ISO 2631-1 Annex A weighting (Table A.2).

    Attributes
    ----------
    name : str
        Weighting symbol, e.g. ``"Wk"``.
    f1_hz, q1 : float
        High-pass corner [Hz] and quality factor (``f1_hz = 0`` removes the stage).
    f2_hz, q2 : float
        Low-pass corner [Hz] and quality factor (``f2_hz = inf`` removes the stage).
    f3_hz, f4_hz, q4 : float
        Acceleration-velocity transition: numerator zero ``f3`` [Hz], pole pair ``f4`` [Hz]
        and its Q (``f3 = inf``: pure low-pass; ``f3 = f4 = inf``: stage absent).
    f5_hz, q5, f6_hz, q6 : float
        Upward step: zero pair ``f5`` [Hz] with ``Q5``, pole pair ``f6`` [Hz] with ``Q6``
        (``f5 = f6 = inf``: stage absent).
    description : str
        What the weighting is for (ISO 2631-1:1997 Tables 1 and 2).
    """

    name: str
    f1_hz: float
    q1: float
    f2_hz: float
    q2: float
    f3_hz: float
    f4_hz: float
    q4: float
    f5_hz: float
    q5: float
    f6_hz: float
    q6: float
    description: str = ""

    def __post_init__(self) -> None:
        for fld in fields(self):
            if fld.name in ("name", "description"):
                continue
            value = getattr(self, fld.name)
            if math.isnan(value) or value < 0.0:
                msg = (f"{self.name}: {fld.name}={value!r} is out of range; expected a value "
                       f">= 0 (inf where the stage is absent)")
                raise ParameterError(msg)
        for q_name in ("q1", "q2", "q4", "q5", "q6"):
            value = getattr(self, q_name)
            if not (math.isfinite(value) and value > 0.0):
                msg = f"{self.name}: {q_name}={value!r} is out of range; expected 0 < Q < inf"
                raise ParameterError(msg)
        if math.isinf(self.f4_hz) and not math.isinf(self.f3_hz):
            msg = (f"{self.name}: f3_hz={self.f3_hz!r} with f4_hz=inf is not a valid transition "
                   "stage; expected f3_hz=inf too (stage absent)")
            raise ParameterError(msg)
        if math.isinf(self.f5_hz) != math.isinf(self.f6_hz):
            msg = (f"{self.name}: f5_hz={self.f5_hz!r}, f6_hz={self.f6_hz!r}; the upward step "
                   "needs both finite or both inf (stage absent)")
            raise ParameterError(msg)
        if self.f1_hz == 0.0 and math.isinf(self.f2_hz) and math.isinf(self.f4_hz) \
                and math.isinf(self.f5_hz):
            msg = f"{self.name}: every stage is absent; expected at least one finite stage"
            raise ParameterError(msg)


def _p(name: str, f1: float, f2: float, f3: float, f4: float, q4: float, f5: float, q5: float,
       f6: float, q6: float, description: str) -> WeightingParameters:
    return WeightingParameters(name=name, f1_hz=f1, q1=_Q_BUTTERWORTH, f2_hz=f2,
                               q2=_Q_BUTTERWORTH, f3_hz=f3, f4_hz=f4, q4=q4, f5_hz=f5, q5=q5,
                               f6_hz=f6, q6=q6, description=description)


# ISO 2631-1:1997 Table A.2. Q1 = Q2 = 1/sqrt(2) (the standard prints 0.71, the rounded
# Butterworth value; ISO 8041 states 1/sqrt(2)).
_TABLE_A2: dict[str, WeightingParameters] = {
    "Wk": _p("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91,
             "z-axis seat surface, feet, standing, recumbent (except head)"),
    "Wd": _p("Wd", 0.4, 100.0, 2.0, 2.0, 0.63, _INF, 1.0, _INF, 1.0,
             "x- and y-axis seat surface, standing, recumbent (horizontal); y/z backrest"),
    "Wc": _p("Wc", 0.4, 100.0, 8.0, 8.0, 0.63, _INF, 1.0, _INF, 1.0, "x-axis seat backrest"),
    "We": _p("We", 0.4, 100.0, 1.0, 1.0, 0.63, _INF, 1.0, _INF, 1.0,
             "rotational vibration (rx, ry, rz) of the seat surface"),
    "Wj": _p("Wj", 0.4, 100.0, _INF, _INF, 1.0, 3.75, 0.91, 5.32, 0.91,
             "vertical vibration under the head of a recumbent person"),
    "Wf": WeightingParameters(name="Wf", f1_hz=0.08, q1=_Q_BUTTERWORTH, f2_hz=0.63,
                              q2=_Q_BUTTERWORTH, f3_hz=_INF, f4_hz=0.25, q4=0.86, f5_hz=0.0625,
                              q5=0.80, f6_hz=0.1, q6=0.80, description="motion sickness, z-axis"),
    # Thesis Table 3.2 prints f6 = 3.3 Hz for Wk (ISO: 3.35 Hz); kept for comparison only.
    "Wk_thesis": _p("Wk_thesis", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.3, 0.91,
                    "Wk with the thesis Table 3.2 value f6 = 3.3 Hz (ISO: 3.35 Hz)"),
}

#: The weightings of ISO 2631-1:1997 Annex A (plus ``"Wk_thesis"``), keyed by symbol.
WEIGHTINGS: Mapping[str, WeightingParameters] = MappingProxyType(_TABLE_A2)

# Magnitude-only weightings registered by other modules (e.g. the 1985 curve of Wan &
# Schimmels in ``mreseat_iso2631.wan1985``), keyed by name.
_MAGNITUDE_WEIGHTINGS: dict[str, Callable[[NDArray[np.float64]], NDArray[np.float64]]] = {}
_OPTIONAL_MODULES: tuple[str, ...] = ("mreseat_iso2631.wan1985",)


def register_magnitude_weighting(
    name: str, magnitude: Callable[[NDArray[np.float64]], NDArray[np.float64]]
) -> None:
    """Register a magnitude-only weighting so :func:`weighting_magnitude` can dispatch to it.

    Parameters
    ----------
    name : str
        Name of the weighting; must not shadow an Annex A weighting.
    magnitude : callable
        ``magnitude(freq_hz) -> factor`` on a float array of frequencies [Hz].
    """
    if name in WEIGHTINGS:
        msg = f"weighting name {name!r} is an ISO 2631-1 Annex A weighting; choose another name"
        raise ParameterError(msg)
    _MAGNITUDE_WEIGHTINGS[name] = magnitude


def _load_optional() -> None:
    for module_name in _OPTIONAL_MODULES:
        try:
            importlib.import_module(module_name)
        except ModuleNotFoundError as err:
            if err.name != module_name:
                raise


def available_weightings() -> tuple[str, ...]:
    """Names accepted by :func:`weighting_magnitude` (Annex A first, then registered ones)."""
    _load_optional()
    return (*WEIGHTINGS, *sorted(_MAGNITUDE_WEIGHTINGS))


def get_weighting(name: str) -> WeightingParameters:
    """Return the Annex A parameters of ``name`` or raise ParameterError listing the choices."""
    try:
        return WEIGHTINGS[name]
    except KeyError:
        msg = f"weighting={name!r} is unknown; expected one of {', '.join(WEIGHTINGS)}"
        raise ParameterError(msg) from None


@dataclass(frozen=True, slots=True)
class AnalogStage:
    """One analog stage ``b(s)/a(s)``, coefficients in descending powers of s [rad/s units]."""

    name: str
    b: tuple[float, ...]
    a: tuple[float, ...]


def analog_stages(name: str) -> tuple[AnalogStage, ...]:
    """The present stages of weighting ``name`` as analog polynomials in s (rad/s).

    Parameters
    ----------
    name : str
        Annex A weighting symbol (``"Wk"``, ``"Wd"``, ``"Wc"``, ``"We"``, ``"Wf"``, ``"Wj"``,
        ``"Wk_thesis"``).

    Returns
    -------
    tuple of AnalogStage
        High-pass, low-pass, transition and upward step, each omitted when absent.

    Notes
    -----
    Thesis Eqs 3-5..3-8; ISO 2631-1:1997 Annex A, Eqs (A.1)-(A.4).
    """
    p = get_weighting(name)
    two_pi = 2.0 * math.pi
    stages: list[AnalogStage] = []
    if p.f1_hz > 0.0:
        w1 = two_pi * p.f1_hz
        stages.append(AnalogStage("high-pass", (1.0, 0.0, 0.0), (1.0, w1 / p.q1, w1 * w1)))
    if math.isfinite(p.f2_hz):
        w2 = two_pi * p.f2_hz
        stages.append(AnalogStage("low-pass", (w2 * w2,), (1.0, w2 / p.q2, w2 * w2)))
    if math.isfinite(p.f4_hz):
        w4 = two_pi * p.f4_hz
        b_t = (w4 * w4,) if math.isinf(p.f3_hz) else (w4 * w4 / (two_pi * p.f3_hz), w4 * w4)
        stages.append(AnalogStage("transition", b_t, (1.0, w4 / p.q4, w4 * w4)))
    if math.isfinite(p.f5_hz):
        w5 = two_pi * p.f5_hz
        w6 = two_pi * p.f6_hz
        stages.append(AnalogStage("upward-step", (1.0, w5 / p.q5, w5 * w5),
                                  (1.0, w6 / p.q6, w6 * w6)))
    return tuple(stages)


def _freq_array(freq_hz: ArrayLike) -> NDArray[np.float64]:
    freq = np.asarray(freq_hz, dtype=float)
    if not np.all(np.isfinite(freq)) or np.any(freq < 0.0):
        bad = float(freq[~(np.isfinite(freq) & (freq >= 0.0))].ravel()[0])
        msg = f"freq_hz contains {bad!r}; expected finite frequencies >= 0 Hz"
        raise ParameterError(msg)
    return freq


def weighting_response(name: str, freq_hz: ArrayLike) -> NDArray[np.complex128]:
    """Exact analog frequency response ``H(j 2 pi f)`` of an Annex A weighting.

    Parameters
    ----------
    name : str
        Weighting symbol, see :data:`WEIGHTINGS`.
    freq_hz : array_like
        Frequencies [Hz], >= 0.

    Returns
    -------
    ndarray of complex
        Complex gain [-], same shape as ``freq_hz``.

    Notes
    -----
    Product of the stages of thesis Eq 3-9 evaluated stage by stage (no polynomial
    expansion, so no loss of precision at low frequency).
    """
    freq = _freq_array(freq_hz)
    s = 1j * 2.0 * np.pi * freq
    response = np.ones_like(s)
    for stage in analog_stages(name):
        response = response * np.polyval(stage.b, s) / np.polyval(stage.a, s)
    return response


def weighting_magnitude(name: str, freq_hz: ArrayLike) -> NDArray[np.float64]:
    """Weighting factor ``|H(j 2 pi f)|`` [-] of ``name`` at ``freq_hz`` [Hz].

    Dispatches to magnitude-only weightings registered with
    :func:`register_magnitude_weighting` (e.g. the 1985 curve in ``wan1985``) when ``name``
    is not an Annex A weighting.
    """
    if name in WEIGHTINGS:
        return np.abs(weighting_response(name, freq_hz))
    if name not in _MAGNITUDE_WEIGHTINGS:
        _load_optional()
    if name in _MAGNITUDE_WEIGHTINGS:
        return np.asarray(_MAGNITUDE_WEIGHTINGS[name](_freq_array(freq_hz)), dtype=float)
    msg = (f"weighting={name!r} is unknown; expected one of "
           f"{', '.join((*WEIGHTINGS, *sorted(_MAGNITUDE_WEIGHTINGS)))}")
    raise ParameterError(msg)


def analog_ba(name: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Analog transfer function ``(b, a)`` of ``name`` in s [rad/s] (scipy.signal convention).

    The polynomials are the products of the stage polynomials of :func:`analog_stages`;
    prefer the stages (or :func:`weighting_response`) for numerical work.
    """
    b = np.array([1.0])
    a = np.array([1.0])
    for stage in analog_stages(name):
        b = np.polymul(b, stage.b)
        a = np.polymul(a, stage.a)
    return b, a


def analog_zpk(name: str) -> tuple[NDArray[np.complex128], NDArray[np.complex128], float]:
    """Analog zeros, poles [rad/s] and gain of ``name`` (scipy.signal ``zpk`` convention)."""
    zeros: list[complex] = []
    poles: list[complex] = []
    gain = 1.0
    for stage in analog_stages(name):
        b = np.trim_zeros(np.asarray(stage.b, dtype=float), "f")
        zeros.extend(np.roots(b).astype(complex))
        poles.extend(np.roots(stage.a).astype(complex))
        gain *= float(b[0]) / float(stage.a[0])
    return np.asarray(zeros, dtype=complex), np.asarray(poles, dtype=complex), gain
