# Replay a recorded floor through the graph: any rosbag2 directory (MCAP or sqlite3) or bare
# .mcap file. A bag recorded by this graph replays its floor/trajectory exactly; other bags
# give an acceleration field that is integrated without drift (0.5 Hz high-pass).
#
#   mreseat launch replay.launch.yaml bag_path:=bags/flight_42 \
#       bag_topic:=/imu/floor bag_field:=linear_acceleration.z controller:=skyhook
launch:
- arg: {name: bag_path}
- arg: {name: bag_topic, default: floor/trajectory}
- arg: {name: bag_field, default: accelerations}
- arg: {name: duration_s, default: "0.0", description: "0 = the whole record"}
- arg: {name: playback_rate, default: "1.0"}
- arg: {name: start_offset_s, default: "0.0"}
- arg: {name: loop, default: "false"}
- arg: {name: controller, default: psofnn}
- arg: {name: time_mode, default: lockstep}
- arg: {name: bag_dir, default: bags}
- arg: {name: bag_name, default: ""}
- arg: {name: foxglove, default: "false", description: "true = live view in Foxglove (ws://localhost:8765)"}
- arg: {name: foxglove_port, default: "8765"}
- arg: {name: summary_path, default: ""}
- include:
    file: $(find-pkg-share mreseat)/launch/scenario.launch.yaml
    arg:
    - {name: source, value: bag}
    - {name: bag_path, value: $(var bag_path)}
    - {name: bag_topic, value: $(var bag_topic)}
    - {name: bag_field, value: $(var bag_field)}
    - {name: duration_s, value: $(var duration_s)}
    - {name: playback_rate, value: $(var playback_rate)}
    - {name: start_offset_s, value: $(var start_offset_s)}
    - {name: loop, value: $(var loop)}
    - {name: controller, value: $(var controller)}
    - {name: time_mode, value: $(var time_mode)}
    - {name: bag_dir, value: $(var bag_dir)}
    - {name: bag_name, value: $(var bag_name)}
    - {name: foxglove, value: $(var foxglove)}
    - {name: foxglove_port, value: $(var foxglove_port)}
    - {name: summary_path, value: $(var summary_path)}
