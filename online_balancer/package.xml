<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>online_balancer</name>
  <version>0.1.0</version>
  <description>The Online Balancer of Nishiwaki et al. 2002 (Figure 6): a ROS-free 1 kHz stabilizer that modifies the leg joint references from the measured sole wrenches, IMU and joints (DCM feedback, ZMP distribution, foot damping, foot force difference and torso attitude control after Kajita et al. IROS 2010 and Caron et al. ICRA 2019).</description>
  <maintainer email="h7-walking@example.com">H7 walking maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>h7_description</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>pinocchio</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
