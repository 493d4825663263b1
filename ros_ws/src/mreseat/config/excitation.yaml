# Excitation node (mreseat/nodes/excitation_node.py).
/**:
  ros__parameters:
    source: synthetic          # synthetic | bag
    profile: bell412-noise     # bell412 | noise | bell412-noise | bump | sweep
    duration_s: 10.0
    rate_hz: 1000.0
    seed: 0
    chunk_size: 50             # samples per floor/trajectory message
    lookahead_s: 0.2           # streamed this far ahead of the plant [s]
    time_mode: lockstep
    diagnostics_period_s: 1.0
