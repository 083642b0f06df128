"""One ROS simulation-mode mission as a campaign run: a private ROS master on a free port, `simulation.launch`
(planner, navigation and the uavasr-style emulator in lock-step), and the navigation's result record back.

Campaign mode runner (`uav4pe_experiments.campaign.ModeSpec` signature): `run_ros_simulation(spec, config, grid_map,
workdir) -> (result dict, event-log path)`. Target detection is by position (vision off), as in the headless
`sim` mode, so both modes fly the same mission for the same seed; set UAV4PE_ROS_SIM_VISION=1 to run the camera
and the vision node in the loop. Seeds are reduced modulo 2**31 as ROS parameters are 32-bit integers.
"""
import json
import os
import pathlib
import subprocess

from uav4pe_environments.emulation_runner import SEED_MODULUS, _start_master, _stop


class SimulationRunError(RuntimeError):
    """The ROS simulation run did not produce a result; the message carries the end of its log."""


def run_ros_simulation(spec, config, grid_map, workdir, timeout_s=900.0):
    workdir = pathlib.Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    conf_path = workdir / ("%s%s" % (spec.conf, spec.config_suffix or ".yaml"))  # the loader names it by file
    conf_path.write_text(spec.config_text, encoding="utf-8")
    ros_home = workdir / "ros_home"
    ros_home.mkdir(exist_ok=True)
    log_path = workdir / "ros-simulation.log"
    master, env = _start_master(dict(os.environ, ROS_HOME=str(ros_home)), log_path)
    vision = os.environ.get("UAV4PE_ROS_SIM_VISION", "0") not in ("", "0", "false")
    args = ["roslaunch", "uav4pe_environments", "simulation.launch", "conf:=%s" % conf_path,
            "map:=%s" % getattr(grid_map, "name", spec.map_name), "seed:=%d" % (int(spec.seed) % SEED_MODULUS),
            "max_run_time:=%s" % float(spec.max_run_time_s), "out:=%s" % workdir, "run_name:=run",
            "vision:=%s" % ("true" if vision else "false")]
    try:
        with open(log_path, "a") as log:
            launch = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                                      stdin=subprocess.DEVNULL)
        try:
            launch.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            _stop(launch)
            raise SimulationRunError("ROS simulation run did not finish within %.0f s; log %s" % (timeout_s, log_path))
    finally:
        _stop(master)
    result_path = workdir / "run.result.json"
    if not result_path.is_file():
        tail = log_path.read_text(errors="replace")[-2000:]
        raise SimulationRunError("ROS simulation run wrote no result (roslaunch exit %s); end of %s:\n%s"
                                 % (launch.returncode, log_path, tail))
    return json.loads(result_path.read_text()), workdir / "run.events.jsonl"
