"""A trained imitation policy and its versioned JSON file.

The document holds the schema name and version, the feature set and the names of its
features (checked against :class:`~mreseat_control.imitation.features.ImitationFeatures`
when the controller is built), the output mode, the network's weights and the training
provenance (records, seeds, fit options, fit error on the training and held-out records).
The packaged default is ``mreseat_control/data/imitation_default.json``, written by
``mreseat train imitation`` (:func:`~mreseat_control.imitation.training.train_imitation`).

Output modes: ``"continuous"`` commands ``p I_max`` (the network's estimate of the limit's
current); ``"on-off"`` commands ``I_max`` where ``p > 0.5``, else 0 A (the limit is nearly
bang-bang; this is its on/off decision).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mreseat_control.imitation.features import FEATURE_SET
from mreseat_control.imitation.network import PolicyNetwork
from mreseat_control.limits import COIL_MAX_CURRENT_A
from mreseat_core.errors import ConfigError, ParameterError
from mreseat_core.json_file import read_json_file, write_json_file

__all__ = ["IMITATION_SCHEMA", "IMITATION_SCHEMA_VERSION", "OUTPUT_MODES", "ImitationPolicy",
           "default_policy_path", "load_policy", "save_policy"]

IMITATION_SCHEMA = "mreseat-imitation"
IMITATION_SCHEMA_VERSION = 1
OUTPUT_MODES = ("continuous", "on-off")


@dataclass(frozen=True, slots=True)
class ImitationPolicy:
    """A network, the features it reads, its output mode and where it came from."""

    network: PolicyNetwork
    feature_names: tuple[str, ...]
    output: str = "on-off"
    max_current_a: float = COIL_MAX_CURRENT_A
    feature_set: str = FEATURE_SET
    training: dict[str, Any] = field(default_factory=dict)
    """Provenance (informative only; it does not change the controller)."""

    def __post_init__(self) -> None:
        if self.output not in OUTPUT_MODES:
            msg = f"output={self.output!r} is unknown; expected one of {OUTPUT_MODES}"
            raise ParameterError(msg)
        if len(self.feature_names) != self.network.n_features:
            msg = (f"{len(self.feature_names)} feature names for a network of "
                   f"{self.network.n_features} inputs; expected as many names as inputs")
            raise ParameterError(msg)
        if not 0.0 < self.max_current_a <= COIL_MAX_CURRENT_A:
            msg = (f"max_current_a={self.max_current_a!r} is out of range; expected "
                   f"0 < I <= {COIL_MAX_CURRENT_A} A")
            raise ParameterError(msg)

    def currents_a(self, features: np.ndarray) -> np.ndarray:
        """The commanded currents [A] for feature rows (N, D)."""
        p = self.network.share(features)
        if self.output == "on-off":
            return np.where(p > 0.5, self.max_current_a, 0.0)
        return self.max_current_a * p

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping with the schema name and version."""
        net = self.network
        return {
            "schema": IMITATION_SCHEMA,
            "schema_version": IMITATION_SCHEMA_VERSION,
            "feature_set": self.feature_set,
            "feature_names": list(self.feature_names),
            "output": self.output,
            "max_current_a": self.max_current_a,
            "hidden": net.hidden,
            "feature_mean": net.mean.tolist(),
            "feature_scale": net.scale.tolist(),
            "hidden_weights": net.w1.tolist(),
            "hidden_biases": net.b1.tolist(),
            "output_weights": net.w_out.tolist(),
            "output_bias": net.b_out,
            "training": self.training,
        }

    @classmethod
    def from_dict(cls, data: object, where: str = "<dict>") -> ImitationPolicy:
        """Inverse of :meth:`to_dict`; raises ConfigError naming ``where`` and the key."""
        if not isinstance(data, dict):
            msg = f"{where}: expected a JSON object, got {type(data).__name__}"
            raise ConfigError(msg)
        if data.get("schema") != IMITATION_SCHEMA:
            msg = (f"{where}: schema={data.get('schema')!r}; expected {IMITATION_SCHEMA!r}")
            raise ConfigError(msg)
        if data.get("schema_version") != IMITATION_SCHEMA_VERSION:
            msg = (f"{where}: schema_version={data.get('schema_version')!r}; expected "
                   f"{IMITATION_SCHEMA_VERSION}")
            raise ConfigError(msg)
        if data.get("feature_set") != FEATURE_SET:
            msg = (f"{where}: feature_set={data.get('feature_set')!r}; this code computes "
                   f"{FEATURE_SET!r}")
            raise ConfigError(msg)

        def arr(key: str, ndim: int) -> np.ndarray:
            if key not in data:
                msg = f"{where}: key {key!r} is missing"
                raise ConfigError(msg)
            try:
                a = np.asarray(data[key], dtype=float)
            except (TypeError, ValueError) as err:
                msg = f"{where}: {key}={data[key]!r:.60} is not an array of numbers ({err})"
                raise ConfigError(msg) from err
            if a.ndim != ndim and not (ndim == 2 and a.size == 0):
                msg = f"{where}: {key} has {a.ndim} dimensions; expected {ndim}"
                raise ConfigError(msg)
            return a

        names = data.get("feature_names")
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            msg = f"{where}: feature_names={names!r:.60}; expected a list of strings"
            raise ConfigError(msg)
        mean = arr("feature_mean", 1)
        w1 = arr("hidden_weights", 2).reshape(-1, mean.size)
        try:
            network = PolicyNetwork(mean=mean, scale=arr("feature_scale", 1), w1=w1,
                                    b1=arr("hidden_biases", 1), w_out=arr("output_weights", 1),
                                    b_out=float(data.get("output_bias", float("nan"))))
            training = data.get("training", {})
            return cls(network, tuple(names), output=str(data.get("output")),
                       max_current_a=float(data.get("max_current_a", float("nan"))),
                       training=training if isinstance(training, dict) else {})
        except (ParameterError, TypeError, ValueError) as err:
            msg = f"{where}: {err}"
            raise ConfigError(msg) from err


def default_policy_path() -> Path:
    """``mreseat_control/data/imitation_default.json`` (the packaged trained policy)."""
    return Path(__file__).resolve().parent.parent / "data" / "imitation_default.json"


def save_policy(path: str | Path, policy: ImitationPolicy) -> Path:
    """Write ``policy`` as a versioned JSON document; returns the path."""
    from mreseat_core.strict_json import strict_json

    return write_json_file(path, strict_json(policy.to_dict(), indent=1),
                           "the imitation policy")


def load_policy(path: str | Path | None = None) -> ImitationPolicy:
    """Read a policy written by :func:`save_policy` (default: the packaged file)."""
    source = default_policy_path() if path is None else Path(path)
    data = read_json_file(source, "the imitation policy")
    return ImitationPolicy.from_dict(data, where=str(source))
