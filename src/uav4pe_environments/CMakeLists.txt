cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_environments)

find_package(catkin REQUIRED)
catkin_python_setup()
# ROS on loopback by default and the workspace's ROS core (ros_etc/roscore.xml): see the hook
catkin_add_env_hooks(20.uav4pe_network SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/env-hooks)
catkin_package()

catkin_install_python(PROGRAMS scripts/camera scripts/emulator scripts/rosout scripts/rviz_view
                      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY maps ros_etc rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The uav4pe-* commands: devel/bin for the source tree, <prefix>/bin in an install space (both on PATH via setup.bash).
catkin_install_python(PROGRAMS scripts/uav4pe-gazebo-world DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
