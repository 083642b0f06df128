<?xml version="1.0"?>
<package format="3">
  <name>uav4pe_environments</name>
  <version>0.1.0</version>
  <description>UAV4PE environments: the world the UAV flies in, ROS-free where it can be (vocabulary, maps and cell geometry, frames, the vehicle protocol, uavasr-style dynamics and battery, the camera model and renderer, resource lookup) plus the emulator and camera nodes and the rviz view.</description>
  <maintainer email="maintainers@uav4pe.org">UAV4PE maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- cv2 >= 4.7 (ArUco markers drawn by the camera): opencv-python-headless of requirements/runtime.txt -->
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>uav4pe_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
