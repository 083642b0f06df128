<?xml version="1.0"?>
<package format="3">
  <name>uav4pe_msgs</name>
  <version>0.1.0</version>
  <description>UAV4PE messages: the mission state published by the navigation, the planner's actions with their
    planning information, the exploration map, and the vision observations. Every field documents its meaning
    and unit.</description>
  <maintainer email="maintainers@uav4pe.org">UAV4PE maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
