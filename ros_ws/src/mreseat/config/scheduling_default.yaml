# Scheduling of the graph's processes: unchanged (the OS defaults). See
# scheduling_realtime.yaml and docs/node_graph.md ("Real-time scheduling").
/**:
  ros__parameters:
    thread_priority: 0         # SCHED_FIFO priority of every thread (chrt -f); 0 = unchanged
    nice: 0                    # nice value of every thread; 0 = unchanged
