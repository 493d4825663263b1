"""The graph's time modes, defined once (every node and the launcher take ``time_mode``)."""

from __future__ import annotations

from typing import Literal, get_args

from mreseat_core.errors import ParameterError

__all__ = ["TIME_MODES", "TimeMode", "require_time_mode"]

TimeMode = Literal["lockstep", "realtime"]
"""``lockstep``: simulated time, one step per reply (the graph equals the offline simulation);
``realtime``: wall-clock pacing, the mode a real coil amplifier needs."""

TIME_MODES: tuple[TimeMode, ...] = get_args(TimeMode)


def require_time_mode(value: str, *, name: str = "time_mode") -> TimeMode:
    """``value`` as a :data:`TimeMode`, or a ParameterError naming it and the allowed modes."""
    for mode in TIME_MODES:
        if value == mode:
            return mode
    msg = f"{name}={value!r} is invalid; expected one of {TIME_MODES}"
    raise ParameterError(msg)
