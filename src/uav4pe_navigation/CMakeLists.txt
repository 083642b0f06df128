cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_navigation)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS scripts/navigation scripts/record_mission DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The uav4pe-* commands: devel/bin for the source tree, <prefix>/bin in an install space (both on PATH via setup.bash).
catkin_install_python(PROGRAMS scripts/uav4pe-replay DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/mission_conf0.test)
  add_rostest(test/rates.test)
  add_rostest(test/land_over_danger.test)
  add_rostest(test/planner_loss.test)
  add_rostest(test/mission_vision.test)
  add_rostest(test/planner_kill_simulation.test)
  add_rostest(test/planner_kill_emulation.test)
endif()
