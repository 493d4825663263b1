"""The one table of evaluated controllers, and the limit reference.

Each :class:`EvaluatedController` names a registered controller
(:mod:`mreseat_control.registry`), the options it is built with and whether it is causal. A
new controller is one line of :data:`EVALUATED_CONTROLLERS`.

What each kind of controller is told (the honest part):

* a **causal** law gets only what it would have on the seat: its own options and, if its
  factory takes ``config``, the case's coil model (a hardware property one measures once)
  but *not* the held-out occupant (the default occupant's config); never the excitation;
* an **offline** reference (best constant current, the segment bound, the per-step limit)
  knows the whole record: it gets the excitation and the case's full config (occupant and
  coil), so with the coil lag the limit is recomputed with the same lag.

``costly`` references (the bound and the limit) run on the first ``--limit-seeds`` seeds of
a random case only; the others on every seed.

The limit is the controller registered as ``limit`` (issue 13, part 1). Where no controller
of that name is registered, the old 50-segment ``bound`` stands in for it, and every row
says so (``limit_reference``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

__all__ = ["BOUND", "EVALUATED_CONTROLLERS", "LIMIT", "PASSIVE", "EvaluatedController",
           "limit_reference", "selected_controllers"]

PASSIVE = "passive-0A"
"""The reference every reduction is measured against."""

LIMIT = "limit"
"""Registry name of the per-step offline limit."""

BOUND = "bound"
"""Registry name (and row name) of the old piecewise-constant bound."""


@dataclass(frozen=True, slots=True)
class EvaluatedController:
    """One row of the evaluation: a registered controller built with ``options``."""

    name: str
    """Row label (``controller`` in the JSON rows)."""
    registry_name: str
    """Name in :data:`mreseat_control.registry.CONTROLLERS`."""
    causal: bool
    """Uses only past and present measurements (False: knows the whole record)."""
    options: Mapping[str, object] = field(default_factory=dict)
    """Keyword options of the registry factory."""
    costly: bool = False
    """Run on the limit seeds only."""


EVALUATED_CONTROLLERS: tuple[EvaluatedController, ...] = (
    EvaluatedController(PASSIVE, "passive", True, {"current_a": 0.0}),
    EvaluatedController("passive-2A", "passive", True, {"current_a": 2.0}),
    EvaluatedController("skyhook", "skyhook", True),
    EvaluatedController("psofnn", "psofnn", True),
    EvaluatedController("scheduled", "scheduled", True),
    EvaluatedController("stiffness-switching", "stiffness-switching", True),
    EvaluatedController("clipped-optimal", "clipped-optimal", True),
    EvaluatedController("predictive", "predictive", True),
    EvaluatedController("imitation", "imitation", True),
    EvaluatedController("shock-guard", "shock-guard", True),  # clipped-optimal, 0 A in shocks
    EvaluatedController("shock-guard-imitation", "shock-guard-imitation", True),
    EvaluatedController("best-constant", "best-constant", False),
    EvaluatedController(BOUND, "bound", False, costly=True),
    EvaluatedController(LIMIT, LIMIT, False, costly=True),
)
"""Every evaluated controller, in table order. Add one line per new controller."""


def limit_reference() -> str:
    """``"limit"`` when a controller of that name is registered, else ``"bound"``."""
    from mreseat_control.registry import CONTROLLERS

    return LIMIT if LIMIT in CONTROLLERS else BOUND


def selected_controllers() -> tuple[EvaluatedController, ...]:
    """The rows that can run: all, without ``limit`` when it is not registered."""
    from mreseat_control.registry import CONTROLLERS

    return tuple(c for c in EVALUATED_CONTROLLERS if c.registry_name in CONTROLLERS)
