"""One emulation-mode mission as a campaign run: a private ROS master on a free port, `emulation.launch` with the
bundled PX4 emulator on a free loopback UDP port, and the navigation's result record back.

Campaign mode runner (`uav4pe_experiments.campaign.ModeSpec` signature): `run_emulation(spec, config, grid_map,
workdir) -> (result dict, event-log path)`. The physics and mission-clock speed comes from the environment
variable UAV4PE_EMULATION_SPEED (default 1, PX4's own pace; the emulator's offboard and link timing stays on the
wall clock at any speed). ROS parameters are 32-bit integers, so seeds are reduced modulo 2**31 (the result's
`seed` field says which one ran).
"""
import json
import os
import pathlib
import signal
import socket
import subprocess
import time
from typing import Any, Dict, Optional, Tuple

SEED_MODULUS = 2 ** 31


class EmulationRunError(RuntimeError):
    """The emulation run did not produce a result; the message carries the end of its log."""


def _free_port(kind=socket.SOCK_STREAM) -> int:
    with socket.socket(socket.AF_INET, kind) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _stop(proc: subprocess.Popen, timeout_s: float = 15.0) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _start_master(env: Dict[str, str], log_path: pathlib.Path) -> Tuple[subprocess.Popen, Dict[str, str]]:
    import rosgraph
    for _attempt in range(5):
        port = _free_port()
        uri = "http://127.0.0.1:%d" % port
        run_env = dict(env, ROS_MASTER_URI=uri, ROS_IP="127.0.0.1")
        run_env.pop("ROS_HOSTNAME", None)
        with open(log_path, "a") as log:
            proc = subprocess.Popen(["roscore", "-p", str(port)], env=run_env, stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True)
        deadline = time.monotonic() + 20.0
        while proc.poll() is None and time.monotonic() < deadline:
            try:
                rosgraph.Master("/uav4pe_emulation_probe", master_uri=uri).getPid()
                return proc, run_env
            except Exception:  # not up yet: any connection error means "try again shortly"
                time.sleep(0.1)
        _stop(proc)
    raise EmulationRunError("could not start a private ROS master (5 attempts); see %s" % log_path)


def run_emulation(spec, config, grid_map, workdir, speed: Optional[float] = None,
                  timeout_factor: float = 3.0) -> Tuple[Dict[str, Any], pathlib.Path]:
    """Fly `spec` (conf text, map, seed, max run time) in emulation mode; returns (result record, event log)."""
    workdir = pathlib.Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    speed = float(os.environ.get("UAV4PE_EMULATION_SPEED", "1")) if speed is None else float(speed)
    if not speed > 0:
        raise EmulationRunError("UAV4PE_EMULATION_SPEED must be > 0, got %r" % speed)
    conf_path = workdir / ("conf%s" % (spec.config_suffix or ".yaml"))
    conf_path.write_text(spec.config_text, encoding="utf-8")
    ros_home = workdir / "ros_home"
    ros_home.mkdir(exist_ok=True)
    log_path = workdir / "emulation.log"
    env = dict(os.environ, ROS_HOME=str(ros_home))
    master, env = _start_master(env, log_path)
    port = _free_port(socket.SOCK_DGRAM)
    seed = int(spec.seed) % SEED_MODULUS
    args = ["roslaunch", "uav4pe_environments", "emulation.launch",
            "fcu_url:=udpin://127.0.0.1:%d" % port, "emulator_url:=udp://127.0.0.1:0@127.0.0.1:%d" % port,
            "conf:=%s" % conf_path, "map:=%s" % getattr(grid_map, "name", spec.map_name), "seed:=%d" % seed,
            "max_run_time:=%s" % float(spec.max_run_time_s), "speed:=%s" % speed, "out:=%s" % workdir,
            "run_name:=run"]
    timeout_s = 60.0 + timeout_factor * float(spec.max_run_time_s) / speed
    try:
        with open(log_path, "a") as log:
            launch = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            launch.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            _stop(launch)
            raise EmulationRunError("emulation run did not finish within %.0f s; log %s" % (timeout_s, log_path))
    finally:
        _stop(master)
    result_path = workdir / "run.result.json"
    if not result_path.is_file():
        tail = log_path.read_text(errors="replace")[-2000:]
        raise EmulationRunError("emulation run wrote no result (roslaunch exit %s); end of %s:\n%s"
                                % (launch.returncode, log_path, tail))
    record = json.loads(result_path.read_text())
    record["type"] = "emulation"
    return record, workdir / "run.events.jsonl"
