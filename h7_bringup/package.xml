<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>h7_bringup</name>
  <version>0.1.0</version>
  <description>Bring-up of the H7 walking system: the launcher of its nodes as processes with their YAMLs on a private domain (the stand-in for ros2 launch on a PyPI install), the walking demo (scenarios, monitor node, metrics, reports), the multi-host setup (network namespaces, the lossy link, the Fast DDS profiles) and the bag video.</description>
  <maintainer email="h7-walking@example.com">H7 walking maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>walking_common</exec_depend>
  <exec_depend>h7_description</exec_depend>
  <exec_depend>h7_sim_bridge</exec_depend>
  <exec_depend>footprint_planner</exec_depend>
  <exec_depend>pattern_generator</exec_depend>
  <exec_depend>trajectory_manager</exec_depend>
  <exec_depend>h7_viewer</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <!-- launch/walking.launch.py, on full installs (not on PyPI) -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
