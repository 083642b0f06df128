"""simulation.launch with an unknown map or configuration stops at once, naming it; malformed vehicle commands are
rejected by the emulator with the reason."""
import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from conftest import free_port  # noqa: E402


@pytest.mark.parametrize("arg, name", [("map:=map-99", "map-99"), ("conf:=conf99", "conf99")])
def test_unknown_name_stops_the_launch_and_is_named(arg, name, tmp_path):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=str(tmp_path))
    proc = subprocess.run(["roslaunch", "-p", str(port), "uav4pe_navigation", "simulation.launch", arg,
                           "vision:=false", "out:=%s" % (tmp_path / "out")], env=env, capture_output=True,
                          text=True, timeout=120, stdin=subprocess.DEVNULL)
    said = proc.stdout + proc.stderr
    assert "REQUIRED process" in said and "has died" in said, said[-2000:]
    assert name in said, said[-2000:]
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir()), "a result was written"


def test_emulator_names_what_is_wrong_with_a_command():
    from uav4pe_msgs.msg import VehicleCommand
    from uav4pe_environments.emulator_node import command_problem
    good = VehicleCommand(setpoint_type=VehicleCommand.SETPOINT_POSITION, arm_request=VehicleCommand.ARM)
    assert command_problem(good) is None
    assert "setpoint_type 7" in command_problem(VehicleCommand(setpoint_type=7))
    assert "arm_request 5" in command_problem(VehicleCommand(arm_request=5))
    nan = VehicleCommand(setpoint_type=VehicleCommand.SETPOINT_POSITION, arm_request=VehicleCommand.ARM_NO_CHANGE)
    nan.position.x = float("nan")
    assert "non-finite" in command_problem(nan)
