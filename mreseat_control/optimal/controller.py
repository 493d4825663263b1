"""The semi-active limit as a controller: it solves for its excitation, then replays."""

from __future__ import annotations

from typing import TYPE_CHECKING

from mreseat_control.bound import TrajectoryController
from mreseat_control.optimal.limit import semi_active_limit

if TYPE_CHECKING:
    from mreseat_plant.excitation.profiles import FloorExcitation
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["LimitController"]


class LimitController(TrajectoryController):
    """Replays the :func:`~mreseat_control.optimal.semi_active_limit` trajectory of an
    excitation (registry ``"limit"``; offline: it knows the whole record).

    Parameters
    ----------
    excitation : str or FloorExcitation
        The record to solve for (a ``make_excitation`` name, with ``duration_s`` and
        ``seed``, or the record itself).
    config : SimulationConfig, optional
        The run's switches (delay, coil, MRE frequency); the limit is solved for them.
    objective, max_iter, cache, progress
        As :func:`~mreseat_control.optimal.semi_active_limit` (``mreseat simulate`` sets
        ``progress`` unless ``--json``).
    """

    def __init__(self, excitation: FloorExcitation | str = "bell412-noise", *,
                 duration_s: float = 10.0, seed: int = 0,
                 config: SimulationConfig | None = None, objective: str = "aw",
                 max_iter: int = 300, cache: bool = True, progress: bool = False,
                 plant: DiscretePlant | None = None) -> None:
        if isinstance(excitation, str):
            from mreseat_plant.excitation.profiles import make_excitation

            excitation = make_excitation(excitation, duration_s, 1000.0, seed)
        self.limit = semi_active_limit(excitation, config, objective=objective,
                                       max_iter=max_iter, cache=cache, progress=progress,
                                       plant=plant)
        super().__init__(self.limit.currents_a, name="limit")
