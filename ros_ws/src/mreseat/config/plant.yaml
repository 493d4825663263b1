# Plant node (mreseat/nodes/plant_node.py): the 6-DOF human/seat/MRE simulation.
/**:
  ros__parameters:
    rate_hz: 1000.0            # plant step rate [Hz] (thesis section 5.4: 1 kHz)
    time_mode: lockstep        # lockstep (simulated time, waits for the command) | realtime
    duration_s: 0.0            # 0 = until the floor record ends
    discretisation: foh        # foh | zoh | euler (thesis Eq. 5-14)
    mre_frequency: fixed       # fixed | online
    mre_freq_hz: 10.0          # MRE evaluation frequency [Hz]
    initial_state: floor       # floor | rest
    current_resolution_a: 0.001  # current quantum of the cached plant levels [A]
    prewarm_levels: false      # true for real time: every level discretised before the run
    initial_current_a: 0.0     # coil current at t = 0 [A]
    command_timeout_s: 2.0     # lock-step: no reply for this wall time [s] ends the run, naming the silent node
    publish_clock: true        # /clock in lock-step mode
    clock_period_steps: 10     # /clock every 10 steps (100 Hz simulated time)
    publish_sensor_topics: true   # floor/accel, seat/accel, head/accel every step (what a viewer plots)
    wait_for_recorder: false
    diagnostics_period_s: 1.0
