# Real-time scheduling of the 1 kHz hardware-in-the-loop graph (scheduling:=realtime), the
# knobs of ros2_control's controller_manager (thread_priority, cpu_affinity) as parameters:
# the loop's three nodes (plant, controller, coil driver) run SCHED_FIFO, so a busy
# recorder or another process cannot delay a tick; the excitation, which streams ahead and
# may lag, is niced, and the recorder runs FIFO below the loop (below). Needs CAP_SYS_NICE (root, or an rtprio limit in
# /etc/security/limits.conf); without it a node warns and runs on with the defaults.
/**/plant:
  ros__parameters:
    thread_priority: 50
/**/controller:
  ros__parameters:
    thread_priority: 50
/**/coil_driver:
  ros__parameters:
    thread_priority: 50
# the recorder at a low SCHED_FIFO priority, below the loop's 50: at nice 10 ordinary load
# starved it past the writers' 100-sample history (the 10-minute soak lost 1 917 states at
# load 7); at FIFO 10 the second soak lost nothing at twice the load (docs/benchmarks.md)
/**/recorder:
  ros__parameters:
    thread_priority: 10
/**/excitation:
  ros__parameters:
    nice: 10
# the live view (foxglove:=true) is niced: it may lose samples, never delay the loop
/**/foxglove_bridge:
  ros__parameters:
    nice: 10
