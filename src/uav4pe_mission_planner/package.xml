<?xml version="1.0"?>
<package format="3">
  <name>uav4pe_mission_planner</name>
  <version>0.1.0</version>
  <description>The UAV4PE mission planner: the POMDP formulation of the planetary-exploration mission, the published configurations, an online POMCP solver with belief updaters, and the ROS node that publishes one action per planning period.</description>
  <maintainer email="maintainers@uav4pe.org">UAV4PE maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <!-- numba >= 0.61 (the compiled POMCP kernel): requirements/runtime.txt -->
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>uav4pe_msgs</exec_depend>
  <exec_depend>uav4pe_environments</exec_depend>
  <!-- pomdp-py, the benchmark's and the cross-check tests' reference, is optional (requirements/development.txt) -->
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
