# generated from uav4pe_environments/env-hooks/20.uav4pe_network.sh.em (sourced by setup.bash, devel and install)

# ROS on loopback unless the user chose an address (either variable): every node listens on 127.0.0.1 only.
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then
  export ROS_IP=127.0.0.1
  export ROS_HOSTNAME=127.0.0.1
fi
# The workspace's ROS core: roscore.xml with a rospy rosout that listens on loopback too (the C++ rosout of
# ros_comm 1.15 listens on all interfaces); roslaunch, roscore and rostest read it from ROS_ETC_DIR.
@[if DEVELSPACE]@
export ROS_ETC_DIR="@(CMAKE_CURRENT_SOURCE_DIR)/ros_etc"
@[else]@
export ROS_ETC_DIR="$CATKIN_ENV_HOOK_WORKSPACE/@(CATKIN_PACKAGE_SHARE_DESTINATION)/ros_etc"
@[end if]@
