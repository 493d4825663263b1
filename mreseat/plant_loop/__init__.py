"""The plant node's logic without ROS: what it buffers, pairs, paces and decides.

- :mod:`.floor_buffer`: :class:`FloorBuffer`, the floor samples streamed ahead, by step index;
- :mod:`.reply_pairing`: :class:`ReplyPairing`, which state a command or measured current
  answers, its latency, the unmatched and expired counts;
- :mod:`.pacer`: :class:`Pacer`, the real-time schedule (deadlines, lateness, misses, the
  busy loop's next tick and idle window);
- :mod:`.stats`: :func:`percentiles` of the timing samples;
- :mod:`.current_limit`: :class:`~.current_limit.DeclaredLimit`, the coil driver's declared
  current limit (recorded, measured currents above it counted, WARN when none was declared
  by the start) and :func:`~.current_limit.merge_status`;
- :mod:`.progress`: :class:`~.progress.RunProgress`, the run's progress record the plant
  rewrites for the launcher (:class:`~.progress.ProgressWriter`, :func:`~.progress.read_progress`);
- :mod:`.loop`: :class:`PlantLoop`, the run as a state machine over the above and the
  library's ``PlantStepper`` (start-up, lock-step and real-time stepping, the end).

:mod:`mreseat.nodes.plant_node` is the ROS shell around them.
"""

from mreseat.plant_loop.floor_buffer import FloorBuffer, FloorValues
from mreseat.plant_loop.loop import PlantLoop, PlantLoopSettings, PublishStep
from mreseat.plant_loop.pacer import Pacer
from mreseat.plant_loop.reply_pairing import ReplyPairing
from mreseat.plant_loop.stats import percentiles

__all__ = ["FloorBuffer", "FloorValues", "Pacer", "PlantLoop", "PlantLoopSettings",
           "PublishStep", "ReplyPairing", "percentiles"]
