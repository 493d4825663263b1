"""mreseat_control: ROS-free controllers of the MRE seat (thesis ch. 5) and their training.

The controller interface lives in :mod:`mreseat_core.interfaces`; the controller node is
:mod:`mreseat.nodes.controller_node`. Imports only the core, evaluation and physics layers.
"""

from mreseat_core.interfaces import Controller, Measurement, OfflineStepController

__all__ = ["Controller", "Measurement", "OfflineStepController"]
