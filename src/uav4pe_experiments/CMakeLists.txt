cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_experiments)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

# The uav4pe-* commands: devel/bin for the source tree, <prefix>/bin in an install space (both on PATH via setup.bash).
catkin_install_python(PROGRAMS scripts/uav4pe-sim scripts/uav4pe-experiments scripts/uav4pe-mission
                      DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
# The 2022 reference data (result CSVs, original configurations and maps, run lengths) and the analysis notebook:
# package data, see paths.py and notebook.py.
install(DIRECTORY data notebooks DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
