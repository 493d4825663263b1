"""Thin ROS 2 shells of the plant side (the only modules of mreseat_plant importing rclpy).

- :mod:`.plant_node` (``ros2 run mreseat plant``): the 6-DOF seat simulation stepper;
- :mod:`.coil_driver_node` (``coil_driver``): the simulated coil driver a real one replaces;
- :mod:`.excitation_node` (``excitation``): synthetic floor profiles or bag replay;
- :mod:`.recorder_node` (``recorder``): every topic into a rosbag2 MCAP bag;
- :mod:`mreseat.runtime` (not here): parameters from dataclasses, diagnostics, spin and
  clean stop;
- :mod:`.docs`: the Markdown tables of ``docs/node_graph.md``.

The controller node is :mod:`mreseat.nodes.controller_node`. See docs/node_graph.md.
"""
