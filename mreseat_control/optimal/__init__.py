"""The semi-active limit of the MRE seat: per-step optimal open-loop current control.

``semi_active_limit(excitation, config)`` finds the best current trajectory (one current
per 1 ms control step, box 0..2 A, full knowledge of the floor motion) for the plant exactly
as :func:`~mreseat_plant.simulation.run.simulate` runs it, by L-BFGS-B with adjoint
gradients; :class:`~mreseat_control.optimal.controller.LimitController` replays it
(registry name ``"limit"``). One concept per module: :mod:`.tables` (level table and its
derivative), :mod:`.scan` (the time-varying recursion), :mod:`.coil_map` (delay-free coil
map and adjoint), :mod:`.forward`, :mod:`.adjoint`, :mod:`.objective`, :mod:`.problem`,
:mod:`.starts`, :mod:`.gradcheck`, :mod:`.cache`, :mod:`.limit`, :mod:`.controller`,
:mod:`.figures`. Readings and measured numbers: docs/controllers.md, "The semi-active limit".
"""

from mreseat_control.optimal.limit import SemiActiveLimit, StartOutcome, semi_active_limit

__all__ = ["SemiActiveLimit", "StartOutcome", "semi_active_limit"]
