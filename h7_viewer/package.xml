<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>h7_viewer</name>
  <version>0.1.0</version>
  <description>Live views of the walking H7: a Foxglove WebSocket server (tf, robot description, markers and the walking topics) and a meshcat browser view.</description>
  <maintainer email="h7-walking@example.com">H7 walking maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>walking_common</exec_depend>
  <exec_depend>h7_description</exec_depend>
  <exec_depend>trajectory_manager</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-websockets</exec_depend>
  <!-- PyPI only (requirements/requirements.txt): foxglove-sdk, meshcat, mcap-ros2-support -->

  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <exec_depend>python3-mcap-ros2-pip</exec_depend>
  <exec_depend>python3-meshcat-pip</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pil</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
