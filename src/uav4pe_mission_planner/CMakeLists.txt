cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_mission_planner)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS scripts/mission_planner DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config examples DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The uav4pe-* commands: devel/bin for the source tree, <prefix>/bin in an install space (both on PATH via setup.bash).
catkin_install_python(PROGRAMS scripts/uav4pe-config scripts/uav4pe-planner-bench
                      DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
