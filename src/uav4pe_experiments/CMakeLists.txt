cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_experiments)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
endif()

# shipped data: the 2022 reference data (with its run-length table) and the analysis notebook
install(DIRECTORY data notebooks
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
