# Hardware in the loop: the graph without the simulated coil driver, in real time (1 kHz wall
# clock). The real driver subscribes to std_msgs/Float64 on driver_command_topic (the
# commanded current, A, 0..2) and publishes std_msgs/Float64 on driver_current_topic (the
# measured coil current, A, mean over the last control interval), and declares its current
# limit once on driver_current_limit_topic (std_msgs/Float64, A; reliable, transient_local,
# depth 1: latched). Only remaps change:
#   controller, recorder, plant's command monitor  coil/current_cmd   -> driver_command_topic
#   plant, recorder                                coil/current       -> driver_current_topic
#   controller, plant, recorder                    coil/current_limit -> driver_current_limit_topic
#
# Start the driver itself separately (its own launch file or process).
#
#   mreseat launch hil.launch.yaml driver_command_topic:=/mre_driver/setpoint_a \
#       driver_current_topic:=/mre_driver/current_a \
#       driver_current_limit_topic:=/mre_driver/current_limit_a prewarm_levels:=true
#
# The real-time arguments are those of scenario.launch.yaml: time_mode, realtime_pacing,
# scheduling, prewarm_levels (true: no plant level is discretised inside the loop, no setpoint
# gaps; costs start-up time), rate_hz.
# Lowest latency (one CPU kept busy): --single-process realtime_pacing:=busy
launch:
- arg: {name: driver_command_topic, default: /coil_driver/current_setpoint}
- arg: {name: driver_current_topic, default: /coil_driver/current_measured}
- arg: {name: driver_current_limit_topic, default: /coil_driver/current_limit}
- arg: {name: time_mode, default: realtime, description: "realtime | lockstep"}
- arg: {name: realtime_pacing, default: thread, description: "thread | busy (one process) | timer"}
- arg: {name: scheduling, default: default, description: "default | realtime | pinned (config/scheduling_*.yaml)"}
- arg: {name: prewarm_levels, default: "false", description: "true for real time (see plant.yaml)"}
- arg: {name: rate_hz, default: "1000.0"}
- arg: {name: profile, default: bell412-noise}
- arg: {name: duration_s, default: "60.0"}
- arg: {name: controller, default: psofnn}
- arg: {name: command_timeout_s, default: "2.0"}
- arg: {name: record, default: "true"}
- arg: {name: bag_dir, default: bags}
- arg: {name: bag_name, default: ""}
- arg: {name: foxglove, default: "false", description: "true = live view in Foxglove (ws://localhost:8765)"}
- arg: {name: foxglove_port, default: "8765"}
- arg: {name: summary_path, default: ""}
- include:
    file: $(find-pkg-share mreseat)/launch/scenario.launch.yaml
    arg:
    - {name: use_sim_coil, value: "false"}
    - {name: coil_command_topic, value: $(var driver_command_topic)}
    - {name: coil_current_topic, value: $(var driver_current_topic)}
    - {name: coil_current_limit_topic, value: $(var driver_current_limit_topic)}
    - {name: time_mode, value: $(var time_mode)}
    - {name: realtime_pacing, value: $(var realtime_pacing)}
    - {name: scheduling, value: $(var scheduling)}
    - {name: prewarm_levels, value: $(var prewarm_levels)}
    - {name: rate_hz, value: $(var rate_hz)}
    - {name: profile, value: $(var profile)}
    - {name: duration_s, value: $(var duration_s)}
    - {name: controller, value: $(var controller)}
    - {name: command_timeout_s, value: $(var command_timeout_s)}
    - {name: record, value: $(var record)}
    - {name: bag_dir, value: $(var bag_dir)}
    - {name: bag_name, value: $(var bag_name)}
    - {name: foxglove, value: $(var foxglove)}
    - {name: foxglove_port, value: $(var foxglove_port)}
    - {name: summary_path, value: $(var summary_path)}
