"""One mission as a campaign run through roslaunch: a private ROS master on a free port, a mode's launch file, and
the navigation's result record back. Used by the ros-sim (`sim_runner`) and emulation (`emulation_runner`) modes.

ROS parameters are 32-bit integers, so seeds are reduced modulo 2**31 (campaign seeds already fit; the result's
`seed` field says which one ran).
"""
import json
import os
import pathlib
import signal
import socket
import subprocess
import time
from typing import Any, Dict, Iterable, Tuple

from uav4pe_environments.processes import stop_group

SEED_MODULUS = 2 ** 31


class LaunchRunError(RuntimeError):
    """The run did not produce a result; the message carries the end of its log."""


def free_port(kind=socket.SOCK_STREAM) -> int:
    with socket.socket(socket.AF_INET, kind) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def stop(proc: subprocess.Popen, timeout_s: float = 15.0) -> None:
    """SIGINT to the process group (roslaunch shuts its nodes down), SIGKILL if it does not end in time."""
    stop_group(proc, signal.SIGINT, timeout_s)


def start_master(env: Dict[str, str], log_path: pathlib.Path) -> Tuple[subprocess.Popen, Dict[str, str]]:
    """roscore on a free port; returns it and the environment that points at it."""
    import rosgraph
    for _attempt in range(5):
        port = free_port()
        uri = "http://127.0.0.1:%d" % port
        run_env = dict(env, ROS_MASTER_URI=uri, ROS_IP="127.0.0.1")
        run_env.pop("ROS_HOSTNAME", None)
        with open(log_path, "a") as log:
            proc = subprocess.Popen(["roscore", "-p", str(port)], env=run_env, stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True)
        deadline = time.monotonic() + 20.0
        while proc.poll() is None and time.monotonic() < deadline:
            try:
                rosgraph.Master("/uav4pe_run_probe", master_uri=uri).getPid()
                return proc, run_env
            except Exception:  # not up yet: any connection error means "try again shortly"
                time.sleep(0.1)
        stop(proc)
    raise LaunchRunError("could not start a private ROS master (5 attempts); see %s" % log_path)


def run_launch(spec, grid_map, workdir, launch_file: str, extra_args: Iterable[str] = (), timeout_s: float = 900.0,
               label: str = "run") -> Tuple[Dict[str, Any], pathlib.Path]:
    """Run `launch_file` of uav4pe_navigation for `spec` (conf text, map, seed, max run time, navigation settings,
    vision) in `workdir`; returns (result record, event-log path). A user's map or navigation file travels in the
    spec as text and is written into `workdir` for the launch."""
    workdir = pathlib.Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    conf_path = workdir / ("%s%s" % (spec.conf, spec.config_suffix or ".yaml"))  # the loader names it by file
    conf_path.write_text(spec.config_text, encoding="utf-8")
    map_arg = getattr(grid_map, "name", spec.map_name)
    if getattr(spec, "map_text", ""):  # a user's own map: its file as the campaign copied it
        map_path = workdir / ("%s.map" % spec.map_name)
        map_path.write_text(spec.map_text, encoding="utf-8")
        map_arg = str(map_path)
    ros_home = workdir / "ros_home"
    ros_home.mkdir(exist_ok=True)
    log_path = workdir / ("%s.log" % label)
    master, env = start_master(dict(os.environ, ROS_HOME=str(ros_home)), log_path)
    args = ["roslaunch", "uav4pe_navigation", launch_file, "conf:=%s" % conf_path,
            "map:=%s" % map_arg, "seed:=%d" % (int(spec.seed) % SEED_MODULUS),
            "max_run_time:=%s" % float(spec.max_run_time_s), "out:=%s" % workdir, "run_name:=run",
            "vision:=%s" % ("true" if getattr(spec, "vision", False) else "false")]
    if getattr(spec, "navigation_text", ""):  # the campaign's navigation settings, as the Exp folder's copy
        nav_path = workdir / "navigation-settings.yaml"
        nav_path.write_text(spec.navigation_text, encoding="utf-8")
        args.append("navigation:=%s" % nav_path)
    args += list(extra_args)
    try:
        with open(log_path, "a") as log:
            launch = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                                      stdin=subprocess.DEVNULL)
        try:
            launch.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            stop(launch)
            raise LaunchRunError("%s did not finish within %.0f s; log %s" % (label, timeout_s, log_path))
    finally:
        stop(master)
    result_path = workdir / "run.result.json"
    if not result_path.is_file():
        tail = log_path.read_text(errors="replace")[-2000:]
        raise LaunchRunError("%s wrote no result (roslaunch exit %s); end of %s:\n%s"
                             % (label, launch.returncode, log_path, tail))
    record = json.loads(result_path.read_text())
    check_flown(record, label, log_path)
    return record, workdir / "run.events.jsonl"


def check_flown(record: Dict[str, Any], label: str, log_path) -> None:
    """A run whose vehicle refused to fly (OFFBOARD or arming refused, link lost) is no data point: it fails, so
    that the campaign reports it and ``--resume`` runs it again. A planner that chose not to fly is data."""
    reason = record.get("notFlownReason")
    if reason and not reason.startswith("the planner never commanded"):
        raise LaunchRunError("%s did not fly: %s; log %s" % (label, reason, log_path))
