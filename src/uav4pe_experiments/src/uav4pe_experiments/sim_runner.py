"""One ROS simulation-mode mission as a campaign run: `simulation.launch` (planner, navigation and the uavasr-style
emulator in lock-step) on a private master (`launch_runner`).

Campaign mode runner (`uav4pe_experiments.campaign.ModeSpec` signature): `run_ros_simulation(spec, config, grid_map,
workdir) -> (result dict, event-log path)`. Target detection is by position (vision off), as in the headless
`sim` mode, so both modes fly the same mission for the same seed; set UAV4PE_ROS_SIM_VISION=1 to run the camera
and the vision node in the loop.
"""
import os

from uav4pe_experiments.launch_runner import run_launch


def run_ros_simulation(spec, config, grid_map, workdir, timeout_s=900.0):
    vision = os.environ.get("UAV4PE_ROS_SIM_VISION", "0") not in ("", "0", "false")
    return run_launch(spec, grid_map, workdir, "simulation.launch", ["vision:=%s" % ("true" if vision else "false")],
                      timeout_s=timeout_s, label="ros-simulation")
