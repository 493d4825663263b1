# Foxglove bridge node (mreseat/nodes/foxglove_bridge_node.py): the live view, foxglove:=true.
/**:
  ros__parameters:
    host: 127.0.0.1            # this host only (0.0.0.0 opens the port to the network)
    port: 8765                 # Foxglove's default; the launch argument foxglove_port sets it
    watch_all: false           # read a topic from DDS only while a Foxglove client watches it
    queue_size: 2000           # messages waiting to be sent; the oldest dropped (counted) beyond
    diagnostics_period_s: 1.0
