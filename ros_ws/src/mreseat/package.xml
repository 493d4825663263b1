<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mreseat</name>
  <version>0.1.0</version>
  <description>
    MRE semi-active helicopter seat suspension: plant, simulated coil driver, excitation and
    bag replay, controllers (passive, skyhook, PSO-FNN) and an MCAP recorder as a ROS 2 node
    graph for simulation and hardware-in-the-loop work. The Python packages are symlinks to
    the ROS-free libraries of the repository root.
  </description>
  <maintainer email="mreseat@example.org">mreseat developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- rosbags, mcap and mcap-ros2-support have no rosdep keys: pip install them
       (see the Dockerfile). -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
