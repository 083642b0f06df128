"""Real mode on the wall clock, as it is deployed: a camera driver and a motion-capture bridge, both stand-ins stamping
in wall time and started before the launch, then real.launch (planner, navigation, vision, MAVLink bridge) against
the bundled PX4 emulator on a pseudo-serial link. The camera locates the target; nobody publishes /clock; the
mission time is an offset from the navigation's first tick, from which the planner schedules its decisions; the tf
tree is map -> base_link (the bridge) -> camera_optical (the manifest's mount)."""
import json
import math
import os
import threading
import time

import numpy as np
import pytest

from uav4pe_environments.camera import CameraConfig, DownwardCamera
from uav4pe_environments.maps import format_map, load_map
from uav4pe_environments.vocabulary import Cell
from uav4pe_hardware.loopback import wait_until
from uav4pe_hardware.manifest import load_manifest
from uav4pe_hardware.mavlink_transport import SerialTransport
from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator

# map-16A with the target moved next to the start cell (one row up, x + 0.25 m): in view from the take-off on
TARGET = (7, 8)
TARGET_CODE, UNEXPLORED_CODE = int(Cell.TARGET), int(Cell.UNEXPLORED)


def nearby_target_map(path):
    """map-16A with its target moved to TARGET, written as a map file."""
    grid = load_map("map-16A")
    cells = grid.cells.copy()
    cells[cells == TARGET_CODE] = UNEXPLORED_CODE
    cells[TARGET] = TARGET_CODE
    path.write_text(format_map(type(grid)(name="map-16A-near", cells=cells, cell_size_m=grid.cell_size_m,
                                          start_cell=grid.start_cell)))
    return path


class WallClockDrivers:
    """The stand-ins for the motion-capture bridge (PoseStamped, 50 Hz) and the camera driver (rgb8 Image and
    CameraInfo, 640x480, 10 Hz, frame_id of its own), both stamping with the wall clock (ROS time of a node that is
    not on sim time) and both following the emulator's true state."""

    def __init__(self, rospy, emulator, grid, mocap_topic, camera_topic):
        from geometry_msgs.msg import PoseStamped
        from sensor_msgs.msg import CameraInfo, Image
        self.rospy, self.emulator = rospy, emulator
        mount = load_manifest().camera_mount
        self.camera = DownwardCamera.from_grid_map(grid, CameraConfig(width_px=640, height_px=480,
                                                                      camera_offset_body_m=mount.offset_body_m,
                                                                      camera_yaw_body_rad=mount.yaw_body_rad),
                                                   np.random.default_rng(0))
        self.types = PoseStamped, Image, CameraInfo
        self.mocap = rospy.Publisher(mocap_topic, PoseStamped, queue_size=10)
        self.image = rospy.Publisher(camera_topic + "/image_raw", Image, queue_size=2)
        self.info = rospy.Publisher(camera_topic + "/camera_info", CameraInfo, queue_size=2)
        self.stamps = []
        self._stop = threading.Event()
        self._threads = [threading.Thread(target=self._mocap_loop, daemon=True),
                         threading.Thread(target=self._camera_loop, daemon=True)]
        for thread in self._threads:
            thread.start()

    def _mocap_loop(self):
        while not self._stop.wait(0.02):
            s = self.emulator.state()
            msg = self.types[0]()
            msg.header.stamp, msg.header.frame_id = self.rospy.Time.now(), "map"
            msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = s.position_enu_m
            msg.pose.orientation.z, msg.pose.orientation.w = math.sin(s.yaw_enu_rad / 2), math.cos(s.yaw_enu_rad / 2)
            self.mocap.publish(msg)

    def _camera_loop(self):
        _, Image, CameraInfo = self.types
        while not self._stop.wait(0.1):
            s = self.emulator.state()
            stamp = self.rospy.Time.now()
            x, y, z = s.position_enu_m
            frame = self.camera.render(self.camera.pose(x, y, max(z, 0.05), s.yaw_enu_rad))
            image = Image(height=480, width=640, encoding="rgb8", step=640 * 3, data=frame.tobytes())
            info = self.camera.camera_info()
            camera_info = CameraInfo(width=info["width"], height=info["height"], distortion_model="plumb_bob",
                                     D=info["D"], K=info["K"], R=info["R"], P=info["P"])
            for msg in (image, camera_info):
                msg.header.stamp, msg.header.frame_id = stamp, "oak_rgb_camera_optical_frame"
            self.info.publish(camera_info)
            self.image.publish(image)
            self.stamps.append(stamp.to_sec())

    def stop(self):
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=5)


def live_clock_publishers(master, own_node=None):
    """The running nodes that publish /clock, apart from the test's own node (``own_node``: the harness, whose
    earlier tests may have published a sim clock; it is not part of the launched system). The session's master
    outlives earlier tests' launches (an emulation mission publishes /clock), and ROS 1 keeps a dead node's
    registrations, so each registered publisher is asked itself: one that answers and lists /clock counts, one that
    does not answer is gone."""
    import xmlrpc.client
    import rosgraph
    publishers = dict(master.getSystemState()[0]).get("/clock", [])
    live = []
    for node in publishers:
        if node == own_node:
            continue
        try:
            code, _, topics = xmlrpc.client.ServerProxy(master.lookupNode(node)).getPublications("/wt")
        except (OSError, xmlrpc.client.Error, rosgraph.MasterError):  # unreachable: a node that has gone
            continue
        if code == 1 and any(topic == "/clock" for topic, _ in topics):
            live.append(node)
    return live


def test_real_mode_runs_on_wall_time_and_the_camera_finds_the_target(spawn, rospy_node, tmp_path):
    import rosgraph
    import tf2_ros
    from diagnostic_msgs.msg import DiagnosticArray
    from uav4pe_msgs.msg import MarkerDetectionArray, MissionState
    assert rospy_node.rostime.is_wallclock(), "the test's own node must be on the wall clock, as the drivers are"
    grid_file = nearby_target_map(tmp_path / "near.map")
    master, slave = os.openpty()
    emulator = Px4Emulator(EmulatorConfig(url="serial:///dev/null:921600"),
                           transport=SerialTransport.from_fd(master, 921600, "pty master")).start()
    drivers = WallClockDrivers(rospy_node, emulator, load_map(str(grid_file)), "/wt_mocap", "/wt_camera")
    states, located, diagnostics = [], [], {}
    rospy_node.Subscriber("/uav4pe_navigation/state", MissionState, states.append, queue_size=100)
    rospy_node.Subscriber("/uav4pe_vision/markers", MarkerDetectionArray,
                          lambda m: located.extend((m, d) for d in m.markers if d.is_target and d.located))
    rospy_node.Subscriber("/diagnostics", DiagnosticArray,
                          lambda m: diagnostics.update({s.name: s for s in m.status}), queue_size=50)
    buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(buffer)
    started_wall = time.time()
    wait_until(lambda: len(drivers.stamps) > 5, 20.0, "the stand-in camera (running before the launch)")
    proc = spawn("roslaunch", "uav4pe_navigation", "real.launch", "fcu_url:=serial://%s:921600" % os.ttyname(slave),
                 "mocap_topic:=/wt_mocap", "camera_topic:=/wt_camera/image_raw", "camera_transport:=raw",
                 "camera_info_topic:=/wt_camera/camera_info", "map:=%s" % grid_file, "conf:=conf0",
                 "max_run_time:=45", "out:=%s" % tmp_path, "run_name:=real", "end_with_mission:=true")
    output = []
    threading.Thread(target=lambda: output.extend(iter(proc.stdout.readline, b"")), daemon=True).start()
    try:
        try:
            wait_until(lambda: any(s.target_found for s in states), 120.0, "the camera to find the target")
        except AssertionError as err:
            tail = b"".join(output[-60:]).decode(errors="replace")
            raise AssertionError("%s; %d states, %d located markers; launch output:\n%s"
                                 % (err, len(states), len(located), tail)) from None
        marker_msg, target = located[0]
        now = time.time()
        # everything is stamped on the wall clock: the image's stamp, the mission state's, the mission's origin
        assert abs(marker_msg.header.stamp.to_sec() - now) < 30.0 and marker_msg.pose_age_s >= 0.0
        assert (target.cell_row, target.cell_col) == TARGET
        first = states[0]
        origin = first.mission_start.to_sec()
        assert started_wall - 5 < origin < now and first.tick_period_s == pytest.approx(0.2)
        for s in states[-5:]:
            assert s.mission_time_s == pytest.approx(s.header.stamp.to_sec() - origin, abs=0.11)
        assert 0.0 <= states[-1].mission_time_s < 100.0
        assert live_clock_publishers(rosgraph.Master("/wt"), rospy_node.get_name()) == [], \
            "nobody publishes /clock in real mode"
        # the tf tree: map -> base_link from the bridge, base_link -> camera_optical from the manifest's mount
        wait_until(lambda: buffer.can_transform("map", "camera_optical", rospy_node.Time(0)), 10.0, "the tf tree")
        tree = buffer._getFrameStrings()  # noqa: SLF001  (frames known to the buffer)
        assert {"base_link", "camera_optical"} <= set(tree)
        mount = buffer.lookup_transform("base_link", "camera_optical", rospy_node.Time(0))
        assert tuple(round(v, 6) for v in (mount.transform.translation.x, mount.transform.translation.y,
                                           mount.transform.translation.z)) == load_manifest().camera_mount.offset_body_m
        wait_until(lambda: "mavlink: MAVLink link" in diagnostics and "uav4pe_navigation: mission" in diagnostics
                   and "uav4pe_mission_planner: planner" in diagnostics, 20.0, "the diagnostics")
        assert diagnostics["mavlink: MAVLink link"].level == 0, diagnostics["mavlink: MAVLink link"]
        proc.wait(timeout=120)   # max_run_time: the mission ends by itself and writes its result
        result = json.loads((tmp_path / "real.result.json").read_text())
        assert result["type"] == "real" and result["targetFound"] == 1
        events = [json.loads(line) for line in (tmp_path / "real.events.jsonl").read_text().splitlines()]
        found = [e for e in events if e["event"] == "target_found"]
        assert found and found[0]["source"] == "vision" and found[0]["cell"] == list(TARGET)
        decisions = [e for e in events if e["event"] == "decision"]
        assert len(decisions) >= 3, "the planner's decisions on the wall-clock schedule"
        # due at 0, 10, 20 s of mission time; on the wall clock no tick waits for them, so each is applied at the
        # first tick that has it: its due tick or, when the planner takes a while (a loaded machine), a later one
        for k, event in enumerate(decisions[:3]):
            assert 10.0 * k - 1e-6 <= event["t"] <= 10.0 * k + 1.0, [e["t"] for e in decisions[:3]]
    finally:
        drivers.stop()
        if proc.poll() is None:
            proc.terminate()
            proc.wait(timeout=30)
        emulator.stop()
        os.close(slave)
