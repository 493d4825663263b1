"""The learned policy as a controller (registry ``"imitation"``; causal).

Each step: the causal features of :class:`~mreseat_control.imitation.features.
ImitationFeatures` from this step's measurement (the clipped-optimal law's Kalman observer,
Wk filter and floor model), then the trained network
(:class:`~mreseat_control.imitation.policy.ImitationPolicy`, default the packaged
``mreseat_control/data/imitation_default.json``), then the command: ``p I_max``
(``"continuous"``) or ``I_max`` where ``p > 0.5`` (``"on-off"``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mreseat_control.imitation.features import ImitationFeatures
from mreseat_control.imitation.policy import OUTPUT_MODES, ImitationPolicy, load_policy
from mreseat_core.errors import ConfigError, ParameterError
from mreseat_core.interfaces import Measurement
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["ImitationController"]


class ImitationController:
    """The imitation of the per-step limit (module docstring).

    Parameters
    ----------
    policy
        A policy, the path of its JSON file, or None for the packaged one.
    output
        Override of the policy's output mode (``"continuous"`` or ``"on-off"``).
    config, plant, dt_s
        As :class:`~mreseat_control.clipped_optimal.ClippedOptimalController` (the
        features' estimator).
    features
        An estimator to use instead of building one from ``config``, ``plant``, ``dt_s``
        (its model costs about 0.5 s to build; it is reset with the controller).
    """

    name = "imitation"

    def __init__(self, policy: ImitationPolicy | str | Path | None = None, *,
                 output: str | None = None, config: SimulationConfig | None = None,
                 plant: DiscretePlant | None = None, dt_s: float = 1e-3,
                 features: ImitationFeatures | None = None) -> None:
        loaded = policy if isinstance(policy, ImitationPolicy) else load_policy(policy)
        if output is not None and output not in OUTPUT_MODES:
            msg = f"output={output!r} is unknown; expected one of {OUTPUT_MODES}"
            raise ParameterError(msg)
        self.output = output or loaded.output
        self.policy = loaded
        self.features = features or ImitationFeatures(config=config, plant=plant, dt_s=dt_s)
        unknown = sorted(set(loaded.feature_names) - set(self.features.names))
        if unknown:
            msg = (f"the policy reads features {unknown[:3]} this code does not compute "
                   f"(it computes {len(self.features.names)}: {self.features.names[:3]}...); "
                   "retrain it (mreseat train imitation)")
            raise ConfigError(msg)
        self._columns = np.array([self.features.names.index(n) for n in loaded.feature_names])
        net = loaded.network
        self._mean = net.mean
        self._inv_scale = 1.0 / net.scale
        self._w1 = np.ascontiguousarray(net.w1)
        self._b1 = net.b1
        self._w_out = net.w_out
        self._b_out = net.b_out
        self._hidden = net.hidden > 0
        self._on_off = self.output == "on-off"
        self._max = loaded.max_current_a
        self.last_share = 0.0
        """The network's ``p`` of the last step."""

    @property
    def floor_learning(self) -> bool:
        """Whether the estimator's floor predictor learns from this step's sample."""
        return self.features.estimator.floor_learning

    @floor_learning.setter
    def floor_learning(self, value: bool) -> None:
        self.features.estimator.floor_learning = value

    def prewarm(self, dt_s: float) -> None:
        """Build the estimator for the node's step now (not in its first control step)."""
        self.features.prewarm(dt_s)

    def reset(self) -> None:
        """Forget the estimator's states."""
        self.features.reset()
        self.last_share = 0.0

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """Features of this step, the network, the command [A]."""
        s = (self.features.update(measurement, dt_s)[self._columns] - self._mean) * self._inv_scale
        if self._hidden:
            z = float(self._w_out @ np.tanh(self._w1 @ s + self._b1)) + self._b_out
        else:
            z = float(self._w_out @ s) + self._b_out
        if self._on_off:
            self.last_share = 1.0 if z > 0.0 else 0.0
            return self._max if z > 0.0 else 0.0
        p = 0.5 * (1.0 + float(np.tanh(0.5 * z)))
        self.last_share = p
        return self._max * p
