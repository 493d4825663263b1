"""What every mreseat node process shares, one concept per module.

- :mod:`.parameters`: the parameter bridge, dataclass fields (:func:`~.parameters.param`) as
  read-only ROS parameters (:func:`~.parameters.declare_parameters`);
- :mod:`.scheduling`: CPU affinity, SCHED_FIFO priority and nice value of the process;
- :mod:`.timer_slack`: the processes' Linux timer slack (no rclpy import);
- :mod:`.graph_node`: :class:`~.graph_node.GraphNode`, the base of the nodes (done future,
  bad messages, diagnostics, the busy loop's hooks and idle window, implementation paths);
- :mod:`.managed_node`: :class:`~.managed_node.ManagedGraphNode`, the managed (lifecycle)
  variant of the base: the plant, the coil driver and the controller (configure, activate,
  deactivate = their fail-safe, cleanup, shutdown; ``autostart``);
- :mod:`.lifecycle_states`: the lifecycle state machine as data, paths between states (no
  rclpy import);
- :mod:`.spin`: the executor, the busy loop, clean stop and drain, a node process's
  ``main()``;
- :mod:`.path_report`: the nodes' implementation paths carried to the launcher's summary
  (no rclpy import);
- :mod:`.parent_watch`: a process whose parent (the launcher) dies stops itself: the
  parent-death signal and the parent check (no rclpy import).

Nothing is re-exported here: importing :mod:`.timer_slack`, :mod:`.path_report`,
:mod:`.parent_watch` or :mod:`.lifecycle_states` must not load rclpy.
"""
