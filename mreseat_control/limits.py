"""The coil current limit every controller of the MRE seat commands within.

One definition for the controllers: the FNN's clamp (thesis section 5.4: "when the command
current of FNN is lower than 0 A, the output current will be set as 0 A", and the coil's
2 A top), the skyhook's on current (Eq. 5-18, ``I_on = 2 A``), the passive seat's range and
the offline baselines' search range. The plant models the same coil with its own parameter
(``mreseat_plant.mre.isolator.MreIsolator.max_current_a``, also 2 A by default), and the
caller of a controller clamps its command to that plant's limit again.

References
----------
.. [1] Thesis sections 4.3 (the isolator's coil, 2 A) and 5.4 (the FNN's command range).
"""

from __future__ import annotations

__all__ = ["COIL_MAX_CURRENT_A", "limit_current"]

COIL_MAX_CURRENT_A: float = 2.0
"""Largest coil current of the thesis isolator [A] (thesis sections 4.3, 5.4)."""


def limit_current(current_a: float) -> float:
    """``current_a`` [A] limited to ``[0, COIL_MAX_CURRENT_A]`` (thesis section 5.4).

    A NaN passes through unchanged (the simulation and the controller node reject it with
    their own error).
    """
    if current_a < 0.0:
        return 0.0
    if current_a > COIL_MAX_CURRENT_A:
        return COIL_MAX_CURRENT_A
    return current_a
