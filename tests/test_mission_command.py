"""The documented way to run a mode exits non-zero when the mission did not complete. Plain roslaunch exits 0
whatever happens, so the README gives `./uav4pe mission MODE ARG:=VALUE ...` (uav4pe_experiments.mission_cli):
arguments checked before anything starts (exit 2), a mission that never flew or lost its planner (exit 3), no
result (exit 1), a mission that ran its course (exit 0). And plain roslaunch with an `out:=` that cannot be
written stops before anything flies, naming it."""
import json
import os
import pathlib
import subprocess

import pytest

from conftest import free_port

ROOT = pathlib.Path(__file__).resolve().parents[1]
COMMAND = [str(ROOT / "uav4pe"), "mission"]


def _free_udp_port():
    import socket
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _env(tmp_path):
    return dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % free_port(), ROS_HOME=str(tmp_path / "home"))


def _run(args, tmp_path, timeout=300):
    return subprocess.run(COMMAND + args, cwd=ROOT, env=_env(tmp_path), capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL)


@pytest.mark.parametrize("args, message", [
    (["simulation", "out:=AFILE"], "out:=AFILE: is a file, expected a folder"),
    (["simulation", "map:=map-99"], "unknown map 'map-99'"),
    (["simulation", "conf:=conf99"], "conf99.yaml: no such configuration file"),
    (["simulation", "seed:=-5"], "seed:=-5 is out of range"),
    (["simulation", "max_run_time:=inf"], "max_run_time:=inf is out of range"),
    (["simulation", "colour:=red"], "unknown argument 'colour' for simulation.launch"),
    (["emulation", "speed:=0"], "speed:=0 is out of range"),
    (["simulation", "vision:=maybe"], "vision:=maybe must be true or false"),
    (["hovering"], "unknown mode 'hovering'"),
])
def test_bad_arguments_exit_2_before_anything_starts(tmp_path, args, message):
    afile = tmp_path / "afile"
    afile.write_text("x")
    args = [a.replace("AFILE", str(afile)) for a in args]
    message = message.replace("AFILE", str(afile))
    result = _run(args, tmp_path, timeout=120)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and lines == ["uav4pe-mission: error: " + lines[0].split("error: ", 1)[1]]
    assert message in lines[0] and "roslaunch" not in result.stdout, result.stdout[-500:]
    assert not (tmp_path / "home").exists() or not list((tmp_path / "home").rglob("roslaunch-*.log"))


def test_a_mission_that_ran_its_course_exits_0(tmp_path):
    out = tmp_path / "out"
    result = _run(["simulation", "conf:=conf0", "max_run_time:=60", "vision:=false", "out:=%s" % out], tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "uav4pe-mission: mission completed (max_run_time after 60.0 s" in result.stdout
    record = json.loads((out / "conf0_map-16A_seed0_60s.result.json").read_text())
    assert record["takeoffsCount"] >= 1 and record["notFlownReason"] is None


def test_a_mission_that_never_flew_exits_3_and_says_why(tmp_path):
    """The autopilot refuses OFFBOARD (an offboard-loss timeout of 0 s: no setpoint is ever recent enough), so the
    UAV never arms; the result says so and the command exits 3 (plain roslaunch exited 0 with 0 take-offs)."""
    out = tmp_path / "out"
    fcu, px4 = _free_udp_port(), _free_udp_port()
    result = _run(["emulation", "speed:=4", "max_run_time:=20", "vision:=false", "out:=%s" % out,
                   "fcu_url:=udp://127.0.0.1:%d@127.0.0.1:%d" % (fcu, px4),
                   "emulator_url:=udp://127.0.0.1:%d@127.0.0.1:%d" % (px4, fcu),
                   "emulator_args:=--param COM_OF_LOSS_T=0"], tmp_path)
    assert result.returncode == 3, (result.returncode, result.stderr[-3000:])
    verdict = result.stderr.strip().splitlines()[-1]
    assert verdict.startswith("uav4pe-mission: mission NOT completed (max_run_time after 20.0 s")
    assert "the UAV never flew: offboard refused (mode stayed AUTO.LOITER)" in verdict
    record = json.loads((out / "conf7.1_map-16A_seed0_20s.result.json").read_text())
    assert record["takeoffsCount"] == 0 and record["notFlownReason"].startswith("offboard refused")


def test_a_launch_that_writes_no_result_exits_1(tmp_path):
    # real mode without its serial device: the bridge stops the launch at start
    result = _run(["real", "fcu_url:=serial:///dev/uav4pe-no-such-device:921600", "vision:=false",
                   "out:=%s" % (tmp_path / "out")], tmp_path, timeout=120)
    assert result.returncode == 1, result.stderr[-2000:]
    assert "uav4pe-mission: no mission result" in result.stderr


def test_plain_roslaunch_stops_before_flying_on_an_out_that_cannot_be_written(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    env = _env(tmp_path)
    port = env["ROS_MASTER_URI"].rsplit(":", 1)[1]
    proc = subprocess.run([str(ROOT / "uav4pe"), "roslaunch", "-p", port, "uav4pe_navigation", "simulation.launch",
                           "vision:=false", "out:=%s" % afile], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=120, stdin=subprocess.DEVNULL)
    said = proc.stdout + proc.stderr
    assert "navigation: ~out %s: is a file, expected a folder" % afile in said, said[-2000:]
    # roslaunch's summary lists the parameters (flight_goals/takeoff_delay_s among them): not a take-off
    logged = "\n".join(line for line in said.splitlines() if not line.startswith(" * /"))
    assert "REQUIRED process [uav4pe_navigation" in said and "takeoff" not in logged.lower()
    assert afile.read_text() == "x"
