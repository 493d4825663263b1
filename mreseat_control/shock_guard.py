"""A shock guard around any causal law: 0 A (the passive seat) while the floor carries a shock.

Why
---
The model-based laws (``clipped-optimal``, ``imitation``, ``predictive``) are designed for
the vibration they were tuned on: a stationary floor of harmonics and band-limited noise.
A bump is none of that: on it every one of them is worse than passive 0 A (-9 % to -31 %
on the bumps of the evaluation, docs/controllers.md), and the receding-horizon study shows
why: without ~50 ms of preview of the bump nothing causal gains on it, while acting on the
wrong model costs a lot (section "How much of the limit needs the future"). The safe choice
during a shock is the softest seat, which is also the fail-safe state: 0 A.

The rule
--------
``sigma`` is a running rms of the measured floor acceleration ``a0`` (exponential, power
time constant ``rms_time_constant_s`` = 1 s, the integration time of ISO 2631-1's running
rms, Eq. 3-2, in its exponential form), started at ``initial_rms_m_per_s2`` (the floor level
assumed before the first sample: the Table 5.1 Bell-412 floor's rms, 0.44 m/s^2, rounded up
to 0.5).

* A sample with ``|a0| > crest_factor * sigma`` (default 9: ISO 2631-1's limit of the basic
  rms method, section 6.2.1, beyond which a motion holds shocks) starts a shock, or extends
  it. A non-finite ``a0`` is a shock too (the safe reading of a broken sensor).
* During a shock the command is 0 A and ``sigma`` is frozen (so the shock does not raise the
  threshold it is judged by); the inner law still runs every step, so its observer and
  filters follow the seat and it resumes from the true state, but its floor predictor
  (the Table 5.1 harmonics' RLS of ``clipped-optimal``, ``imitation`` and ``predictive``:
  their ``floor_learning``) does not learn from the shock: a 0.1 s bump of 79 m/s^2 learnt
  as "harmonics" is fed forward for seconds after it.
* The shock ends ``hold_s`` after its last sample beyond the threshold (default 0.12 s: three
  time constants of the slowest mode of the passive seat other than its 1.65 Hz suspension
  mode, 0.0405 s, so what the shock put into the body has decayed to 5 %; the suspension
  mode's ringing is vibration the inner law is made for).

On a floor without shocks the guard never triggers and the command is the inner law's, bit
for bit (tested). A floor whose level steps up ninefold for good keeps the guard in its
shock state: the passive seat, reported by :attr:`ShockGuardController.shocks` and
:attr:`ShockGuardController.shock_steps`.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping

from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Controller, Measurement
from mreseat_core.validation import require_positive
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["DEFAULT_CREST_FACTOR", "DEFAULT_HOLD_S", "ShockDetector", "ShockGuardController",
           "guarded_imitation"]

DEFAULT_CREST_FACTOR = 9.0
"""ISO 2631-1 section 6.2.1: above a crest factor of 9 the basic rms method does not suffice."""

DEFAULT_HOLD_S = 0.12
"""3 x 0.0405 s, the slowest time constant of the passive seat's modes but the 1.65 Hz one."""


class ShockDetector:
    """The shock rule of the module docstring, one floor sample at a time.

    Parameters
    ----------
    crest_factor
        A sample beyond ``crest_factor`` times the running rms is a shock [-].
    hold_s
        A shock ends this long after its last sample beyond the threshold [s].
    rms_time_constant_s
        Time constant of the running mean square [s].
    initial_rms_m_per_s2
        Running rms before the first sample [m/s^2].
    dt_s
        Sample period [s].
    """

    def __init__(self, *, crest_factor: float = DEFAULT_CREST_FACTOR,
                 hold_s: float = DEFAULT_HOLD_S, rms_time_constant_s: float = 1.0,
                 initial_rms_m_per_s2: float = 0.5, dt_s: float = 1e-3) -> None:
        self.crest_factor = require_positive("crest_factor", crest_factor)
        self.hold_s = require_positive("hold_s", hold_s, "s")
        self.rms_time_constant_s = require_positive("rms_time_constant_s",
                                                    rms_time_constant_s, "s")
        self.initial_rms_m_per_s2 = require_positive("initial_rms_m_per_s2",
                                                     initial_rms_m_per_s2, "m/s^2")
        self.set_step(require_positive("dt_s", dt_s, "s"))
        self.reset()

    def set_step(self, dt_s: float) -> None:
        """Use sample period ``dt_s`` [s] (the hold and the rms time constant in samples)."""
        self.dt_s = dt_s
        self._hold_steps = max(1, round(self.hold_s / dt_s))
        self._alpha = min(1.0, dt_s / self.rms_time_constant_s)

    def reset(self) -> None:
        """Back to the initial rms, no shock, counters at 0."""
        self.mean_square = self.initial_rms_m_per_s2**2
        self.in_shock = False
        self._quiet_steps = 0
        self.shocks = 0
        """Shocks detected since the reset."""
        self.shock_steps = 0
        """Samples spent in a shock since the reset."""

    @property
    def threshold_m_per_s2(self) -> float:
        """``crest_factor * sigma`` [m/s^2]: the level a sample must pass to be a shock."""
        return self.crest_factor * math.sqrt(self.mean_square)

    def update(self, floor_accel_m_per_s2: float) -> bool:
        """Take one floor sample [m/s^2]; True while the floor carries a shock."""
        a = floor_accel_m_per_s2
        beyond = not math.isfinite(a) or abs(a) > self.threshold_m_per_s2
        if beyond:
            if not self.in_shock:
                self.shocks += 1
            self.in_shock = True
            self._quiet_steps = 0
        elif self.in_shock:
            self._quiet_steps += 1
            if self._quiet_steps >= self._hold_steps:
                self.in_shock = False
        if self.in_shock:
            self.shock_steps += 1
        else:
            self.mean_square += self._alpha * (a * a - self.mean_square)
        return self.in_shock


def _build_inner(name: str, options: Mapping[str, object], config: SimulationConfig | None,
                 plant: DiscretePlant | None, dt_s: float) -> Controller:
    from mreseat_control.registry import controller_factory, make_controller

    if name == "shock-guard":
        msg = "inner='shock-guard' would guard itself; expected another controller's name"
        raise ParameterError(msg)
    accepted = inspect.signature(controller_factory(name)).parameters
    given = dict(options)
    for key, value in (("config", config), ("plant", plant), ("dt_s", dt_s)):
        if key in accepted and key not in given and value is not None:
            given[key] = value
    return make_controller(name, **given)


class ShockGuardController:
    """``inner``'s command, or 0 A while :class:`ShockDetector` sees a shock (module docstring).

    Parameters
    ----------
    inner
        Registry name of the guarded causal law (default ``"clipped-optimal"``).
    inner_options
        Keyword options of ``inner``'s factory.
    crest_factor, hold_s, rms_time_constant_s, initial_rms_m_per_s2
        The rule of :class:`ShockDetector`.
    config, plant, dt_s
        Handed to ``inner`` where its factory takes them (the coil model, the model's
        plant, the control step).
    """

    name = "shock-guard"

    def __init__(self, inner: str = "clipped-optimal", *,
                 inner_options: Mapping[str, object] | None = None,
                 crest_factor: float = DEFAULT_CREST_FACTOR, hold_s: float = DEFAULT_HOLD_S,
                 rms_time_constant_s: float = 1.0, initial_rms_m_per_s2: float = 0.5,
                 config: SimulationConfig | None = None, plant: DiscretePlant | None = None,
                 dt_s: float = 1e-3) -> None:
        if not isinstance(inner, str):
            msg = f"inner={inner!r} is not a controller name; expected e.g. 'clipped-optimal'"
            raise ParameterError(msg)
        if inner_options is not None and not isinstance(inner_options, Mapping):
            msg = f"inner_options={inner_options!r} is not a mapping of option -> value"
            raise ParameterError(msg)
        self.detector = ShockDetector(crest_factor=crest_factor, hold_s=hold_s,
                                      rms_time_constant_s=rms_time_constant_s,
                                      initial_rms_m_per_s2=initial_rms_m_per_s2, dt_s=dt_s)
        self.inner = _build_inner(inner, inner_options or {}, config, plant, dt_s)
        self.inner_name = inner
        self._learns_floor = hasattr(self.inner, "floor_learning")

    @property
    def shocks(self) -> int:
        """Shocks detected since the last reset."""
        return self.detector.shocks

    @property
    def shock_steps(self) -> int:
        """Control steps commanded 0 A by the guard since the last reset."""
        return self.detector.shock_steps

    def estimates(self) -> dict[str, float]:
        """The inner law's estimates (:meth:`ClippedOptimalController.estimates
        <mreseat_control.clipped_optimal.ClippedOptimalController.estimates>`) and the
        guard's shocks and 0 A steps since the reset."""
        inner = getattr(self.inner, "estimates", None)
        out: dict[str, float] = dict(inner()) if callable(inner) else {}
        out.update(shocks=float(self.shocks), shock_steps=float(self.shock_steps))
        return out

    def prewarm(self, dt_s: float) -> None:
        """Prepare the inner law (and the detector) for the node's step."""
        prewarm = getattr(self.inner, "prewarm", None)
        if callable(prewarm):
            prewarm(dt_s)
        if abs(dt_s - self.detector.dt_s) > 1e-12:
            self.detector.set_step(require_positive("dt_s", dt_s, "s"))

    def reset(self) -> None:
        """Reset the inner law and the detector."""
        self.inner.reset()
        self.detector.reset()

    def step(self, measurement: Measurement, dt_s: float) -> float:
        """The inner law's current [A], or 0 A during a shock."""
        if abs(dt_s - self.detector.dt_s) > 1e-12:
            self.detector.set_step(require_positive("dt_s", dt_s, "s"))
        shock = self.detector.update(measurement.floor_accel_m_per_s2)
        if self._learns_floor:
            self.inner.floor_learning = not shock  # type: ignore[attr-defined]
        current = self.inner.step(measurement, dt_s)
        return 0.0 if shock else current


def guarded_imitation(**options: object) -> ShockGuardController:
    """:class:`ShockGuardController` around the learned policy (registry
    ``"shock-guard-imitation"``); ``options`` as the class's, without ``inner``."""
    if "inner" in options:
        msg = f"shock-guard-imitation guards 'imitation'; inner={options['inner']!r} given"
        raise ParameterError(msg)
    return ShockGuardController("imitation", **options)  # type: ignore[arg-type]
