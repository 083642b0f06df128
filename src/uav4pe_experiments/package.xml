<?xml version="1.0"?>
<package format="3">
  <name>uav4pe_experiments</name>
  <version>0.1.0</version>
  <description>UAV4PE experiments: the headless mission simulator, mission metrics and logs, campaigns over configurations, maps and repetitions, result extraction to CSV, analysis and configuration search.</description>
  <maintainer email="maintainers@uav4pe.org">UAV4PE maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-pandas</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>uav4pe_msgs</exec_depend>
  <exec_depend>uav4pe_environments</exec_depend>
  <exec_depend>uav4pe_hardware</exec_depend>
  <exec_depend>uav4pe_mission_planner</exec_depend>
  <exec_depend>uav4pe_vision</exec_depend>
  <exec_depend>uav4pe_navigation</exec_depend>
  <test_depend>rostest</test_depend>
</package>
