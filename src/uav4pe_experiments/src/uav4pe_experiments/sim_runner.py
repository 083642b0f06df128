"""One ROS simulation-mode mission as a campaign run: `simulation.launch` (planner, navigation and the uavasr-style
emulator in lock-step) on a private master (`launch_runner`).

Campaign mode runner (`uav4pe_experiments.campaign.ModeSpec` signature): `run_ros_simulation(spec, config, grid_map,
workdir) -> (result dict, event-log path)`. The campaign's `vision` setting (`run --vision`) chooses whether the
camera and the vision node find the target; without it, as in the headless `sim` mode, reaching the target cell
finds it, so both modes fly the same mission for the same seed.
"""
from uav4pe_experiments.launch_runner import run_launch


def run_ros_simulation(spec, config, grid_map, workdir, timeout_s=900.0):
    return run_launch(spec, grid_map, workdir, "simulation.launch", timeout_s=timeout_s, label="ros-simulation")
