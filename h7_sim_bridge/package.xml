<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>h7_sim_bridge</name>
  <version>0.1.0</version>
  <description>PyBullet simulation of the H7 behind a small backend interface, and the ROS bridge node publishing clock, joint states, IMU, sole wrenches and the measured ZMP.</description>
  <maintainer email="h7-walking@example.com">H7 walking maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>walking_common</exec_depend>
  <exec_depend>h7_description</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>online_balancer</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>

  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
