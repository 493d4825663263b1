"""What every mreseat node process shares, one concept per module.

- :mod:`.parameters`: the parameter bridge, dataclass fields (:func:`~.parameters.param`) as
  read-only ROS parameters (:func:`~.parameters.declare_parameters`);
- :mod:`.scheduling`: CPU affinity, SCHED_FIFO priority and nice value of the process;
- :mod:`.timer_slack`: the processes' Linux timer slack (no rclpy import);
- :mod:`.graph_node`: :class:`~.graph_node.GraphNode`, the base of the nodes (done future,
  bad messages, diagnostics, the busy loop's hooks and idle window, implementation paths);
- :mod:`.spin`: the executor, the busy loop, clean stop and drain, a node process's
  ``main()``;
- :mod:`.path_report`: the nodes' implementation paths carried to the launcher's summary
  (no rclpy import);
- :mod:`.parent_watch`: a process whose parent (the launcher) dies stops itself: the
  parent-death signal and the parent check (no rclpy import).

Nothing is re-exported here: importing :mod:`.timer_slack`, :mod:`.path_report` or
:mod:`.parent_watch` must not load rclpy.
"""
