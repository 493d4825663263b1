# A thesis scenario (section 5.6) as a node graph: floor excitation -> plant -> controller ->
# coil driver -> plant, every topic recorded to an MCAP bag.
#
#   mreseat launch scenario.launch.yaml profile:=bump controller:=skyhook
#   ros2 launch mreseat scenario.launch.yaml profile:=bump controller:=skyhook
#
# use_sim_coil:=false drops the simulated coil driver (the mock_components pattern): the
# controller's command and the plant's measured current are remapped to
# coil_command_topic / coil_current_topic, where a real driver listens and publishes
# (std_msgs/Float64, amperes), and the driver's declared current limit (latched
# std_msgs/Float64, amperes; read by the controller, the plant and the recorder) to
# coil_current_limit_topic. Nothing else changes.
launch:
- arg: {name: source, default: synthetic, description: "synthetic | bag"}
- arg: {name: profile, default: bell412-noise, description: "bell412 | noise | bell412-noise | bump | sweep"}
- arg: {name: seed, default: "0"}
- arg: {name: duration_s, default: "10.0", description: "0 with source:=bag = whole record"}
- arg: {name: bag_path, default: "", description: "floor record to replay (source:=bag)"}
- arg: {name: bag_topic, default: floor/trajectory, description: "topic of the floor signal"}
- arg: {name: bag_field, default: accel.linear.z, description: "field of the floor acceleration"}
- arg: {name: playback_rate, default: "1.0"}
- arg: {name: start_offset_s, default: "0.0"}
- arg: {name: loop, default: "false"}
- arg: {name: controller, default: psofnn, description: "passive | skyhook | psofnn | ..."}
- arg: {name: controller_options, default: "{}", description: "YAML mapping of controller options"}
- arg: {name: parameters_file, default: "", description: "trained PSO-FNN JSON ('' = packaged)"}
- arg: {name: rate_hz, default: "1000.0"}
- arg: {name: time_mode, default: lockstep, description: "lockstep | realtime"}
- arg: {name: realtime_pacing, default: thread, description: "real time: thread | timer | busy (plant.yaml)"}
- arg: {name: use_sim_coil, default: "true", description: "false = a real coil driver"}
- arg: {name: coil_model, default: ideal, description: "simulated coil: ideal | lag"}
- arg: {name: coil_command_topic, default: coil/current_cmd}
- arg: {name: coil_current_topic, default: coil/current}
- arg: {name: coil_current_limit_topic, default: coil/current_limit, description: "the driver's declared limit (latched)"}
- arg: {name: publish_sensor_topics, default: "true", description: "floor/seat/head accel every step"}
- arg: {name: command_timeout_s, default: "2.0"}
- arg: {name: prewarm_levels, default: "false", description: "true for real time (see plant.yaml)"}
- arg: {name: summary_path, default: "", description: "plant writes a JSON run summary here"}
- arg: {name: scheduling, default: default, description: "default | realtime (SCHED_FIFO loop, niced recorder: config/scheduling_realtime.yaml)"}
- arg: {name: record, default: "true"}
- arg: {name: bag_dir, default: bags}
- arg: {name: bag_name, default: ""}
- arg: {name: foxglove, default: "false", description: "true = live view: Foxglove WebSocket on ws://localhost:<foxglove_port> (docs/node_graph.md)"}
- arg: {name: foxglove_port, default: "8765"}
- let: {name: config, value: "$(find-pkg-share mreseat)/config"}

- node:
    pkg: mreseat
    exec: excitation
    name: excitation
    param:
    - from: $(var config)/excitation.yaml
    - from: $(var config)/scheduling_$(var scheduling).yaml
    - {name: source, value: $(var source)}
    - {name: profile, value: $(var profile)}
    - {name: duration_s, value: $(var duration_s)}
    - {name: seed, value: $(var seed)}
    - {name: bag_path, value: "'$(var bag_path)'"}
    - {name: bag_topic, value: $(var bag_topic)}
    - {name: bag_field, value: $(var bag_field)}
    - {name: playback_rate, value: $(var playback_rate)}
    - {name: start_offset_s, value: $(var start_offset_s)}
    - {name: loop, value: $(var loop)}
    - {name: rate_hz, value: $(var rate_hz)}
    - {name: time_mode, value: $(var time_mode)}

- node:
    pkg: mreseat
    exec: plant
    name: plant
    on_exit: shutdown
    param:
    - from: $(var config)/plant.yaml
    - from: $(var config)/scheduling_$(var scheduling).yaml
    - {name: rate_hz, value: $(var rate_hz)}
    - {name: duration_s, value: $(var duration_s)}  # the run's length: its progress and ETA
    - {name: time_mode, value: $(var time_mode)}
    - {name: realtime_pacing, value: $(var realtime_pacing)}
    - {name: wait_for_recorder, value: $(var record)}
    - {name: publish_sensor_topics, value: $(var publish_sensor_topics)}
    - {name: command_timeout_s, value: $(var command_timeout_s)}
    - {name: prewarm_levels, value: $(var prewarm_levels)}
    - {name: summary_path, value: "'$(var summary_path)'"}
    remap:
    - {from: coil/current, to: $(var coil_current_topic)}
    - {from: coil/current_cmd, to: $(var coil_command_topic)}  # real time: its command monitor
    - {from: coil/current_limit, to: $(var coil_current_limit_topic)}

- node:
    pkg: mreseat
    exec: controller
    name: controller
    param:
    - from: $(var config)/controller_psofnn.yaml
    - from: $(var config)/scheduling_$(var scheduling).yaml
    - {name: controller, value: $(var controller)}
    - {name: options, value: "'$(var controller_options)'"}
    - {name: parameters_file, value: "'$(var parameters_file)'"}
    - {name: rate_hz, value: $(var rate_hz)}
    - {name: time_mode, value: $(var time_mode)}
    remap:
    - {from: coil/current_cmd, to: $(var coil_command_topic)}
    - {from: coil/current_limit, to: $(var coil_current_limit_topic)}

- node:
    if: $(var use_sim_coil)
    pkg: mreseat
    exec: coil_driver
    name: coil_driver
    param:
    - from: $(var config)/coil_driver.yaml
    - from: $(var config)/scheduling_$(var scheduling).yaml
    - {name: model, value: $(var coil_model)}
    - {name: rate_hz, value: $(var rate_hz)}
    remap:
    - {from: coil/current_cmd, to: $(var coil_command_topic)}
    - {from: coil/current, to: $(var coil_current_topic)}
    - {from: coil/current_limit, to: $(var coil_current_limit_topic)}

- node:
    if: $(var record)
    pkg: mreseat
    exec: recorder
    name: recorder
    param:
    - from: $(var config)/recorder.yaml
    - from: $(var config)/scheduling_$(var scheduling).yaml
    - {name: output_dir, value: $(var bag_dir)}
    - {name: bag_name, value: "'$(var bag_name)'"}
    - {name: rate_hz, value: $(var rate_hz)}
    remap:
    - {from: coil/current_cmd, to: $(var coil_command_topic)}
    - {from: coil/current, to: $(var coil_current_topic)}
    - {from: coil/current_limit, to: $(var coil_current_limit_topic)}

- node:
    if: $(var foxglove)
    pkg: mreseat
    exec: foxglove_bridge
    name: foxglove_bridge
    param:
    - from: $(var config)/foxglove_bridge.yaml
    - from: $(var config)/scheduling_$(var scheduling).yaml
    - {name: port, value: $(var foxglove_port)}
    - {name: rate_hz, value: $(var rate_hz)}
    remap:
    - {from: coil/current_cmd, to: $(var coil_command_topic)}
    - {from: coil/current, to: $(var coil_current_topic)}
    - {from: coil/current_limit, to: $(var coil_current_limit_topic)}
