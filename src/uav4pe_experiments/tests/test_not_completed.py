"""A mission that never flew is not a success: `sim` exits 3 naming why (its files are still written), and a
campaign run through a ROS mode whose vehicle refused to fly fails, so that it is reported and run again."""
import json
import subprocess
import sys

import pytest

from uav4pe_experiments.launch_runner import LaunchRunError, check_flown


def test_sim_exits_3_when_the_uav_never_flew(tmp_path):
    settings = tmp_path / "flat_battery.yaml"
    settings.write_text("battery: {initial_fraction: 0.05}\n")
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "uav4pe_experiments.sim_cli", "--conf", "conf0",
                             "--max-run-time", "30", "--navigation", str(settings), "--out", str(out)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 3, result.stderr
    assert result.stderr.strip().splitlines()[-1] == \
        "uav4pe-sim: mission NOT completed: the UAV never flew: battery too low to take off"
    record = json.loads(next(out.glob("*.result.json")).read_text())
    assert record["takeoffsCount"] == 0 and record["notFlownReason"] == "battery too low to take off"


def test_sim_exits_0_for_a_mission_that_flew(tmp_path):
    result = subprocess.run([sys.executable, "-m", "uav4pe_experiments.sim_cli", "--conf", "conf0",
                             "--max-run-time", "30", "--out", str(tmp_path)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("reason", ["offboard refused (mode stayed AUTO.LOITER) (3 failed take-off attempts)",
                                    "arming refused (2 failed take-off attempts)", "link lost (1 failed take-off attempt)"])
def test_a_run_whose_vehicle_refused_to_fly_fails(reason):
    with pytest.raises(LaunchRunError, match="run did not fly: " + reason.split(" (")[0]):
        check_flown({"takeoffsCount": 0, "notFlownReason": reason}, "run", "run.log")


def test_runs_that_flew_or_whose_planner_chose_not_to_are_data():
    check_flown({"takeoffsCount": 2, "notFlownReason": None}, "run", "run.log")
    check_flown({"takeoffsCount": 0, "notFlownReason": "the planner never commanded a flight (Hover, Explore or "
                                                       "Inspect)"}, "run", "run.log")
