# Simulated coil driver (mreseat/nodes/coil_driver_node.py). A real driver replaces it.
/**:
  ros__parameters:
    model: ideal               # ideal (thesis: the command at once) | lag (L/R lag + slew)
    time_constant_s: 0.02      # lag model: L/R [s] (an assumption; the thesis gives no L)
    slew_rate_a_per_s: 200.0   # lag model: |dI/dt| limit [A/s]
    max_current_a: 2.0         # coil safe range 0..2 A
    rate_hz: 1000.0
    time_mode: lockstep
    diagnostics_period_s: 1.0
