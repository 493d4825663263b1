# The default graph of `make demo`: Bell-412 harmonics + noise, PSO-FNN, simulated coil
# driver, lock-step simulated time, recorded to bags/.
launch:
- arg: {name: controller, default: psofnn}
- arg: {name: duration_s, default: "10.0"}
- arg: {name: bag_dir, default: bags}
- arg: {name: bag_name, default: ""}
- arg: {name: foxglove, default: "false", description: "true = live view in Foxglove (ws://localhost:8765)"}
- arg: {name: foxglove_port, default: "8765"}
- include:
    file: $(find-pkg-share mreseat)/launch/scenario.launch.yaml
    arg:
    - {name: profile, value: bell412-noise}
    - {name: controller, value: $(var controller)}
    - {name: duration_s, value: $(var duration_s)}
    - {name: bag_dir, value: $(var bag_dir)}
    - {name: bag_name, value: $(var bag_name)}
    - {name: foxglove, value: $(var foxglove)}
    - {name: foxglove_port, value: $(var foxglove_port)}
