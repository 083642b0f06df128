cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_environments)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS scripts/camera scripts/emulator scripts/rosout
                      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY maps ros_etc rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
