# Top-level CMakeLists.txt of the UAV4PE catkin workspace (the repository root is the workspace; this is its
# source space). Committed as a real file so that a fresh clone builds without catkin having to create a link.
# catkin itself comes from Debian's `catkin` package (/usr/share/catkin), so it is found with find_package.
cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_workspace)

set(CATKIN_TOPLEVEL TRUE)
set(CATKIN_TOPLEVEL_FIND_PACKAGE TRUE)
find_package(catkin REQUIRED NO_POLICY_SCOPE)
unset(CATKIN_TOPLEVEL_FIND_PACKAGE)

# Configure every package under src/ in dependency order.
catkin_workspace()
