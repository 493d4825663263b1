"""The MRE isolator as a current- and frequency-dependent spring-damper (thesis Eqs 4-20..4-23).

An :class:`MreIsolator` turns coil current into flux density (linear circuit, Eq. 4-23)
and flux density plus excitation frequency into the shear stiffness and damping of the
MRE pads (Eqs 4-20/4-21)::

    B      = (dB/dI) I                                  (Eq. 4-23, B = 0.2705 I)
    k_MRE  = (A / l) G'(B, f)                           (Eq. 4-20)
    c_MRE  = (A / l) G''(B, f) / omega                  (Eq. 4-21)
    k*_MRE = k_MRE + j omega c_MRE = (A / l) (G' + j G'')

``A`` is the total shear area of the pads and ``l`` the thickness of one pad (the
shear gap). The default isolator reproduces the thesis; its reading of the
inconsistent chapter-4 geometry is documented in ``docs/mre_isolator.md``.

The parameters are stored in a versioned YAML file (``mreseat_plant/data/
isolator_default.yaml``) written by ``mreseat design mre --save-isolator`` and read by
:func:`load_isolator`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ConfigError, ParameterError
from mreseat_core.validation import require_positive
from mreseat_plant.models.seat import MreSeatParameters
from mreseat_plant.mre.material import TABLE_4_1_STRAIN_15, MreMaterial

__all__ = [
    "ISOLATOR_SCHEMA",
    "ISOLATOR_SCHEMA_VERSION",
    "IsolatorFile",
    "MreIsolator",
    "default_isolator",
    "default_isolator_path",
    "load_isolator",
    "load_isolator_file",
    "save_isolator_file",
]

ISOLATOR_SCHEMA = "mreseat-isolator"
ISOLATOR_SCHEMA_VERSION = 1


def _as_array(name: str, values: ArrayLike, unit: str, *, positive: bool) -> NDArray[np.float64]:
    array = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(array)):
        msg = f"{name}={values!r} contains a non-finite value; expected finite numbers in {unit}"
        raise ParameterError(msg)
    if positive and np.any(array <= 0.0):
        msg = f"{name}={values!r} is out of range; expected values > 0 {unit}"
        raise ParameterError(msg)
    return array


@dataclass(frozen=True, slots=True)
class MreIsolator:
    """A shear-mode MRE isolator driven by a coil (thesis section 4.3, Eqs 4-20..4-23).

    Parameters
    ----------
    shear_area_m2 : float
        Total shear area ``A`` of the MRE pads [m^2] (all pads acting in parallel).
    thickness_m : float
        Shear gap ``l_MRE`` of one pad [m]; shear strain = deflection / thickness.
    b_per_current_t_per_a : float
        Flux density in the MRE per coil ampere [T/A] (Eq. 4-23: 0.2705 T/A).
    max_current_a : float
        Largest coil current [A] (thesis: 2 A).
    material : MreMaterial
        Moduli of Eqs 4-1/4-2 (default Table 4.1, 15 % strain).
    max_shear_strain : float
        Largest allowed shear strain [-] (thesis section 4.4.2: 30 %).
    """

    shear_area_m2: float = 3.75e-3
    thickness_m: float = 0.025
    b_per_current_t_per_a: float = 0.2705
    max_current_a: float = 2.0
    material: MreMaterial = field(default=TABLE_4_1_STRAIN_15)
    max_shear_strain: float = 0.30

    def __post_init__(self) -> None:
        require_positive("shear_area_m2", self.shear_area_m2, "m^2")
        require_positive("thickness_m", self.thickness_m, "m")
        require_positive("b_per_current_t_per_a", self.b_per_current_t_per_a, "T/A")
        require_positive("max_current_a", self.max_current_a, "A")
        require_positive("max_shear_strain", self.max_shear_strain, "(-)")
        if not isinstance(self.material, MreMaterial):
            msg = f"material={self.material!r} is not an MreMaterial"
            raise ParameterError(msg)

    # ---------------------------------------------------------------- geometry
    @property
    def area_over_thickness_m(self) -> float:
        """``A / l`` [m]: stiffness per unit storage modulus (0.15 m in thesis Eq. 5-20)."""
        return self.shear_area_m2 / self.thickness_m

    @property
    def max_deflection_m(self) -> float:
        """Largest shear deflection [m] = ``max_shear_strain * thickness_m`` (Eq. 4-35: 7.5 mm)."""
        return self.max_shear_strain * self.thickness_m

    def _current(self, current_a: ArrayLike) -> NDArray[np.float64]:
        current = _as_array("current_a", current_a, "A", positive=False)
        if np.any(current < 0.0) or np.any(current > self.max_current_a * (1.0 + 1e-12)):
            msg = (
                f"current_a={current_a!r} is out of range; expected 0 <= value <= "
                f"{self.max_current_a} A"
            )
            raise ParameterError(msg)
        return current

    # ----------------------------------------------------------------- physics
    def flux_density_t(self, current_a: ArrayLike) -> NDArray[np.float64] | float:
        """Flux density in the MRE [T] for coil current [A] (linear circuit, Eq. 4-23)."""
        value = self.b_per_current_t_per_a * self._current(current_a)
        return float(value) if value.ndim == 0 else value

    def stiffness_n_per_m(
        self, current_a: ArrayLike, freq_hz: ArrayLike
    ) -> NDArray[np.float64] | float:
        """``k_MRE = (A/l) G'(B, f)`` [N/m] (thesis Eq. 4-20); broadcasts current and freq."""
        b = self.flux_density_t(current_a)
        f = _as_array("freq_hz", freq_hz, "Hz", positive=True)
        value = self.area_over_thickness_m * np.asarray(self.material.storage_modulus_pa(b, f))
        return float(value) if value.ndim == 0 else value

    def damping_n_s_per_m(
        self, current_a: ArrayLike, freq_hz: ArrayLike
    ) -> NDArray[np.float64] | float:
        """``c_MRE = (A/l) G''(B, f) / omega`` [N s/m] (thesis Eq. 4-21), ``omega = 2 pi f``."""
        b = self.flux_density_t(current_a)
        f = _as_array("freq_hz", freq_hz, "Hz", positive=True)
        value = self.area_over_thickness_m * np.asarray(self.material.loss_modulus_pa(b, f)) / (
            2.0 * np.pi * f
        )
        return float(value) if value.ndim == 0 else value

    def dynamic_stiffness(
        self, current_a: ArrayLike, freq_hz: ArrayLike
    ) -> NDArray[np.complex128] | complex:
        """Complex dynamic stiffness ``(A/l)(G' + j G'')`` [N/m] = ``k + j omega c``."""
        b = self.flux_density_t(current_a)
        f = _as_array("freq_hz", freq_hz, "Hz", positive=True)
        value = self.area_over_thickness_m * (
            np.asarray(self.material.storage_modulus_pa(b, f))
            + 1j * np.asarray(self.material.loss_modulus_pa(b, f))
        )
        return complex(value) if value.ndim == 0 else value

    def shear_strain(self, deflection_m: ArrayLike) -> NDArray[np.float64] | float:
        """Shear strain [-] of the pads for a shear deflection [m] (Figure 4.13)."""
        value = np.abs(np.asarray(deflection_m, dtype=float)) / self.thickness_m
        return float(value) if value.ndim == 0 else value


# ------------------------------------------------------------------- YAML file
@dataclass(frozen=True, slots=True)
class IsolatorFile:
    """Everything a versioned isolator file holds.

    ``isolator`` is what the plant needs; ``seat`` holds the springs of Table 4.4 and
    the seat/connector masses; ``design`` keeps the magnetic-circuit design inputs
    (geometry in mm, turns, permeabilities) for the record.
    """

    isolator: MreIsolator
    seat: MreSeatParameters
    name: str = "isolator"
    design: dict[str, object] = field(default_factory=dict)
    schema_version: int = ISOLATOR_SCHEMA_VERSION


def default_isolator_path() -> Path:
    """Path of the packaged ``isolator_default.yaml``."""
    return Path(__file__).resolve().parent.parent / "data" / "isolator_default.yaml"


def _require_mapping(data: object, where: str, path: Path) -> dict[str, object]:
    if not isinstance(data, dict):
        msg = f"{path}: {where} must be a mapping, got {type(data).__name__}"
        raise ConfigError(msg)
    return data


def _number(section: Mapping[str, object], key: str, where: str, path: Path) -> float:
    if key not in section:
        msg = f"{path}: missing key {where}.{key}"
        raise ConfigError(msg)
    value = section[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        msg = f"{path}: {where}.{key}={value!r} is not a finite number"
        raise ConfigError(msg)
    return float(value)


def load_isolator_file(path: str | Path) -> IsolatorFile:
    """Read a versioned isolator YAML file (schema ``mreseat-isolator`` version 1).

    Raises
    ------
    ConfigError
        If the file cannot be read, is not YAML, has another schema or version, or a
        value is missing or not a number; parameter range errors are re-raised as
        ConfigError naming the file.
    """
    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except OSError as err:
        msg = f"cannot read isolator file {p}: {err.strerror}"
        raise ConfigError(msg) from err
    except yaml.YAMLError as err:
        msg = f"isolator file {p} is not valid YAML: {err}"
        raise ConfigError(msg) from err
    top = _require_mapping(data, "the document", p)
    if top.get("schema") != ISOLATOR_SCHEMA:
        msg = f"{p}: schema={top.get('schema')!r}; expected {ISOLATOR_SCHEMA!r}"
        raise ConfigError(msg)
    if top.get("schema_version") != ISOLATOR_SCHEMA_VERSION:
        msg = (
            f"{p}: schema_version={top.get('schema_version')!r} is not supported; expected "
            f"{ISOLATOR_SCHEMA_VERSION}"
        )
        raise ConfigError(msg)
    iso = _require_mapping(top.get("isolator"), "isolator", p)
    mat = _require_mapping(iso.get("material"), "isolator.material", p)
    springs = _require_mapping(top.get("springs"), "springs", p)
    try:
        material = MreMaterial(
            **{k: _number(mat, k, "isolator.material", p)
               for k in ("a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4", "strain")},
            label=str(mat.get("label", "")),
        )
        isolator = MreIsolator(
            shear_area_m2=_number(iso, "shear_area_m2", "isolator", p),
            thickness_m=_number(iso, "thickness_m", "isolator", p),
            b_per_current_t_per_a=_number(iso, "b_per_current_t_per_a", "isolator", p),
            max_current_a=_number(iso, "max_current_a", "isolator", p),
            material=material,
            max_shear_strain=_number(iso, "max_shear_strain", "isolator", p),
        )
        seat = MreSeatParameters(
            seat_mass_kg=_number(springs, "seat_mass_kg", "springs", p),
            connector_mass_kg=_number(springs, "connector_mass_kg", "springs", p),
            parallel_stiffness_n_per_m=_number(springs, "parallel_stiffness_n_per_m", "springs", p),
            series_stiffness_n_per_m=_number(springs, "series_stiffness_n_per_m", "springs", p),
        )
    except ParameterError as err:
        msg = f"{p}: {err}"
        raise ConfigError(msg) from err
    design = top.get("design") or {}
    return IsolatorFile(
        isolator=isolator, seat=seat, name=str(top.get("name", p.stem)),
        design=_require_mapping(design, "design", p),
    )


def save_isolator_file(path: str | Path, content: IsolatorFile) -> Path:
    """Write ``content`` as a versioned isolator YAML file; returns the path."""
    iso = content.isolator
    doc: dict[str, object] = {
        "schema": ISOLATOR_SCHEMA,
        "schema_version": ISOLATOR_SCHEMA_VERSION,
        "name": content.name,
        "isolator": {
            "shear_area_m2": iso.shear_area_m2,
            "thickness_m": iso.thickness_m,
            "b_per_current_t_per_a": iso.b_per_current_t_per_a,
            "max_current_a": iso.max_current_a,
            "max_shear_strain": iso.max_shear_strain,
            "material": iso.material.as_dict(),
        },
        "springs": {
            "parallel_stiffness_n_per_m": content.seat.parallel_stiffness_n_per_m,
            "series_stiffness_n_per_m": content.seat.series_stiffness_n_per_m,
            "seat_mass_kg": content.seat.seat_mass_kg,
            "connector_mass_kg": content.seat.connector_mass_kg,
        },
        "design": content.design,
    }
    p = Path(path)
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(
            "# mreseat isolator file: written by `mreseat design mre --save-isolator`.\n"
            "# Units are in the key names; see docs/mre_isolator.md.\n"
            + yaml.safe_dump(doc, sort_keys=False),
            encoding="utf-8",
        )
    except OSError as err:
        msg = f"cannot write isolator file {p}: {err.strerror}"
        raise ConfigError(msg) from err
    return p


def load_isolator(path: str | Path) -> MreIsolator:
    """The :class:`MreIsolator` of a versioned isolator YAML file."""
    return load_isolator_file(path).isolator


def default_isolator() -> MreIsolator:
    """The isolator of the packaged ``isolator_default.yaml`` (the thesis design)."""
    return load_isolator(default_isolator_path())
