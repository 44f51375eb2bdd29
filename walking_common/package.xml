<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>walking_common</name>
  <version>0.1.0</version>
  <description>Node plumbing shared by the walking packages: one main() for every node (rclpy init with the package's YAML as defaults, spin, a clean exit on Ctrl-C / SIGTERM, a start-up error as one line and exit code 1), one way to declare and check parameters from dataclasses, stamp and yaw conversions, and the package config lookup.</description>
  <maintainer email="h7-walking@example.com">H7 walking maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
