"""The navigation node: the mission loop (uav4pe_navigation.mission) on ROS messages, on ROS time.

Subscribes
  ~command (uav4pe_msgs/Action, remapped to the planner's): planner actions, each stamped with the ROS time of its
      due time. Unknown action numbers are rejected with a throttled warning and change nothing.
  ~vehicle_status (uav4pe_msgs/VehicleStatus, remapped to the emulator's or the MAVLink bridge's): one navigation
      tick per message (lock-step with the emulator: a repeated state is answered with the last command again).
  ~battery (sensor_msgs/BatteryState, the vehicle owner's): shown as a gauge in ~markers.
  ~vision/surface (uav4pe_msgs/SurfaceObservation) and ~vision/markers (uav4pe_msgs/MarkerDetectionArray), from
      the vision node: the surface under the UAV (reported in ~state) and the target marker, which finds the
      target with target_detection vision.
Publishes
  ~vehicle_command (uav4pe_msgs/VehicleCommand): one per tick (setpoint, arm, mode).
  ~state (uav4pe_msgs/MissionState): every navigation tick, with the mission time and its origin (mission_start);
      the first tick's also before it waits for the planner's first decision.
  ~map (uav4pe_msgs/Map) and ~occupancy (nav_msgs/OccupancyGrid: unexplored -1, explored 0, dangerous 100), both
      latched: at start and whenever a cell is explored.
  ~path (nav_msgs/Path): the flown trajectory, 1 Hz; ~markers (visualization_msgs/MarkerArray): cells, target,
      UAV, battery gauge and the status text, 1 Hz and on every explored cell (both only while someone subscribes).
  /diagnostics (diagnostic_updater, 1 Hz of ROS time): "mission" (flight state, planner, vision, battery, end).
  (The UAV's tf frame is the vehicle owner's to publish, not the navigation's.)
Parameters
  ~map (str, "map-16A"), ~conf (str, "conf7.1"), ~seed (int, 0), ~max_run_time (float, 0 = the configuration's).
  ~settings (the navigation settings, uav4pe_navigation.config; mission.launch loads them with <rosparam>) named
  ~navigation (str, "navigation": a preset name or YAML file, read itself when ~settings is not set).
  ~target_detection (str, "" = the settings' value): "vision" or "position".
  The schedule (uav4pe_navigation.mission.LoopSettings): planning_period_s (10.0) and first_decision_s (0.0), read
  from the mission's namespace (mission.launch sets them once there, for the planner as well); the private
  ~planner_wait_s (5.0), ~first_planner_wait_s (60), ~planner_timeout_periods (3), ~failsafe_hover_s (5),
  ~vision_rate_hz (0 = do not wait for camera frames), ~vision_wait_s (5.0), ~first_vision_wait_s (60).
  ~out (str, "" = $ROS_HOME/runs), ~run_name (str, "" = the conf, map and seed and every non-default setting that
  changes the result, ``MissionSetup.run_name``), ~run_type (str, "simulation": "emulation", "real").
  ~end_launch (bool, false): at the mission's normal end, ask the roslaunch that started the node to shut down.
  ~wait_for_recorder (str, ""): the rosbag recorder node (record:=true); the mission goes on past its first tick
  once the recorder records (rosbag starts when the clock is past 0), so the bag holds the mission from 0.2 s.
Mission time is ROS time minus an origin (uav4pe_navigation.mission.MissionClock): 0 under sim time (the emulated
modes' /clock starts with the mission), the first tick's stamp on the wall clock (real mode).
The node exits when the map is explored and the UAV landed, at the maximum run time, or when the planner was lost
and the failsafe landed the UAV, after writing the event log and the result; with ~end_launch it first ends its
launch the way Ctrl-C does, so a normal end prints no "REQUIRED process has died" banner (the node stays required:
a navigation that dies still ends the launch, loudly). Bad parameters (an ~out that cannot be written included)
stop it at once, named, before anything flies.
"""
import os
import queue
import signal
import sys
import time

import diagnostic_updater
import rospy
from nav_msgs.msg import OccupancyGrid, Path
from sensor_msgs.msg import BatteryState
from uav4pe_msgs.msg import (Action, MarkerDetectionArray, MissionState, SurfaceObservation, VehicleCommand,
                             VehicleStatus)
from uav4pe_msgs.msg import Map as MapMsg
from visualization_msgs.msg import MarkerArray

from uav4pe_environments.output_paths import check_output_folder
from uav4pe_environments.schedule import Periodic
from uav4pe_navigation import ros_conversions as conv
from uav4pe_navigation.config import parse_navigation_config
from uav4pe_navigation.as_run_executor import make_executor
from uav4pe_navigation.diagnostics import diagnose_mission
from uav4pe_navigation.inboxes import DecisionInbox, VisionInbox
from uav4pe_navigation.mission import LoopSettings, MissionClock, MissionLoop
from uav4pe_navigation.mission_setup import load_mission_setup
from uav4pe_navigation.recorder import MissionRecorder
from uav4pe_navigation.ros_vehicle import RosEmulatorVehicle

EVERY_SECOND = Periodic(1.0)  # the path and the rviz view
SHARED = ("planning_period_s", "first_decision_s")  # the mission namespace's, which the planner reads too
RECORDER_WAIT_S = 30.0   # wall seconds the mission waits for its rosbag recorder to subscribe


class NavigationNode:
    """Wires the mission loop to ROS; the loop runs in the main thread (`run`), callbacks only convert and queue."""

    def __init__(self, setup, settings, out_dir, run_name="", run_type="simulation", clock=None):
        self.grid, self.out_dir = setup.grid, out_dir
        self.run_name = run_name or setup.run_name(settings.planning_period_s)
        self.vehicle = RosEmulatorVehicle(rospy.Publisher("~vehicle_command", VehicleCommand, queue_size=50))
        self.recorder = MissionRecorder(setup.conf_name, self.grid.name, setup.seed, setup.max_run_time_s,
                                        setup.nav_config.strategy, setup.nav_config.battery.model,
                                        setup.navigation_name, settings.planning_period_s, kind=run_type)
        self.executor = make_executor(self.grid, self.vehicle, setup.nav_config, emit=self.recorder.log)
        self.loop = MissionLoop(self.executor, self.recorder, setup.max_run_time_s, settings,
                                max_decisions=setup.max_decisions, warn=rospy.logwarn, clock=clock)
        self.decisions = DecisionInbox(should_stop=rospy.is_shutdown)
        self.vision = VisionInbox(should_stop=rospy.is_shutdown)
        self.statuses = queue.Queue()
        self.pub_state = rospy.Publisher("~state", MissionState, queue_size=20)
        self.pub_map = rospy.Publisher("~map", MapMsg, queue_size=1, latch=True)
        self.pub_occupancy = rospy.Publisher("~occupancy", OccupancyGrid, queue_size=1, latch=True)
        self.pub_path = rospy.Publisher("~path", Path, queue_size=1)
        self.pub_markers = rospy.Publisher("~markers", MarkerArray, queue_size=1)
        self.diagnostics = diagnostic_updater.Updater()
        self.diagnostics.setHardwareID("none")
        self.diagnostics.add("mission", lambda stat: diagnose_mission(stat, self))
        self.path = Path()
        self.path.header.frame_id = conv.MAP_FRAME
        self.explored_published = -1
        self.battery, self.state, self.now_s, self.result = None, None, 0.0, None
        rospy.Subscriber("~command", Action, self.on_action, queue_size=100)
        rospy.Subscriber("~vehicle_status", VehicleStatus, self.on_status, queue_size=1000)
        rospy.Subscriber("~battery", BatteryState, self.on_battery, queue_size=2)
        rospy.Subscriber("~vision/surface", SurfaceObservation, self.on_surface, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("~vision/markers", MarkerDetectionArray, self.on_markers, queue_size=10, tcp_nodelay=True)

    # --- callbacks: convert and queue, nothing else -------------------------------------------------------------
    def on_action(self, msg):
        decision = conv.decision(msg, self.loop.clock)
        if decision is None:
            rospy.logwarn_throttle(5.0, "navigation: ignoring an Action with unknown action %d" % msg.action)
            return
        self.decisions.put(decision)

    def on_status(self, msg):
        if not conv.status_is_finite(msg):
            rospy.logwarn_throttle(5.0, "navigation: ignoring a VehicleStatus with a non-finite field")
            return
        self.statuses.put(msg)

    def on_battery(self, msg):
        self.battery = msg

    def on_surface(self, msg):
        observation = conv.surface_observation(msg, self.loop.clock)
        if observation is None:
            rospy.logwarn_throttle(5.0, "navigation: ignoring a SurfaceObservation with unknown type %d"
                                   % msg.surface_type)
            return
        self.vision.put("surface", observation.stamp_s, observation)

    def on_markers(self, msg):
        self.vision.put("markers", self.loop.clock.mission_s(msg.header.stamp.to_nsec()),
                        conv.target_observation(msg, self.loop.clock))

    # --- the mission (main thread) ------------------------------------------------------------------------------
    def tick(self, status):
        """One navigation tick; returns the end reason when the mission is over, else None."""
        now = self.loop.tick_time_of_stamp(status.header.stamp.to_nsec())
        self.vehicle.set_status(status)
        first, self.state, self.now_s = self.state is None, self.vehicle.state(now), now
        if first:   # before the first tick waits for decision 0: the planner learns that the mission starts now
            self.publish_state(status.header.stamp, self.state)
        reason = self.loop.tick(now, self.state, self.decisions, self.vision)
        if reason is None:
            self.vehicle.flush(status.header.stamp)
            self.publish(status.header.stamp, status.yaw_rad, self.state)
        self.diagnostics.update()
        return reason

    def publish_state(self, stamp, state):
        ex, clock = self.executor, self.loop.clock
        self.pub_state.publish(conv.mission_state(ex, state, self.grid, self.loop.emergency_reason, stamp, self.now_s,
                                                  rospy.Time(clock.origin_ns // 10 ** 9, clock.origin_ns % 10 ** 9),
                                                  self.loop.ticks.period_s))

    def publish(self, stamp, yaw_rad, state):
        ex = self.executor
        self.publish_state(stamp, state)
        changed = ex.exploration.explored_count != self.explored_published
        if changed:
            self.publish_map(stamp)
        second = EVERY_SECOND.due(self.now_s)
        if second:
            self.path.poses.append(conv.pose_stamped(state.position_enu_m, yaw_rad, stamp))
        if (second or changed) and self.pub_markers.get_num_connections() > 0:
            self.pub_markers.publish(conv.mission_view(ex, self.grid, state, stamp, self.loop.last_decision,
                                                       self.battery))
        if second and self.pub_path.get_num_connections() > 0:
            self.path.header.stamp = stamp
            self.pub_path.publish(self.path)

    def publish_map(self, stamp):
        live = conv.live_grid(self.grid, self.executor)
        self.pub_map.publish(conv.map_message(live, stamp))
        self.pub_occupancy.publish(conv.occupancy_grid(live, stamp))
        self.explored_published = self.executor.exploration.explored_count

    def wait_for_recorder(self, node_name, timeout_s=RECORDER_WAIT_S):
        """Hold the mission (the lock-step emulator waits for our first answer) until the rosbag recorder
        ``node_name`` subscribes to the mission state, so the bag holds the mission from its start."""
        deadline = time.monotonic() + timeout_s
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            # connected to us (rosbag subscribes to every recorded topic at once, when the clock is past 0)
            if self.pub_state.impl.has_connection(node_name):
                return True
            time.sleep(0.05)
        rospy.logwarn("navigation: the recorder %s did not subscribe within %.0f s; starting anyway"
                      % (node_name, timeout_s))
        return False

    def run(self, recorder=""):
        """The mission, tick by tick; with ``recorder`` (a rosbag node) it first waits for the recorder after the
        first tick: rosbag subscribes only once the clock is valid (past 0), which in lock-step is the first tick."""
        self.publish_map(rospy.Time.now())
        wall0 = time.perf_counter()
        reason, last = None, None
        while not rospy.is_shutdown() and reason is None:
            try:
                status = self.statuses.get(timeout=0.1)
            except queue.Empty:
                continue
            if last is not None and (status.header.stamp <= last.header.stamp or
                                     self.loop.tick_time_of_stamp(status.header.stamp.to_nsec()) <= self.now_s):
                self.vehicle.resend_last()  # the emulator repeats a state until it has our answer to it
                continue
            if recorder and last is not None:
                waited = time.perf_counter()
                self.wait_for_recorder(recorder)
                recorder = ""
                wall0 += time.perf_counter() - waited   # the mission's wall time leaves the wait out
            last = status
            reason = self.tick(status)
        if reason is None:
            return None   # shut down from outside: no result
        result = self.loop.finish(self.now_s, reason, self.vehicle.armed_time_s,
                                  timing={"total_s": round(time.perf_counter() - wall0, 4)})
        path = self.recorder.write(result, self.out_dir, self.run_name)
        rospy.loginfo("navigation: mission over (%s): %s; result %s" % (reason, result.summary(), path))
        print(result.summary(), flush=True)
        print("result: %s" % path, flush=True)
        self.result = result
        return result


def loop_settings():
    """The schedule: the shared keys from the mission's namespace (set once there), the others private."""
    return LoopSettings.from_lookup(lambda name, default: rospy.get_param(name if name in SHARED else "~" + name,
                                                                          default))


def main(argv=None):
    rospy.init_node("uav4pe_navigation", argv=argv if argv is not None else sys.argv)

    def param(name, default):
        return rospy.get_param("~" + name, default)

    out = str(param("out", "")) or os.path.join(os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")), "runs")
    try:
        check_output_folder(out, "~out")   # before anything flies, not when the result is written at the end
        name = str(param("navigation", "navigation"))
        settings = param("settings", None)
        navigation = name if settings is None else parse_navigation_config(settings, rospy.resolve_name("~settings"))
        setup = load_mission_setup(str(param("conf", "conf7.1")), str(param("map", "map-16A")), param("seed", 0),
                                   float(param("max_run_time", 0.0)) or None, navigation,
                                   target_detection=str(param("target_detection", "")), navigation_name=name)
        node = NavigationNode(setup, loop_settings(), out, str(param("run_name", "")),
                              run_type=str(param("run_type", "simulation")),
                              clock=MissionClock(starts_at_first_tick=rospy.rostime.is_wallclock()))
    except Exception as err:  # a bad map, configuration or parameter: say which and stop the launch
        rospy.logfatal("navigation: %s" % err)
        sys.stderr.write("navigation: %s\n" % err)
        return 1
    rospy.loginfo("navigation: %s, %s, up to %.0f s of mission time on the %s clock" % (
        setup.grid.name, setup.conf_name, setup.max_run_time_s, "wall" if rospy.rostime.is_wallclock() else "sim"))
    recorder = str(param("wait_for_recorder", ""))
    result = node.run(recorder=rospy.resolve_name(recorder) if recorder else "")
    if result is not None and param("end_launch", False):
        end_launch()
    rospy.signal_shutdown("mission over")
    return 0 if result is not None else 1


def end_launch(timeout_s=10.0):
    """Ask the roslaunch that started this node to shut down (SIGINT, as Ctrl-C does) and wait until it stops this
    node: a mission that ended normally then ends its launch without roslaunch's "REQUIRED process has died"
    banner, which stays for a navigation that dies. Only a parent that is roslaunch itself is signalled."""
    parent = os.getppid()
    try:
        with open("/proc/%d/cmdline" % parent, "rb") as handle:
            command = handle.read().split(b"\0")
    except OSError:
        return False
    if not any(os.path.basename(part.decode(errors="replace")) == "roslaunch" for part in command[:2]):
        return False
    os.kill(parent, signal.SIGINT)
    deadline = time.monotonic() + timeout_s
    while not rospy.is_shutdown() and time.monotonic() < deadline:
        time.sleep(0.05)   # roslaunch's SIGINT to this node shuts rospy down
    return True


if __name__ == "__main__":
    sys.exit(main())
