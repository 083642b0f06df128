<?xml version="1.0"?>
<package format="3">
  <name>uav4pe_navigation</name>
  <version>0.1.0</version>
  <description>UAV4PE navigation: the exploration grid, the exploration strategy, action execution, the safety monitor and failsafes, the vehicle interface (emulator or PX4 over MAVLink) and the navigation node.</description>
  <maintainer email="maintainers@uav4pe.org">UAV4PE maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>uav4pe_msgs</exec_depend>
  <exec_depend>uav4pe_environments</exec_depend>
  <exec_depend>uav4pe_hardware</exec_depend>
  <exec_depend>uav4pe_mission_planner</exec_depend>
  <exec_depend>uav4pe_vision</exec_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-rospkg</test_depend>
  <test_depend>rosbash</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>rosnode</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>tf2_ros</test_depend>
  <test_depend>tf2_tools</test_depend>
</package>
