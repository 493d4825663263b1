# Real-time scheduling of the 1 kHz hardware-in-the-loop graph (scheduling:=realtime), the
# knobs of ros2_control's controller_manager (thread_priority, cpu_affinity) as parameters:
# the loop's three nodes (plant, controller, coil driver) run SCHED_FIFO, so a busy
# recorder or another process cannot delay a tick; the recorder and the excitation, which
# stream ahead and may lag, are niced. Needs CAP_SYS_NICE (root, or an rtprio limit in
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
/**/recorder:
  ros__parameters:
    nice: 10
/**/excitation:
  ros__parameters:
    nice: 10
