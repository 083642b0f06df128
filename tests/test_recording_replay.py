"""Clean ends and recordings: a normal end without roslaunch's REQUIRED banner, record:=true into $ROS_HOME/runs,
and ./uav4pe replay BAG drawing the recorded mission in rviz."""
import os
import shutil
import subprocess

import numpy as np
import pytest

from conftest import free_port

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    ros_home = tmp_path_factory.mktemp("ros_home") / "fresh"   # does not exist yet: record makes runs/ in it
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=str(ros_home))
    proc = subprocess.run(["roslaunch", "-p", str(port), "uav4pe_navigation", "simulation.launch", "conf:=conf0",
                           "map:=map-16AD", "max_run_time:=40", "vision:=false", "record:=true"], env=env,
                          capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    return proc, ros_home / "runs"


def test_a_normal_end_has_no_required_banner_and_the_bag_is_in_ros_home_runs(recorded):
    import rosbag
    proc, runs = recorded
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output[-3000:]
    assert "REQUIRED process" not in output and "has died" not in output
    bags = sorted(runs.glob("uav4pe_*.bag"))
    assert len(bags) == 1 and (runs / "conf0_map-16AD_seed0_40s.result.json").is_file()
    with rosbag.Bag(str(bags[0])) as bag:
        topics = bag.get_type_and_topic_info().topics
        assert {"/uav4pe_navigation/map", "/uav4pe_navigation/state", "/uav4pe_mission_planner/command",
                "/tf"} <= set(topics)
        assert "/uav4pe_navigation/markers" not in topics   # the view is drawn again by the replay
        assert bag.get_start_time() <= 0.5 and bag.get_end_time() >= 39.0   # the whole mission
        assert topics["/uav4pe_navigation/state"].message_count >= 5 * 39


@pytest.mark.skipif(shutil.which("rviz") is None or shutil.which("Xvfb") is None, reason="rviz/Xvfb not installed")
def test_replay_draws_the_recorded_mission(recorded, tmp_path):
    _proc, runs = recorded
    bag = sorted(runs.glob("uav4pe_*.bag"))[0]
    port = free_port()   # nothing answers there: the replay starts (and stops) its own master
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=str(tmp_path))
    out = tmp_path / "replay.png"
    result = subprocess.run([os.path.join(ROOT, "uav4pe"), "replay", str(bag), "--rate", "20", "--screenshot",
                             str(out)], env=env, capture_output=True, text=True, timeout=300,
                            stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    import cv2
    image = cv2.imread(str(out))
    b, g, r = (image[..., i].astype(int) for i in range(3))
    assert np.count_nonzero((b > 150) & (b > r + 60) & (b > g + 30)) > 5000   # cells explored during the mission
    assert np.count_nonzero((r > 120) & (r > g + 60) & (r > b + 60)) > 5000   # map-16AD's dangerous cells
    assert "replay: screenshot %s" % out in result.stdout


def test_replay_names_a_file_that_is_no_mission_bag(tmp_path):
    not_a_bag = tmp_path / "notes.bag"
    not_a_bag.write_text("hello")
    result = subprocess.run([os.path.join(ROOT, "uav4pe"), "replay", str(not_a_bag)], capture_output=True,
                            text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert result.returncode == 2
    assert result.stderr.startswith("uav4pe-replay: error: %s: cannot read the bag" % not_a_bag)


def test_record_goes_to_ros_home_runs_by_default(monkeypatch, tmp_path):
    from uav4pe_navigation import recording
    monkeypatch.setenv("ROS_HOME", str(tmp_path))
    assert recording.runs_dir("") == tmp_path / "runs"
    assert recording.runs_dir("/data/x") == recording.pathlib.Path("/data/x")
    assert recording.record_command("", ["-e", "/uav4pe_(.*)"]) == ["rosbag", "record", "-o",
                                                                    str(tmp_path / "runs" / "uav4pe"), "-e",
                                                                    "/uav4pe_(.*)"]
