"""Emulation and real modes on ROS: emulation.launch flies a whole (short) mission against the bundled PX4
emulator over UDP loopback; real.launch runs over a serial link (a pseudo-terminal pair) to the emulator with
motion-capture poses from a test publisher: preflight, take-off, emergency stop; and refuses to start without
motion capture. Ephemeral ports only; each test starts its launch against the session's private master."""
import json
import os
import socket
import threading

import pytest

from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator
from uav4pe_hardware.loopback import wait_until
from uav4pe_hardware.mavlink_transport import SerialTransport


def _free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _drain(proc, sink):
    for line in iter(proc.stdout.readline, b""):
        sink.append(line.decode("utf-8", "replace"))


def test_full_emulation_mission_explores_everything_and_lands_safe(tmp_path):
    """A whole conf0 mission on map-16AD as a campaign run (its own master, emulation.launch, the bundled PX4
    emulator at speed 6): 100 % explored, target found, landed on a safe cell, and the same event log and result
    record as the headless simulation mode."""
    from uav4pe_experiments.emulation_runner import SEED_MODULUS, run_emulation
    from uav4pe_environments.maps import SAFE, load_map
    from uav4pe_experiments.campaign import RunSpec
    from uav4pe_experiments.simulator import run_mission
    from uav4pe_mission_planner.config import config_dir, load_config
    conf_file = next(p for p in config_dir().iterdir() if p.stem == "conf0")
    spec = RunSpec(mode="emulation", experiment_type="emulation", conf="conf0", config_text=conf_file.read_text(),
                   config_suffix=conf_file.suffix, map_name="map-16AD", run_index=0,
                   seed=SEED_MODULUS + 3,       # reduced to 3 for the 32-bit ROS parameters
                   max_run_time_s=720.0, exp_dir="emulation/conf0/Exp-test")
    grid = load_map("map-16AD")
    result, log_path = run_emulation(spec, load_config(conf_file), grid, tmp_path / "run", speed=6.0)
    assert result["type"] == "emulation" and result["seed"] == 3
    assert result["endReason"] == "explored_and_landed", result
    assert (result["exploredArea"], result["targetFound"], result["unsafeEvents"]) == (100.0, 1, 0)
    assert result["takeoffsCount"] >= 1
    events = [json.loads(line) for line in log_path.read_text().splitlines()]
    touchdowns = [e for e in events if e["event"] == "touchdown"]
    assert touchdowns and touchdowns[-1]["code"] == SAFE
    assert "autopilot 1/1" in (tmp_path / "run" / "emulation.log").read_text()
    run_mission(conf="conf0", map_name="map-16AD", seed=3, out_dir=str(tmp_path / "sim"))
    sim_result = json.loads(next((tmp_path / "sim").glob("*.result.json")).read_text())
    assert set(sim_result) == set(result)
    assert (sim_result["exploredArea"], sim_result["targetFound"]) == (100.0, 1)
    sim_kinds = {json.loads(line)["event"] for line in next((tmp_path / "sim").glob("*.events.jsonl"))
                 .read_text().splitlines()}
    shared = {"run_start", "decision", "command", "takeoff_complete", "cell_reached", "target_found",
              "exploration_completed", "landed"}
    assert shared <= sim_kinds and shared <= {e["event"] for e in events}


class MocapPublisher:
    """Publishes the emulator's true pose as the motion-capture PoseStamped at `rate_hz`."""

    def __init__(self, rospy, topic, emulator, rate_hz=50.0):
        from geometry_msgs.msg import PoseStamped
        self._pub = rospy.Publisher(topic, PoseStamped, queue_size=10)
        self._emulator, self._period, self._msg_type = emulator, 1.0 / rate_hz, PoseStamped
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        import math
        while not self._stop.wait(self._period):
            s = self._emulator.state()
            msg = self._msg_type()
            msg.header.frame_id = "map"
            msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = s.position_enu_m
            msg.pose.orientation.z, msg.pose.orientation.w = math.sin(s.yaw_enu_rad / 2), math.cos(s.yaw_enu_rad / 2)
            self._pub.publish(msg)

    def stop(self):
        self._stop.set()
        self._thread.join()


def test_real_mode_over_serial_preflight_takeoff_and_emergency_stop(spawn, rospy_node, tmp_path):
    from std_msgs.msg import Empty, String
    from uav4pe_msgs.msg import Action, VehicleCommand
    master, slave = os.openpty()
    emulator = Px4Emulator(EmulatorConfig(url="serial:///dev/null:921600"),
                           transport=SerialTransport.from_fd(master, 921600, "pty master")).start()
    mocap = MocapPublisher(rospy_node, "/test_mocap_serial", emulator)
    safety = []
    rospy_node.Subscriber("/mavlink/safety", String, lambda m: safety.append(m.data))
    estop = rospy_node.Publisher("/test_estop", Empty, queue_size=2)
    actions = rospy_node.Publisher("/uav4pe_mission_planner/command", Action, queue_size=2)
    proc = spawn("roslaunch", "uav4pe_navigation", "real.launch", "fcu_url:=serial://%s:921600" % os.ttyname(slave),
                 "mocap_topic:=/test_mocap_serial", "emergency_stop_topic:=/test_estop", "vision:=false",
                 "planner:=false", "max_run_time:=300", "out:=%s" % tmp_path, "run_name:=real")
    output = []
    threading.Thread(target=_drain, args=(proc, output), daemon=True).start()
    try:
        wait_until(lambda: "CLEARED FOR FLIGHT" in "".join(output), 60.0, "the preflight check")
        wait_until(lambda: actions.get_num_connections() > 0, 20.0, "the navigation node")
        msg = Action(action=Action.EXPLORE, decision_number=1)
        actions.publish(msg)
        wait_until(lambda: emulator.state().armed and emulator.state().position_enu_m[2] > 1.0, 40.0, "take-off")
        assert emulator.state().mode == "OFFBOARD"
        assert emulator.state().vision_poses_received > 100     # mocap forwarded over the serial link
        wait_until(lambda: estop.get_num_connections() > 0, 10.0, "the emergency-stop subscriber")
        estop.publish(Empty())
        wait_until(lambda: emulator.state().mode == "AUTO.LAND", 5.0, "emergency landing")
        wait_until(lambda: not emulator.state().armed, 20.0, "touchdown and disarm")
        wait_until(lambda: safety and safety[-1] == "emergency stop", 5.0, "the safety topic")
        # the navigation, still exploring, tries to take off again (an arm request a second): the safety layer
        # refuses each one before it reaches the autopilot, which stays disarmed
        arm_requests = []
        rospy_node.Subscriber("/mavlink/command", VehicleCommand,
                              lambda m: arm_requests.append(m) if m.arm_request == VehicleCommand.ARM else None)
        wait_until(lambda: len(arm_requests) >= 2, 30.0, "the navigation asking to arm again")
        assert not emulator.state().armed                       # the navigation cannot take off again
    finally:
        mocap.stop()
        proc.terminate()
        proc.wait(timeout=20)
        emulator.stop()
        os.close(slave)


def test_real_mode_refuses_to_start_without_motion_capture(spawn, tmp_path):
    port = _free_udp_port()
    emulator = Px4Emulator(EmulatorConfig(url="udp://127.0.0.1:0@127.0.0.1:%d" % port)).start()
    try:
        proc = spawn("roslaunch", "uav4pe_navigation", "real.launch", "fcu_url:=udpin://127.0.0.1:%d" % port,
                     "mocap_topic:=/nobody_publishes_this", "vision:=false", "planner:=false",
                     "out:=%s" % tmp_path)
        output = []
        threading.Thread(target=_drain, args=(proc, output), daemon=True).start()
        proc.wait(timeout=90)
        log = "".join(output)
        assert "NOT CLEARED: mocap" in log, log[-3000:]
        assert not emulator.state().armed
        assert not list(tmp_path.glob("*.result.json"))
    finally:
        emulator.stop()
