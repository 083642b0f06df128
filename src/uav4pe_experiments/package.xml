<?xml version="1.0"?>
<package format="3">
  <name>uav4pe_experiments</name>
  <version>0.1.0</version>
  <description>UAV4PE experiments: the headless mission simulator, mission metrics and logs, campaigns over configurations, maps and repetitions, result extraction to CSV, analysis and configuration search.</description>
  <maintainer email="maintainers@uav4pe.org">UAV4PE maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <!-- campaigns on a Dask cluster, figures, the configuration search, progress bars: requirements/experiments.txt -->
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-nbclient</exec_depend>
  <exec_depend>python3-nbformat</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-optuna</exec_depend>
  <exec_depend>python3-pandas</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- the ros-sim and emulation campaign modes: a private master and roslaunch -->
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>uav4pe_environments</exec_depend>
  <exec_depend>uav4pe_hardware</exec_depend>
  <exec_depend>uav4pe_mission_planner</exec_depend>
  <exec_depend>uav4pe_vision</exec_depend>
  <exec_depend>uav4pe_navigation</exec_depend>
  <test_depend>python3-psutil</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
