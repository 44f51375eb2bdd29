<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>h7_description</name>
  <version>0.1.0</version>
  <description>The H7 humanoid description: URDF built from the EusLisp model, joint names, groups, limits, reset pose and loaders for Pinocchio and PyBullet.</description>
  <maintainer email="h7-walking@example.com">H7 walking maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <exec_depend>pinocchio</exec_depend>
  <exec_depend>python3-pybullet-pip</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
