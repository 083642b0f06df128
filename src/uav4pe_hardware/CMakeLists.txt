cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_hardware)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
endif()
