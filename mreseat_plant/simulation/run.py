"""``simulate``: one offline run of the seat plant, on the engine that fits the run.

Every engine is the :class:`~mreseat_plant.simulation.stepper.PlantStepper` recursion or an
exact reformulation of it for a special case:

``engine="step"`` (:mod:`~mreseat_plant.simulation.engine_step`)
    The stepper's :meth:`~mreseat_plant.simulation.stepper.PlantStepper.advance` once per
    sample, one ``controller.step`` with a ``Measurement`` per sample. Always valid.
``engine="lean"`` (:mod:`~mreseat_plant.simulation.engine_lean`)
    The same loop and arithmetic for an ideal coil and a fixed MRE frequency (any
    control delay), with the bookkeeping cut down, and the controller's ``offline_step``
    hook (:class:`mreseat_core.interfaces.OfflineStepController`) used when it has one.
    Bit-for-bit equal to ``"step"``.
``engine="constant"`` (:mod:`~mreseat_plant.simulation.engine_constant`)
    The current never changes (a controller with ``constant_current_a``, such as
    ``mreseat_control.passive.PassiveController``, with a fixed MRE frequency): one LTI
    recursion solved in modal coordinates (:mod:`~mreseat_plant.simulation.modal`).
``engine="switching"`` (:mod:`~mreseat_plant.simulation.engine_switching`)
    A stateless controller with a few current levels (on-off skyhook) and an ideal coil:
    the constant-level trajectories are precomputed and the loop only stops where the
    chosen level changes.
``engine="auto"`` (default)
    The first valid one of constant, switching, lean, step (:func:`choose_engine`). The
    constant and switching engines agree with the step engine to rounding (tests:
    relative 1e-9); the lean engine is bit-for-bit equal.

The engine that ran is logged at DEBUG level (logger ``mreseat_plant.simulation.run``)
with the reason it was chosen, and recorded in :attr:`SimulationResult.engine`.
"""

from __future__ import annotations

import logging
from typing import NamedTuple, cast

from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Controller, SwitchingController
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.checks import plant_for_run
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.engine_constant import constant_applies, simulate_constant_current
from mreseat_plant.simulation.engine_lean import lean_applies, run_lean
from mreseat_plant.simulation.engine_step import run_step
from mreseat_plant.simulation.engine_switching import (
    SwitchingRule,
    run_switching,
    switching_applies,
    switching_levels,
)
from mreseat_plant.simulation.plant import DiscretePlant
from mreseat_plant.simulation.results import SimulationResult

__all__ = ["ENGINES", "EngineChoice", "choose_engine", "simulate"]

logger = logging.getLogger(__name__)

ENGINES = ("auto", "step", "lean", "constant", "switching")
"""Names accepted by ``simulate(engine=...)``; see the module docstring."""


class EngineChoice(NamedTuple):
    """The engine :func:`simulate` runs, and why."""

    engine: str
    """One of :data:`ENGINES` except ``"auto"``."""
    reason: str
    """Why this engine (for the log)."""


def _check_engine_name(engine: str) -> None:
    if engine not in ENGINES:
        msg = f"engine={engine!r} is unknown; expected one of {ENGINES}"
        raise ParameterError(msg)


def _constant_current_of(controller: Controller) -> float | None:
    """The controller's ``constant_current_a`` [A], or None when it has none."""
    value = getattr(controller, "constant_current_a", None)
    return None if value is None else float(value)


def choose_engine(engine: str, controller: Controller, config: SimulationConfig,
                  plant: DiscretePlant) -> EngineChoice:
    """The engine ``simulate(..., engine=engine)`` runs for this controller and config.

    Parameters
    ----------
    engine : {"auto", "step", "lean", "constant", "switching"}
        The requested engine.
    controller, config, plant
        The run.

    Raises
    ------
    ParameterError
        An unknown name, or an engine requested by name that cannot reproduce this run.
    """
    _check_engine_name(engine)
    if engine == "step":
        return EngineChoice("step", "requested")
    constant = _constant_current_of(controller) if engine in ("auto", "constant") else None
    if constant is not None and constant_applies(config, constant, plant):
        if engine == "constant":
            return EngineChoice("constant", "requested")
        level = plant.level_at(min(max(constant, 0.0), plant.max_current_a), config.mre_freq_hz)
        if level.modal().usable:
            return EngineChoice("constant", "constant current, fixed MRE frequency")
    if engine == "constant":
        msg = ("engine='constant' needs a controller with constant_current_a, a fixed MRE "
               "frequency and an applied current that never changes")
        raise ParameterError(msg)
    if (engine in ("auto", "switching") and switching_applies(config)
            and isinstance(controller, SwitchingController)):
        if engine == "switching":
            return EngineChoice("switching", "requested")
        if all(lv.spectral_radius < 1.0 and lv.modal().usable
               for lv in switching_levels(controller, config, plant)):
            return EngineChoice("switching", "switching rule, ideal coil, fixed MRE frequency, "
                                "stable levels")
    if engine == "switching":
        msg = ("engine='switching' needs a SwitchingController, an ideal coil and a fixed MRE "
               "frequency")
        raise ParameterError(msg)
    if engine in ("auto", "lean") and lean_applies(config):
        return EngineChoice("lean", "requested" if engine == "lean"
                            else "ideal coil, fixed MRE frequency")
    if engine == "lean":
        msg = "engine='lean' needs an ideal coil (coil=None) and mre_frequency='fixed'"
        raise ParameterError(msg)
    reasons = []
    if config.coil is not None:
        reasons.append("coil model")
    if config.mre_frequency != "fixed":
        reasons.append("online MRE frequency")
    return EngineChoice("step", ", ".join(reasons) or "no special case applies")


def simulate(excitation: FloorExcitation, controller: Controller,
             config: SimulationConfig | None = None, *, plant: DiscretePlant | None = None,
             engine: str = "auto", progress: bool = False) -> SimulationResult:
    """Run ``controller`` on the seat plant driven by ``excitation``.

    Parameters
    ----------
    excitation : FloorExcitation
        Floor motion; its sample interval is the plant step.
    controller : mreseat_core.interfaces.Controller
        Measurements in, current command out (reset before the run).
    config : SimulationConfig, optional
        Realism switches (default: FOH, no delay, ideal coil, fixed 10 Hz MRE frequency).
    plant : DiscretePlant, optional
        Default: the thesis seat of the packaged isolator file.
    engine : {"auto", "step", "lean", "constant", "switching"}
        See the module docstring; the one that ran is ``result.engine``.
    progress : bool
        Show a tqdm bar on stderr (step and lean engines).

    Returns
    -------
    SimulationResult
    """
    cfg = config or SimulationConfig()
    _check_engine_name(engine)
    if not isinstance(controller, Controller):
        msg = f"controller={controller!r} does not implement mreseat_core.interfaces.Controller"
        raise ParameterError(msg)
    p = plant_for_run(plant, cfg, excitation)
    choice = choose_engine(engine, controller, cfg, p)
    logger.debug("simulate %s on %s: %s engine (%s)", controller.name, excitation.name,
                 choice.engine, choice.reason)
    constant = _constant_current_of(controller) if choice.engine == "constant" else None
    if constant is not None:
        controller.reset()
        return simulate_constant_current(excitation, constant, cfg, plant=p,
                                         controller_name=controller.name)
    if choice.engine == "switching":
        # choose_engine checked isinstance(controller, SwitchingController), a costly test
        return run_switching(p, excitation, cast(SwitchingRule, controller), cfg)
    if choice.engine == "lean":
        return run_lean(p, excitation, controller, cfg, progress=progress)
    return run_step(p, excitation, controller, cfg, progress=progress)
