"""A partially observable formulation through ROS: the planner node builds the energy formulation's observations
from the navigation's MissionState (battery, explored share, target) as the headless simulator builds them from
the mission loop's report, so the ROS simulation mode flies the same mission with the same beliefs."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from conftest import free_port  # noqa: E402


def test_the_energy_formulation_flies_the_headless_mission_over_ros(tmp_path):
    from uav4pe_experiments.simulator import run_mission
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=str(tmp_path / "ros_home"))
    cmd = ["roslaunch", "-p", str(port), "uav4pe_navigation", "simulation.launch", "conf:=uav4pe-energy",
           "map:=map-16BD", "seed:=5", "out:=%s" % (tmp_path / "ros"), "vision:=false"]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    result_path = tmp_path / "ros" / "uav4pe-energy_map-16BD_seed5.result.json"
    assert result_path.is_file(), "no ROS result; roslaunch said:\n" + proc.stdout[-3000:] + proc.stderr[-2000:]
    ros = json.loads(result_path.read_text())
    headless = run_mission("uav4pe-energy", "map-16BD", seed=5).to_record()
    for key in ("actionSequence", "exploredArea", "targetFound", "takeoffsCount", "emergencyLandings",
                "unsafeEvents", "endReason", "timeToFullExploration_s"):
        assert ros[key] == headless[key], "%s differs: ROS %r, headless %r" % (key, ros[key], headless[key])
    assert ros["fullyExplored"] and ros["emergencyLandings"] == 0
    with open(tmp_path / "ros" / ros["eventLog"]) as handle:
        decisions = [json.loads(line) for line in handle if '"decision"' in line]
    # the belief the planner node published (over the flight states) is the headless planner's
    headless_decisions = [e for e in run_mission("uav4pe-energy", "map-16BD", seed=5).events
                          if e["event"] == "decision"]
    assert [list(d["belief"]) for d in decisions] == [list(d["belief"]) for d in headless_decisions]
