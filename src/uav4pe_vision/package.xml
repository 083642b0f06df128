<?xml version="1.0"?>
<package format="3">
  <name>uav4pe_vision</name>
  <version>0.1.0</version>
  <description>UAV4PE vision: the surface type under the UAV and ArUco marker detection on camera images, and the vision node that publishes them for the navigation.</description>
  <maintainer email="maintainers@uav4pe.org">UAV4PE maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- cv2 >= 4.7 (cv2.aruco.ArucoDetector): opencv-python-headless of requirements/runtime.txt -->
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>uav4pe_msgs</exec_depend>
  <exec_depend>uav4pe_environments</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
