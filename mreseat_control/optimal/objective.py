"""What the semi-active limit minimises, and its gradient with respect to the head signal.

``objective="aw"`` (default)
    The Wk-weighted rms head acceleration ``a_w`` (ISO 2631-1 6.4.2, thesis Eq. 3-1), the
    figure of ``mreseat simulate`` (``head_aw_m_s2``): the causal digital Wk filter of
    :func:`mreseat_iso2631.digital_sos` from zero state over every sample of the record,
    ``J = sqrt(mean(aw^2))``.
``objective="vdv"``
    The vibration dose value ``(sum aw^4 dt)^(1/4)`` [m/s^1.75] (thesis Eq. 3-4).
``objective="aw+energy"``
    ``a_w + energy_weight * mean(m^2)``: the rms plus a price on the coil's ohmic energy.
    ``mean(m^2) = (1/T) sum m[k]^2 dt`` is the coil's ``I^2 R`` energy per second and per
    ohm (``m[k]`` the step-mean current the MRE sees); ``energy_weight`` is in
    (m/s^2) per A^2.

The Wk filter is linear and causal from a known state, so ``aw = W a_head + const`` with
``W`` lower-triangular Toeplitz; its transpose is the same filter run over the
time-reversed signal from zero state (the gradient ``dJ/da_head = W^T dJ/daw``).

Over a window of a longer record the committed past enters as constants: the filter state
at the window start and the sum of ``aw^2`` (``aw^4``) and the sample count so far, so the
value is the record's objective up to the window's end.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.signal
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError

__all__ = ["OBJECTIVES", "Objective", "PastSums"]

OBJECTIVES = ("aw", "vdv", "aw+energy")
"""Names of :class:`Objective`."""


@dataclass(frozen=True, slots=True)
class PastSums:
    """The committed part of the record before a window (see the module docstring)."""

    filter_state: NDArray[np.float64]
    """``sosfilt`` state after the last committed sample, shape (n_sections, 2)."""
    sum_sq: float
    """``sum aw^2`` of the committed samples [m^2/s^4]."""
    sum_4: float
    """``sum aw^4`` of the committed samples."""
    sum_current_sq: float
    """``sum m^2`` of the committed steps [A^2]."""
    samples: int
    steps: int


@dataclass(frozen=True, slots=True)
class Objective:
    """One objective of :data:`OBJECTIVES` at a sample rate."""

    name: str
    fs_hz: float
    energy_weight: float = 0.0
    sos: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    """The Wk second-order sections at ``fs_hz`` (:func:`mreseat_iso2631.digital_sos`)."""

    def __post_init__(self) -> None:
        if self.name not in OBJECTIVES:
            msg = f"objective={self.name!r} is unknown; expected one of {OBJECTIVES}"
            raise ParameterError(msg)
        if not (np.isfinite(self.energy_weight) and self.energy_weight >= 0.0):
            msg = (f"energy_weight={self.energy_weight!r} is out of range; expected a finite "
                   "value >= 0 (m/s^2) per A^2")
            raise ParameterError(msg)
        from mreseat_iso2631 import digital_sos

        object.__setattr__(self, "sos", digital_sos("Wk", self.fs_hz))

    def start(self, first_head_m_s2: float) -> PastSums:
        """The sums after a record's first sample (its head acceleration [m/s^2])."""
        sos = self.sos
        zi = np.zeros((sos.shape[0], 2))
        aw, zf = scipy.signal.sosfilt(sos, np.array([first_head_m_s2]), zi=zi)
        return PastSums(filter_state=zf, sum_sq=float(aw[0] ** 2), sum_4=float(aw[0] ** 4),
                        sum_current_sq=0.0, samples=1, steps=0)

    def advance(self, past: PastSums, head_m_s2: NDArray[np.float64],
                mean_current_a: NDArray[np.float64]) -> PastSums:
        """``past`` with committed samples ``head_m_s2`` and steps ``mean_current_a`` added."""
        aw, zf = scipy.signal.sosfilt(self.sos, head_m_s2, zi=past.filter_state)
        return PastSums(filter_state=zf, sum_sq=past.sum_sq + float(np.sum(aw * aw)),
                        sum_4=past.sum_4 + float(np.sum(aw ** 4)),
                        sum_current_sq=past.sum_current_sq + float(np.sum(mean_current_a ** 2)),
                        samples=past.samples + head_m_s2.size,
                        steps=past.steps + mean_current_a.size)

    def total(self, past: PastSums) -> float:
        """The objective of the committed samples alone (the record's, once all are in)."""
        if self.name == "vdv":
            return float((past.sum_4 / self.fs_hz) ** 0.25)
        value = float(np.sqrt(past.sum_sq / past.samples))
        if self.name == "aw+energy" and past.steps > 0:
            value += self.energy_weight * past.sum_current_sq / past.steps
        return value

    def value_and_grad(self, past: PastSums, head_m_s2: NDArray[np.float64],
                       mean_current_a: NDArray[np.float64]
                       ) -> tuple[float, NDArray[np.float64], NDArray[np.float64] | None]:
        """``(J, dJ/da_head, dJ/dm or None)`` over the record up to the window's end."""
        sos = self.sos
        aw, _ = scipy.signal.sosfilt(sos, head_m_s2, zi=past.filter_state)
        count = past.samples + head_m_s2.size
        grad_mean: NDArray[np.float64] | None = None
        if self.name == "vdv":
            dt = 1.0 / self.fs_hz
            total = past.sum_4 + float(np.sum(aw ** 4))
            value = (total * dt) ** 0.25
            grad_aw = aw ** 3 * dt / value ** 3 if value > 0.0 else np.zeros_like(aw)
        else:
            mean_sq = (past.sum_sq + float(np.sum(aw * aw))) / count
            value = float(np.sqrt(mean_sq))
            grad_aw = aw / (count * value) if value > 0.0 else np.zeros_like(aw)
            if self.name == "aw+energy":
                steps = past.steps + mean_current_a.size
                value += self.energy_weight * (
                    past.sum_current_sq + float(np.sum(mean_current_a ** 2))) / steps
                grad_mean = 2.0 * self.energy_weight * mean_current_a / steps
        grad_head = np.asarray(scipy.signal.sosfilt(sos, grad_aw[::-1])[::-1], dtype=float)
        return float(value), grad_head, grad_mean
