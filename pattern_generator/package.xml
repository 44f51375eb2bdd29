<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pattern_generator</name>
  <version>0.1.0</version>
  <description>Walking pattern generator that follows the desired ZMP on the full H7 multibody model, 3-step trajectories connected online, validated before they run.</description>
  <maintainer email="h7-walking@example.com">H7 walking maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>walking_common</exec_depend>
  <exec_depend>h7_description</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>

  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>python3-fcl-pip</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
