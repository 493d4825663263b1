"""Trained PSO-FNN parameters and their versioned JSON file (thesis section 5.5).

:func:`save_parameters` writes, :func:`load_parameters` reads a document with the schema
name and version; the packaged default ``mreseat_control/data/psofnn_default.json`` is
produced by ``mreseat train psofnn``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from mreseat_control.fnn.learning import THESIS_LEARNING_RATE
from mreseat_control.fnn.parameters import N_SETS, FnnParameters
from mreseat_core.errors import ConfigError, ParameterError
from mreseat_core.json_file import read_json_file, write_json_file
from mreseat_core.validation import require_non_negative

__all__ = [
    "PSOFNN_SCHEMA",
    "PSOFNN_SCHEMA_VERSION",
    "THESIS_ALPHA_M_PER_S2",
    "THESIS_BETA_M_PER_S",
    "JsonValue",
    "PsoFnnParameters",
    "default_parameters_path",
    "load_parameters",
    "save_parameters",
]

PSOFNN_SCHEMA = "mreseat-psofnn"
PSOFNN_SCHEMA_VERSION = 1

THESIS_ALPHA_M_PER_S2 = 3.1810
"""PSO result of the thesis for alpha (section 5.5.2)."""
THESIS_BETA_M_PER_S = 0.1459
"""PSO result of the thesis for beta (section 5.5.2)."""

JsonValue = str | int | float | bool | None | list["JsonValue"] | dict[str, "JsonValue"]
"""A value of a JSON document."""


@dataclass(frozen=True, slots=True)
class PsoFnnParameters:
    """Trained PSO-FNN parameters, plus how they were obtained.

    ``training`` records the provenance (excitation, seed, swarm settings, fitness); it is
    informative only and does not change the controller.
    """

    fnn: FnnParameters = field(default_factory=FnnParameters)
    learning_rate: float = THESIS_LEARNING_RATE
    """``eta`` of Eq. 5-31 (thesis: 0.1)."""
    training: dict[str, JsonValue] = field(default_factory=dict)

    def __post_init__(self) -> None:
        require_non_negative("learning_rate", self.learning_rate)
        if not isinstance(self.fnn, FnnParameters):
            msg = f"fnn={self.fnn!r} is not an FnnParameters"
            raise ParameterError(msg)

    def to_dict(self) -> dict[str, JsonValue]:
        """JSON-ready mapping with the schema name and version."""
        return {
            "schema": PSOFNN_SCHEMA,
            "schema_version": PSOFNN_SCHEMA_VERSION,
            "alpha_m_per_s2": self.fnn.alpha_m_per_s2,
            "beta_m_per_s": self.fnn.beta_m_per_s,
            "output_weights": list(self.fnn.output_weights),
            "learning_rate": self.learning_rate,
            "training": self.training,
        }

    @classmethod
    def from_dict(cls, data: object, where: str = "<dict>") -> PsoFnnParameters:
        """Inverse of :meth:`to_dict`; raises ConfigError naming ``where`` on bad content."""
        if not isinstance(data, dict):
            msg = f"{where}: expected a JSON object, got {type(data).__name__}"
            raise ConfigError(msg)
        if data.get("schema") != PSOFNN_SCHEMA:
            msg = f"{where}: schema={data.get('schema')!r}; expected {PSOFNN_SCHEMA!r}"
            raise ConfigError(msg)
        version = data.get("schema_version")
        if version != PSOFNN_SCHEMA_VERSION:
            msg = (f"{where}: schema_version={version!r} is not supported; expected "
                   f"{PSOFNN_SCHEMA_VERSION}")
            raise ConfigError(msg)
        try:
            fnn = FnnParameters(
                alpha_m_per_s2=float(data["alpha_m_per_s2"]),
                beta_m_per_s=float(data["beta_m_per_s"]),
                output_weights=tuple(float(w) for w in data.get("output_weights",
                                                                [1.0] * N_SETS)),
            )
            return cls(fnn=fnn,
                       learning_rate=float(data.get("learning_rate", THESIS_LEARNING_RATE)),
                       training=dict(data.get("training", {})))
        except KeyError as err:
            msg = f"{where}: missing key {err.args[0]!r}"
            raise ConfigError(msg) from err
        except (TypeError, ValueError) as err:
            msg = f"{where}: {err}"
            raise ConfigError(msg) from err


def default_parameters_path() -> Path:
    """Path of the packaged trained parameters ``mreseat_control/data/psofnn_default.json``."""
    return Path(__file__).resolve().parent.parent / "data" / "psofnn_default.json"


def save_parameters(path: str | Path, params: PsoFnnParameters) -> Path:
    """Write ``params`` as a versioned JSON document; returns the path."""
    return write_json_file(path, json.dumps(params.to_dict(), indent=2), "PSO-FNN parameters")


def load_parameters(path: str | Path | None = None) -> PsoFnnParameters:
    """Read parameters written by :func:`save_parameters` (default: the packaged file).

    Falls back to the thesis's ``alpha = 3.1810``, ``beta = 0.1459`` only when no path is
    given and the packaged file does not exist yet.
    """
    if path is None:
        source = default_parameters_path()
        if not source.exists():
            return PsoFnnParameters(training={"source": "thesis section 5.5.2"})
    else:
        source = Path(path)
    data = read_json_file(source, "PSO-FNN parameters")
    return PsoFnnParameters.from_dict(data, where=str(source))
