"""Same mission, both harnesses: for conf0 with the same seed, the ROS simulation mode (roslaunch) and the headless
simulator explore the same cells in the same order and report the same Table 3 metrics, on all four maps."""
import json
import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from conftest import free_port  # noqa: E402

TABLE3 = ("targetFound", "exploredArea", "takeoffsCount", "actionsTotal", "actionsCount", "actionSequence")
MAPS = ("map-16A", "map-16AD", "map-16B", "map-16BD")


def _explored_cells(events):
    return [tuple(e["cell"]) for e in events if e["event"] == "cell_reached" and e.get("newly_explored")]


def _read_events(path):
    with open(path) as handle:
        return [json.loads(line) for line in handle if line.strip()]


@pytest.mark.parametrize("map_name", MAPS)
def test_ros_mode_flies_the_headless_mission(map_name, tmp_path):
    from uav4pe_experiments.simulator import run_mission
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=str(tmp_path / "ros_home"))
    cmd = ["roslaunch", "-p", str(port), "uav4pe_navigation", "simulation.launch", "conf:=conf0",
           "map:=%s" % map_name, "seed:=3", "out:=%s" % (tmp_path / "ros"),
           "vision:=false"]  # position detection, as the headless default: the camera runs asynchronously
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    result_path = tmp_path / "ros" / ("conf0_%s_seed3.result.json" % map_name)
    assert result_path.is_file(), "no ROS result; roslaunch said:\n" + proc.stdout[-3000:] + proc.stderr[-2000:]
    ros = json.loads(result_path.read_text())
    headless = run_mission("conf0", map_name, seed=3, out_dir=tmp_path / "headless")
    want = headless.to_record()
    for key in TABLE3 + ("endReason", "timeToFullExploration_s", "timeToTarget_s", "unsafeEvents"):
        assert ros[key] == want[key], "%s differs: ROS %r, headless %r" % (key, ros[key], want[key])
    ros_cells = _explored_cells(_read_events(tmp_path / "ros" / ros["eventLog"]))
    headless_cells = _explored_cells(headless.events)
    assert len(ros_cells) == len(headless_cells) > 100
    assert ros_cells == headless_cells
