"""mreseat_core: the bottom layer every mreseat package shares (numpy only).

- :mod:`.errors`: the exception classes (``MreseatError`` and one per role);
- :mod:`.validation`: input checks that name the bad value;
- :mod:`.records`: positional constructors of the frozen per-step records;
- :mod:`.interfaces`: ``Measurement`` and the controller protocols;
- :mod:`.modes`: the graph's time modes;
- :mod:`.comparison`: the rows that put a reproduced number beside the thesis's.

It imports nothing of mreseat; every other package may import it.
"""

from mreseat_core.errors import (
    BagError,
    ConfigError,
    MessageError,
    MreseatError,
    ParameterError,
    SimulationError,
)

__all__ = ["BagError", "ConfigError", "MessageError", "MreseatError", "ParameterError",
           "SimulationError"]
