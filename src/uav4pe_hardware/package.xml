<?xml version="1.0"?>
<package format="3">
  <name>uav4pe_hardware</name>
  <version>0.1.0</version>
  <description>UAV4PE hardware: the reference UAV as data (frame, autopilot, companion computer, camera, battery), the PX4 parameters for offboard flight with motion capture, and the preflight check.</description>
  <maintainer email="maintainers@uav4pe.org">UAV4PE maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- pymavlink is not in Debian: requirements/runtime.txt pins it -->
  <exec_depend>python3-pymavlink</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>uav4pe_msgs</exec_depend>
  <exec_depend>uav4pe_environments</exec_depend>
  <!-- the standard clients of the interoperability tests (requirements/development.in): MAVSDK is imported, MAVProxy run -->
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-mavsdk-pip</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
