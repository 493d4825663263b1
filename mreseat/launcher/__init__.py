"""``mreseat launch``: start a node graph from a ROS 2 YAML launch file, without ros2cli.

:mod:`.description` parses the launch file (no ROS import); :mod:`.run` starts the nodes as
processes or in one process (:mod:`.processes`: the child processes, started, measured and
stopped in stages; :mod:`.progress`: the plant's progress and time left on stderr);
:mod:`.lifecycle_plan` (no ROS import) and :mod:`.lifecycle_client` drive the managed
nodes' transitions; :mod:`.demo` runs the default graph for ``mreseat demo``.
"""

from mreseat.launcher.description import (
    ExecutableAction,
    LaunchDescription,
    NodeAction,
    find_package_share,
    parse_launch_file,
)

__all__ = [
    "ExecutableAction",
    "LaunchDescription",
    "NodeAction",
    "find_package_share",
    "parse_launch_file",
]
