"""The three mode launch files and the one mission.launch they include, read by roslaunch itself (--nodes,
--dump-params: no master needed), and two of them run against private masters with the mission probe: the tf tree
(also as `rosrun tf2_tools view_frames.py` sees it), the OccupancyGrid, the BatteryState and the diagnostics, in the
root namespace and in a `uav` namespace. (The real mode's are checked in test_real_mode_wall_time.py.)"""
import json
import os
import pathlib
import socket
import subprocess
import sys

import pytest
import yaml

from uav4pe_environments import resources
from uav4pe_environments.maps import load_map
from uav4pe_environments.processes import stop_group
from uav4pe_environments.vocabulary import Cell

MODES = ("simulation", "emulation", "real")
HERE = pathlib.Path(__file__).resolve().parent


def roslaunch(*args, env=None, timeout=120):
    result = subprocess.run(["roslaunch"] + list(args), capture_output=True, text=True, timeout=timeout,
                            stdin=subprocess.DEVNULL, env=env)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    return result.stdout


def params(mode, *args):
    return yaml.safe_load(roslaunch("--dump-params", "uav4pe_navigation", "%s.launch" % mode, *args))


def nodes(mode, *args):
    return roslaunch("--nodes", "uav4pe_navigation", "%s.launch" % mode, *args).split()


@pytest.mark.parametrize("mode", MODES)
def test_every_mode_runs_the_mission_of_mission_launch(mode):
    launch_dir = resources.find("uav4pe_navigation", "launch")
    text = (launch_dir / ("%s.launch" % mode)).read_text()
    assert "$(find uav4pe_navigation)/launch/mission.launch" in text
    assert 'type="navigation"' not in text and 'type="mission_planner"' not in text   # only mission.launch's
    started = nodes(mode)
    for name in ("/uav4pe_navigation", "/uav4pe_mission_planner", "/camera_mount"):
        assert started.count(name) == 1, started


@pytest.mark.parametrize("mode", MODES)
def test_shared_parameters_are_set_once_and_the_settings_are_on_the_parameter_server(mode):
    dump = params(mode, "planning_period:=7.5")
    for name in ("planning_period_s", "first_decision_s"):
        holders = [key for key in dump if key.rsplit("/", 1)[-1] == name]
        assert holders == ["/" + name], holders      # once, in the mission's namespace, read by both nodes
    assert dump["/planning_period_s"] == 7.5
    assert not any(key.startswith("/uav4pe_mission_planner/") and "period" in key for key in dump)
    settings = {k[len("/uav4pe_navigation/settings/"):]: v for k, v in dump.items()
                if k.startswith("/uav4pe_navigation/settings/")}
    assert settings["loop_rate_hz"] == 5.0 and settings["strategy"] == "paper" and len(settings) > 20
    assert dump["/use_sim_time"] is (mode != "real")


def test_navigation_presets_and_files_go_to_the_parameter_server(tmp_path):
    assert params("simulation", "navigation:=navigation_as_run")["/uav4pe_navigation/settings/strategy"] == "as_run"
    custom = tmp_path / "mine.yaml"
    custom.write_text("strategy: as_run\nloop_rate_hz: 10.0\n")
    dump = params("simulation", "navigation:=%s" % custom)
    assert dump["/uav4pe_navigation/settings/loop_rate_hz"] == 10.0
    assert dump["/uav4pe_navigation/navigation"] == str(custom)


@pytest.mark.parametrize("mode", MODES)
def test_a_uav_namespace_holds_every_node_and_prefixes_the_frames(mode):
    started = nodes(mode, "uav:=uav7")
    assert started and all(name.startswith("/uav7/") for name in started), started
    dump = params(mode, "uav:=uav7")
    frames = {k: v for k, v in dump.items() if k.endswith(("body_frame", "camera_frame", "frame_id"))}
    assert frames and all(v.startswith("uav7/") for v in frames.values() if v), frames
    assert "/uav7/planning_period_s" in dump and "/planning_period_s" not in dump


def _bound(port):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", port))


def test_emulation_picks_a_free_mavlink_port_and_px4_sitl_keeps_its_standard_ports():
    dump = params("emulation")
    assert dump["/mavlink/fcu_url"] == "param:mavlink_link/companion"
    companion, autopilot = dump["/mavlink_link"]["companion"], dump["/mavlink_link"]["autopilot"]
    port = int(companion.rsplit(":", 1)[1])
    assert companion.startswith("udpin://127.0.0.1:") and autopilot == "udp://127.0.0.1:0@127.0.0.1:%d" % port
    assert port not in (14540, 14580)
    _bound(port)   # it was free (and is again once roslaunch let it go)
    assert "--url param:mavlink_link/autopilot" in roslaunch("--args", "px4_emulator", "uav4pe_navigation",
                                                             "emulation.launch")
    sitl = params("emulation", "start_emulator:=false")
    assert sitl["/mavlink/fcu_url"] == "udp://127.0.0.1:14540@127.0.0.1:14580" and "/mavlink_link" not in sitl
    given = params("emulation", "fcu_url:=udpin://127.0.0.1:15001", "emulator_url:=udp://127.0.0.1:0@127.0.0.1:15001")
    assert given["/mavlink/fcu_url"] == "udpin://127.0.0.1:15001" and "/mavlink_link" not in given


def test_real_mode_is_on_the_wall_clock_and_nobody_owns_the_clock():
    dump = params("real")
    assert dump["/use_sim_time"] is False and dump["/mavlink/publish_clock"] is False
    assert dump["/uav4pe_navigation/planner_wait_s"] == 0.0 and dump["/uav4pe_vision/camera_frame"] == "camera_optical"
    assert params("emulation")["/mavlink/publish_clock"] is True


def _free_tcp_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.mark.parametrize("mode, uav, vehicle", [("simulation", "/", "uavasr"), ("emulation", "uav3", "mavlink")])
def test_a_running_mission_has_its_tf_tree_and_its_standard_messages(mode, uav, vehicle, tmp_path):
    port = _free_tcp_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=str(tmp_path))
    log = open(tmp_path / "launch.log", "w")
    launch = subprocess.Popen(["roslaunch", "-p", str(port), "uav4pe_navigation", "%s.launch" % mode,
                               "uav:=%s" % uav, "conf:=conf0", "max_run_time:=600", "speed:=%s" % (
                                   "1" if mode == "simulation" else "2"), "out:=%s" % tmp_path],
                              env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        probe = subprocess.run([sys.executable, str(HERE / "mission_probe.py"), "--ns", uav, "--vehicle", vehicle,
                                "--view-frames", str(tmp_path)], env=env, capture_output=True, text=True,
                               timeout=240)
    finally:
        stop_group(launch)
        log.close()
    assert probe.returncode == 0, probe.stderr[-3000:] + (tmp_path / "launch.log").read_text()[-3000:]
    found = json.loads(probe.stdout.strip().splitlines()[-1])
    prefix = uav.strip("/") + "/" if uav.strip("/") else ""
    body, camera = prefix + "base_link", prefix + "camera_optical"
    assert found["tf"][body] == "map" and found["tf"][camera] == body, found["tf"]
    assert ["map", body] in found["view_frames"] and [body, camera] in found["view_frames"], found["view_frames"]
    grid = load_map("map-16A")
    occupancy = found["occupancy"]
    assert (occupancy["width"], occupancy["height"], occupancy["resolution"]) == (16, 16, 0.25)
    walls = int(((grid.cells == int(Cell.DANGEROUS)) | (grid.cells == int(Cell.BOUNDARY))).sum())
    assert occupancy["values"]["100"] == walls and occupancy["frame_id"] == "map"
    assert set(occupancy["values"]) <= {"-1", "0", "100"}
    battery = found["battery"]
    assert 0.0 < battery["percentage"] <= 1.0 and battery["present"] and battery["frame_id"] == body
    assert battery["technology"] == 3   # POWER_SUPPLY_TECHNOLOGY_LIPO
    diagnostics = found["diagnostics"]
    assert diagnostics[prefix + "uav4pe_navigation: mission"] == 0, diagnostics
    assert diagnostics[prefix + "uav4pe_mission_planner: planner"] == 0, diagnostics
    if vehicle == "mavlink":
        assert diagnostics[prefix + "mavlink: MAVLink link"] == 0, diagnostics
