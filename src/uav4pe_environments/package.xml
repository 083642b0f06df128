<?xml version="1.0"?>
<package format="3">
  <name>uav4pe_environments</name>
  <version>0.1.0</version>
  <description>UAV4PE environments: the four published maps, the uavasr-style emulator dynamics and battery, the downward camera renderer, the PX4-behaving MAVLink vehicle emulator and the launch files of the simulation, emulation and real modes.</description>
  <maintainer email="maintainers@uav4pe.org">UAV4PE maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>uav4pe_msgs</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>uav4pe_mission_planner</exec_depend>
  <exec_depend>uav4pe_navigation</exec_depend>
  <exec_depend>uav4pe_vision</exec_depend>
  <exec_depend>uav4pe_hardware</exec_depend>
  <test_depend>rostest</test_depend>
</package>
