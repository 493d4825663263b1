"""mreseat: the application on top of the libraries: the ROS 2 node graph and the CLI.

Sub-packages
------------
nodes       thin ROS 2 shells: plant, coil driver, excitation, controller, recorder
runtime     what every node process shares: parameters, scheduling, GraphNode, spin
recording   the recorder's ROS-free parts: direct MCAP appending, stamp offsets
plant_loop  the plant node's ROS-free logic: floor buffer, reply pairing, pacer, run
launcher    ``mreseat launch``: YAML launch files without ros2cli
cli         the ``mreseat`` command line (one module per subcommand)
bags        reading bags and floor records without ROS

The libraries below it: :mod:`mreseat_core` (errors, validation, interfaces),
:mod:`mreseat_iso2631` (evaluation), :mod:`mreseat_plant` (physics),
:mod:`mreseat_design` (design tools), :mod:`mreseat_control` (controllers),
:mod:`mreseat_msgs_py` (the topic contract). See docs/architecture.md.
"""

__version__ = "0.1.0"
