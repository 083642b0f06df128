cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_hardware)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS scripts/camera_mount scripts/free_mavlink_link scripts/mavlink_bridge scripts/px4_emulator DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The uav4pe-* commands: devel/bin for the source tree, <prefix>/bin in an install space (both on PATH via setup.bash).
catkin_install_python(PROGRAMS scripts/uav4pe-preflight scripts/uav4pe-px4-emulator
                      DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
