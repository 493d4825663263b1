"""Controllers by name: ``make_controller("skyhook")``, ``make_controller("passive", current_a=2)``.

Each entry maps a name to ``"module:factory"``; the module is imported only when the
controller is made, so registering a controller is one line here and costs nothing at
import time. A factory takes keyword options and returns a
:class:`mreseat_core.interfaces.Controller`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Controller

__all__ = ["CONTROLLERS", "controller_factory", "controller_names", "controller_options",
           "make_controller"]

CONTROLLERS: dict[str, str] = {
    "passive": "mreseat_control.passive:PassiveController",  # option current_a [A]
    "skyhook": "mreseat_control.skyhook:SkyhookController",  # Eq. 5-18
    "psofnn": "mreseat_control.psofnn.controller:make_psofnn_controller",  # sections 5.4-5.5
    "scheduled": "mreseat_control.scheduled:ScheduledController",  # best-current map at f_dom
    "best-constant": "mreseat_control.best_constant:BestConstantController",  # option excitation
    "bound": "mreseat_control.bound:OfflineBoundController",  # offline, option excitation
    "limit": "mreseat_control.optimal.controller:LimitController",  # offline per-step limit
    "stiffness-switching": "mreseat_control.stiffness_switching:StiffnessSwitchingController",
    "clipped-optimal": "mreseat_control.clipped_optimal:ClippedOptimalController",  # LQ + Eq. 5-19
    "predictive": "mreseat_control.predictive:PredictiveController",  # short-horizon MPC
    "imitation": "mreseat_control.imitation.controller:ImitationController",  # learned
    "shock-guard": "mreseat_control.shock_guard:ShockGuardController",  # 0 A during shocks
    "shock-guard-imitation": "mreseat_control.shock_guard:guarded_imitation",
}
"""Name -> ``"module:factory"``. Add one line per controller."""


def controller_names() -> tuple[str, ...]:
    """Registered controller names, in registration order."""
    return tuple(CONTROLLERS)


def _factory(name: str) -> Callable[..., object]:
    target = CONTROLLERS.get(name)
    if target is None:
        msg = f"controller={name!r} is unknown; expected one of {controller_names()}"
        raise ParameterError(msg)
    module_name, _, attr = target.partition(":")
    factory: object = getattr(importlib.import_module(module_name), attr)
    if not callable(factory):
        msg = f"registry entry {target!r} is not callable"
        raise ParameterError(msg)
    return factory


def controller_factory(name: str) -> Callable[..., object]:
    """The factory of ``name`` (a class for most controllers), imported, not called."""
    return _factory(name)


def controller_options(name: str) -> tuple[str, ...]:
    """Keyword options the factory of ``name`` accepts (e.g. ``("current_a",)``).

    Lets a caller such as ``mreseat simulate`` hand the excitation and the simulation
    config to controllers that tune themselves on them (``best-constant``, ``bound``).
    """
    import inspect

    params = inspect.signature(_factory(name)).parameters.values()
    return tuple(p.name for p in params
                 if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY))


def make_controller(name: str, **options: object) -> Controller:
    """A new controller ``name`` built with keyword ``options``.

    Raises
    ------
    ParameterError
        Unknown name, or options the factory rejects.
    """
    factory = _factory(name)
    target = CONTROLLERS[name]
    try:
        controller = factory(**options)
    except TypeError as err:
        msg = f"controller {name!r} does not accept options {sorted(options)!r}: {err}"
        raise ParameterError(msg) from err
    if not isinstance(controller, Controller):
        msg = f"factory {target!r} returned {controller!r}, not a Controller"
        raise ParameterError(msg)
    return controller
