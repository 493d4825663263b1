"""The Wan & Schimmels 4-DOF seated human (thesis ch. 2, Table 2.1, Eqs 2-1..2-21).

Masses (thesis order, head first): head/neck ``m4``, upper torso ``m3``, viscera
``m2``, lower torso ``m1``. The seat surface is the moving base ``x0``.

References
----------
.. [1] Y. Wang, "Development of MRE-based Semi-Active Seat Suspension System for the
   Mitigation of Whole-Body Vibration", thesis, ch. 2.
.. [2] Y. Wan and J. M. Schimmels, "A simple model that captures the essential dynamics
   of a seated human exposed to whole body vibration", 1995.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np
import yaml
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ConfigError, ParameterError
from mreseat_core.validation import require_finite_array, require_positive
from mreseat_plant.models.lumped import BASE, Element, LumpedModel

__all__ = [
    "HEAD",
    "HUMAN_DOFS",
    "LOWER_TORSO",
    "HumanParameters",
    "apparent_mass",
    "driving_point_impedance",
    "human_model",
    "seat_to_head_transmissibility",
]

HEAD, UPPER_TORSO, VISCERA, LOWER_TORSO = "head", "upper_torso", "viscera", "lower_torso"
HUMAN_DOFS = (HEAD, UPPER_TORSO, VISCERA, LOWER_TORSO)


@dataclass(frozen=True, slots=True)
class HumanParameters:
    """Lumped parameters of the 4-DOF seated human; defaults are thesis Table 2.1.

    Masses in kg, stiffnesses in N/m, damping in N s/m. ``k2p``/``c2p`` are the
    ``k2'``/``c2'`` element joining the lower and upper torso directly.
    """

    m1_kg: float = 36.0
    m2_kg: float = 5.5
    m3_kg: float = 15.0
    m4_kg: float = 4.17
    k1_n_per_m: float = 49341.6
    k2_n_per_m: float = 20000.0
    k2p_n_per_m: float = 192000.0
    k3_n_per_m: float = 10000.0
    k4_n_per_m: float = 134400.0
    c1_n_s_per_m: float = 2475.0
    c2_n_s_per_m: float = 330.0
    c2p_n_s_per_m: float = 909.09
    c3_n_s_per_m: float = 200.0
    c4_n_s_per_m: float = 250.0

    def __post_init__(self) -> None:
        for item in fields(self):
            unit = item.name.split("_", 1)[1].replace("_per_", "/").replace("_", " ")
            require_positive(item.name, getattr(self, item.name), unit)

    @property
    def total_mass_kg(self) -> float:
        """Total human mass [kg] (60.67 kg for Table 2.1)."""
        return self.m1_kg + self.m2_kg + self.m3_kg + self.m4_kg

    def scaled_to_mass(self, total_mass_kg: float) -> HumanParameters:
        """The same occupant with every mass scaled so that the total is ``total_mass_kg``.

        Reading (docs/controllers.md, held-out occupants): "an occupant of M kg" is the seated
        mass the seat carries, the quantity the thesis calls the "total human mass" (60.67 kg
        for Table 2.1, section 2.2 and Eq. 4-31). The four masses are multiplied by
        ``M / total_mass_kg`` (their proportions kept); stiffness and damping stay those of
        Table 2.1, so a heavier occupant has lower body resonances, as measured apparent
        masses show.
        """
        target = require_positive("total_mass_kg", total_mass_kg, "kg")
        factor = target / self.total_mass_kg
        values = self.to_dict()
        for key in ("m1_kg", "m2_kg", "m3_kg", "m4_kg"):
            values[key] *= factor
        return HumanParameters(**values)

    @classmethod
    def from_yaml(cls, path: str | Path) -> HumanParameters:
        """Load parameters from a YAML mapping with the field names of this class.

        Missing fields keep their Table 2.1 default; unknown fields are an error.
        """
        try:
            document: object = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
        except (OSError, yaml.YAMLError) as err:
            msg = f"cannot read occupant model {str(path)!r}: {err}"
            raise ConfigError(msg) from err
        data = document.get("human", document) if isinstance(document, dict) else document
        if not isinstance(data, dict):
            msg = f"occupant model {str(path)!r} must be a YAML mapping of parameter: value"
            raise ConfigError(msg)
        known = {item.name for item in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            msg = (
                f"occupant model {str(path)!r} has unknown fields {unknown}; "
                f"expected a subset of {sorted(known)}"
            )
            raise ConfigError(msg)
        values: dict[str, float] = {}
        for key, value in data.items():
            # float() would take "12" and True, and raise a bare TypeError on null or [36]
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                msg = (f"occupant model {str(path)!r}: {key}={value!r} is not a number; "
                       "expected a positive number in the field's unit (e.g. m1_kg: 5.31)")
                raise ConfigError(msg)
            values[key] = float(value)
        try:
            return cls(**values)
        except ParameterError as err:
            msg = f"occupant model {str(path)!r}: {err}"
            raise ConfigError(msg) from err

    def to_dict(self) -> dict[str, float]:
        """Plain mapping of field name to value, for YAML and JSON."""
        return asdict(self)


def human_model(params: HumanParameters | None = None, *, support: str = BASE) -> LumpedModel:
    """The 4-DOF seated human as a :class:`LumpedModel` (thesis Eqs 2-1..2-4).

    Parameters
    ----------
    params : HumanParameters, optional
        Occupant parameters; Table 2.1 when omitted.
    support : str
        Node the lower torso rests on through ``k1``/``c1``: the moving base (the seat
        surface, ch. 2) or the name of a seat mass added later (ch. 3-4).
    """
    p = params or HumanParameters()
    return LumpedModel(
        dof_names=HUMAN_DOFS,
        mass_kg=(p.m4_kg, p.m3_kg, p.m2_kg, p.m1_kg),
        elements=(
            Element("k4", UPPER_TORSO, HEAD, p.k4_n_per_m, p.c4_n_s_per_m),
            Element("k3", VISCERA, UPPER_TORSO, p.k3_n_per_m, p.c3_n_s_per_m),
            Element("k2p", LOWER_TORSO, UPPER_TORSO, p.k2p_n_per_m, p.c2p_n_s_per_m),
            Element("k2", LOWER_TORSO, VISCERA, p.k2_n_per_m, p.c2_n_s_per_m),
            Element("k1", support, LOWER_TORSO, p.k1_n_per_m, p.c1_n_s_per_m),
        ),
    )


def seat_to_head_transmissibility(
    freq_hz: ArrayLike, params: HumanParameters | None = None
) -> NDArray[np.complex128]:
    """STH ``x4''/x0''`` (thesis Eq. 2-19), complex, on ``freq_hz`` [Hz]."""
    model = human_model(params)
    return model.frequency_response(freq_hz)[:, model.index(HEAD)]


def driving_point_impedance(
    freq_hz: ArrayLike, params: HumanParameters | None = None
) -> NDArray[np.complex128]:
    """DPM ``F / x0'`` [N s/m] at the seat surface (thesis Eq. 2-20), complex.

    Undefined at 0 Hz (it tends to 0 there); pass frequencies > 0.
    """
    freqs = require_finite_array("freq_hz", freq_hz)
    if (freqs <= 0).any():
        msg = f"freq_hz contains {freqs.min()!r}; DPM needs frequencies > 0 Hz"
        raise ParameterError(msg)
    force_per_x0 = human_model(params).base_force_transmissibility(freqs)
    return force_per_x0 / (1j * 2.0 * np.pi * freqs)


def apparent_mass(
    freq_hz: ArrayLike, params: HumanParameters | None = None
) -> NDArray[np.complex128]:
    """Apparent mass ``F / x0''`` [kg] (thesis Eq. 2-21), complex; tends to the total mass at 0 Hz.

    Pass frequencies > 0; the static limit is :attr:`HumanParameters.total_mass_kg`.
    """
    freqs = require_finite_array("freq_hz", freq_hz)
    if (freqs <= 0).any():
        msg = f"freq_hz contains {freqs.min()!r}; apparent mass needs frequencies > 0 Hz"
        raise ParameterError(msg)
    force_per_x0 = human_model(params).base_force_transmissibility(freqs)
    return force_per_x0 / (-((2.0 * np.pi * freqs) ** 2))
