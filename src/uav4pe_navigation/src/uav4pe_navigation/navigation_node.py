"""The navigation node: executes the planner's actions on the vehicle, watches safety, reports the mission.

Subscribes
  ~command (uav4pe_msgs/Action, default /uav4pe_mission_planner/command): planner actions. Unknown action
      numbers are rejected with a throttled warning and change nothing.
  ~vehicle_status (uav4pe_msgs/VehicleStatus, default /uavasr/status): the emulated vehicle's state; one
      navigation tick runs per message (lock-step with the emulator).
  ~vision/surface (uav4pe_msgs/SurfaceObservation) and ~vision/markers (uav4pe_msgs/MarkerDetectionArray), from
      the vision node (remap to /uav4pe_vision/surface and /uav4pe_vision/markers): the surface under the UAV
      (reported in ~state) and the target marker, which finds the target with ~target_detection vision. Applied
      at the next tick; with ~vision_rate_hz > 0 each tick first waits for the results of the camera frame due at
      that tick (vision lock-step: the mission then equals the headless simulator's with vision in the loop).
Publishes
  ~vehicle_command (uav4pe_msgs/VehicleCommand, default /uavasr/command): one per tick (setpoint, arm, mode).
  ~state (uav4pe_msgs/MissionState): every navigation tick (5 Hz of ROS time).
  ~map (uav4pe_msgs/Map, latched): at start and whenever a cell is explored.
  ~path (nav_msgs/Path): the flown trajectory, 1 Hz; ~markers (visualization_msgs/MarkerArray): cells, target,
      UAV and the status text, 1 Hz and on every explored cell (both only while someone subscribes).
  TF map -> base_link (tf2), every tick.
Parameters
  ~map (str, "map-16A"): map name or file. ~conf (str, "conf7.1"): configuration name or file (for the run
  length and the result record). ~seed (int, 0): recorded in the result. ~max_run_time (float, 0 = the
  configuration's). ~navigation (str, "navigation"): navigation settings preset or YAML file.
  ~planning_period_s (10.0), ~first_decision_s (0.0): when planner decisions are due; the tick at a due time
  waits (up to ~planner_wait_s = 5.0 wall seconds, ~first_planner_wait_s = 60 for the first) for that decision,
  so that the mission is the same as in the headless simulator (no wait while the failsafe is active). ~planner_timeout_periods (3): with no planner
  action for that many periods the navigation hovers, then (~failsafe_hover_s = 5) lands on the nearest safe cell.
  ~out (str, "" = $ROS_HOME/runs): folder of the run's event log and result file. ~run_name (str, "").
  ~run_type (str, "simulation"): the result's type ("simulation", "emulation" or "real"; the CSV's type column).
  ~target_detection (str, "" = the navigation settings' value): "vision" (the camera finds the target; the
  simulation launch file's default, with the camera and vision nodes) or "position" (reaching the target cell).
  ~vision_rate_hz (float, 0 = do not wait): the emulated camera's frame rate, for the vision lock-step;
  ~vision_wait_s (5.0) and ~first_vision_wait_s (60.0): wall-clock bounds of one wait; after a timeout the node
  warns and carries on without waiting for vision.
The node exits (and, being required, ends the launch) when the map is explored and the UAV landed, or at the
maximum run time, after writing the event log and the result.
"""
import math
import os
import queue
import sys
import threading
import time

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Path
from uav4pe_msgs.msg import (Action, MarkerDetectionArray, MissionState, SurfaceObservation, VehicleCommand,
                              VehicleStatus)
from uav4pe_msgs.msg import Map as MapMsg
from visualization_msgs.msg import MarkerArray

from uav4pe_environments.maps import load_map
from uav4pe_navigation import ros_conversions as conv
from uav4pe_navigation.config import load_navigation_config
from uav4pe_navigation.executor import LANDED, ActionExecutor
from uav4pe_environments.geometry import cell_to_world, world_to_cell
from uav4pe_navigation.ros_vehicle import RosEmulatorVehicle
from uav4pe_navigation.watchdog import PlannerWatchdog

N_ACTIONS = 5


class MissionSetup:
    """Everything the node needs, loaded and validated before any ROS traffic (errors name the input)."""

    def __init__(self, map_name, conf, seed, max_run_time_s, navigation, target_detection=""):
        from uav4pe_experiments.simulator import default_max_run_time
        from uav4pe_mission_planner.config import load_config
        self.grid = load_map(map_name)
        self.config = load_config(conf)
        self.conf_name = self.config.name
        self.nav_config = load_navigation_config(navigation)
        self.navigation_name = str(navigation)
        if target_detection and target_detection != self.nav_config.target_detection:
            import dataclasses
            self.nav_config = dataclasses.replace(self.nav_config, target_detection=target_detection)
            self.navigation_name += "+" + target_detection
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError("seed must be a non-negative integer, got %r" % (seed,))
        self.seed = seed
        if max_run_time_s < 0 or not math.isfinite(max_run_time_s):
            raise ValueError("max_run_time must be a positive number of seconds (0 = the configuration's), got %r"
                             % max_run_time_s)
        self.max_run_time_s = max_run_time_s or default_max_run_time(self.config)


class NavigationNode:
    def __init__(self, setup, period_s, first_decision_s, planner_wait_s, first_planner_wait_s,
                 timeout_periods, failsafe_hover_s, out_dir, run_name,
                 run_type="simulation"):
        from uav4pe_navigation.recorder import MissionRecorder
        self.setup = setup
        self.grid = setup.grid
        self.period_s = period_s
        self.first_decision_s = first_decision_s
        self.planner_wait_s = planner_wait_s
        self.first_planner_wait_s = first_planner_wait_s
        self.out_dir = out_dir
        self.run_name = run_name
        self.nav_dt = 1.0 / setup.nav_config.loop_rate_hz
        self.actions = queue.Queue()
        self.statuses = queue.Queue()
        self.pub_command = rospy.Publisher("~vehicle_command", VehicleCommand, queue_size=50)
        self.vehicle = RosEmulatorVehicle(self.pub_command)
        self.recorder = MissionRecorder(setup.conf_name, self.grid.name, setup.seed, setup.max_run_time_s,
                                        setup.nav_config.strategy, setup.nav_config.battery.model,
                                        setup.navigation_name, period_s, kind=run_type)
        self.executor = ActionExecutor(self.grid, self.vehicle, setup.nav_config, emit=self.recorder.log)
        self.watchdog = PlannerWatchdog(period_s, timeout_periods, failsafe_hover_s, start_s=first_decision_s)
        self.pub_state = rospy.Publisher("~state", MissionState, queue_size=20)
        self.pub_map = rospy.Publisher("~map", MapMsg, queue_size=1, latch=True)
        self.pub_path = rospy.Publisher("~path", Path, queue_size=1)
        self.pub_markers = rospy.Publisher("~markers", MarkerArray, queue_size=1)
        self.tf = tf2_ros.TransformBroadcaster()
        self.path = Path()
        self.path.header.frame_id = conv.MAP_FRAME
        self.explored_published = -1
        self.decisions = 0
        self.result = None
        rospy.Subscriber("~command", Action, self.on_action, queue_size=100)
        rospy.Subscriber("~vehicle_status", VehicleStatus, self.on_status, queue_size=1000)
        self.vision_seen = queue.Queue()
        self.vision_cond = threading.Condition()
        self.vision_stamps = {"surface": -math.inf, "markers": -math.inf}
        self.vision_rate_hz = 0.0
        self.vision_wait_s = 5.0
        self.first_vision_wait_s = 60.0
        self.vision_frames_applied = 0
        rospy.Subscriber("~vision/surface", SurfaceObservation, self.on_surface, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("~vision/markers", MarkerDetectionArray, self.on_markers, queue_size=10, tcp_nodelay=True)

    # --- callbacks: validate and queue, nothing else ------------------------------------------------------------
    def on_action(self, msg):
        if msg.action >= N_ACTIONS:
            rospy.logwarn_throttle(5.0, "navigation: ignoring an Action with unknown action %d" % msg.action)
            return
        self.actions.put(msg)

    def on_status(self, msg):
        p, v = msg.position, msg.velocity
        if not all(math.isfinite(x) for x in (p.x, p.y, p.z, v.x, v.y, v.z, msg.battery_fraction)):
            rospy.logwarn_throttle(5.0, "navigation: ignoring a VehicleStatus with a non-finite field")
            return
        self.statuses.put(msg)

    def on_surface(self, msg):
        if msg.surface_type not in (SurfaceObservation.SAFE, SurfaceObservation.UNKNOWN,
                                    SurfaceObservation.DANGEROUS):
            rospy.logwarn_throttle(5.0, "navigation: ignoring a SurfaceObservation with unknown type %d"
                                   % msg.surface_type)
            return
        stamp = msg.header.stamp.to_sec()
        self.vision_seen.put((stamp, int(msg.surface_type), None, None))
        self._vision_frame_done("surface", stamp)

    def on_markers(self, msg):
        stamp = msg.header.stamp.to_sec()
        for marker in msg.markers:
            x, y = marker.position.x, marker.position.y
            if marker.is_target and marker.located and math.isfinite(x) and math.isfinite(y):
                self.vision_seen.put((stamp, None, (marker.cell_row, marker.cell_col), (x, y)))
                break
        self._vision_frame_done("markers", stamp)

    def _vision_frame_done(self, kind, stamp):
        with self.vision_cond:
            self.vision_stamps[kind] = max(self.vision_stamps[kind], stamp)
            self.vision_cond.notify_all()

    def configure_vision_lockstep(self, rate_hz, wait_s, first_wait_s):
        """Wait at each tick for the vision results of the camera frame due then (rate_hz 0: never wait)."""
        if not (rate_hz >= 0 and math.isfinite(rate_hz)) or not wait_s > 0 or not first_wait_s > 0:
            raise ValueError("~vision_rate_hz must be >= 0 and the vision waits positive, got %r, %r, %r"
                             % (rate_hz, wait_s, first_wait_s))
        if self.setup.nav_config.target_detection == "vision":
            self.vision_rate_hz = float(rate_hz)
        self.vision_wait_s, self.first_vision_wait_s = float(wait_s), float(first_wait_s)

    def _frame_time(self, now):
        return math.floor(now * self.vision_rate_hz + 1e-6) / self.vision_rate_hz

    def _wait_vision(self, now):
        """Block (wall clock, bounded) until the surface and markers of the frame due at `now` have arrived."""
        if self.vision_rate_hz <= 0:
            return
        frame_s = self._frame_time(now)
        limit = self.first_vision_wait_s if self.vision_frames_applied == 0 else self.vision_wait_s
        deadline = time.monotonic() + limit
        with self.vision_cond:
            while not rospy.is_shutdown():
                if min(self.vision_stamps.values()) >= frame_s - 1e-6:
                    return
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self.vision_cond.wait(min(0.05, left))
        if not rospy.is_shutdown():
            rospy.logwarn("navigation: no vision result for the camera frame at %.2f s within %.1f s; carrying on "
                          "without waiting for vision" % (frame_s, limit))
            self.recorder.log.add(now, "vision_wait_timeout", frame_s=round(frame_s, 3))
            self.vision_rate_hz = 0.0

    def _apply_vision(self, now):
        """Hand what the vision node saw since the last tick to the executor (in lock-step: only results of the
        frame due now, older repeats are dropped)."""
        oldest = self._frame_time(now) - 1e-6 if self.vision_rate_hz > 0 else -math.inf
        applied = False
        while True:
            try:
                stamp, surface, cell, position = self.vision_seen.get_nowait()
            except queue.Empty:
                break
            if stamp >= oldest:
                self.executor.observe_vision(now, surface, cell, position)
                applied = True
        if applied:
            self.vision_frames_applied += 1

    # --- the mission loop (main thread) -------------------------------------------------------------------------
    def _due(self, now):
        k = (now - self.first_decision_s) / self.period_s
        return k > -1e-9 and abs(k - round(k)) < 1e-6

    def _wait_action(self, now):
        """The planner's decision for the tick at `now`, waiting on the wall clock; None if it did not come."""
        limit = self.first_planner_wait_s if self.decisions == 0 else self.planner_wait_s
        if self.watchdog.active:
            limit = 0.05  # the planner is silent: do not hold the mission up waiting for it
        deadline = time.monotonic() + limit
        while not rospy.is_shutdown():
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            try:
                msg = self.actions.get(timeout=min(0.05, left))
            except queue.Empty:
                continue
            stamp = msg.header.stamp.to_sec()
            if abs(stamp - now) < 1e-6:
                return msg
            if stamp > now:   # a decision from the future: keep it for its own tick
                self.actions.put(msg)
                continue
            self._apply(msg, now)  # a late or manual command: applied now
        return None

    def _apply(self, msg, now):
        info = {"tree_queries": msg.tree_queries, "root_values": list(msg.root_values),
                "belief": list(msg.belief)}
        self.recorder.decision(now, int(msg.action), info, self.executor.flight_state)
        self.executor.command(int(msg.action), now)
        self.watchdog.on_command(now)
        self.decisions += 1

    def tick(self, status):
        """One navigation tick; returns the end reason when the mission is over, else None."""
        # tick times as the headless simulator computes them (tick index x period), not rounded via nanoseconds
        now = round(status.header.stamp.to_sec() / self.nav_dt) * self.nav_dt
        self.vehicle.set_status(status)
        state = self.vehicle.state(now)
        self.recorder.sample(state.position_enu_m, state.battery_fraction)
        if self.executor.mission_complete:
            return "explored_and_landed"
        if now >= self.setup.max_run_time_s - 1e-9:
            return "max_run_time"
        if self._due(now):
            msg = self._wait_action(now)
            if msg is not None:
                self._apply(msg, now)
        while True:   # commands that arrived outside the schedule (manual, late)
            try:
                msg = self.actions.get_nowait()
            except queue.Empty:
                break
            if msg.header.stamp.to_sec() > now + 1e-6:
                self.actions.put(msg)
                break
            self._apply(msg, now)
        failsafe = self.watchdog.check(now, airborne=self.executor.flight_state != LANDED)
        if failsafe is not None:
            rospy.logwarn("navigation: no planner action for %.0f s: failsafe %s"
                          % (now - self.watchdog.last_command_s, "hover" if failsafe == 1 else "land"))
            self.recorder.log.add(now, "planner_failsafe", action=failsafe)
            self.executor.command(failsafe, now)
        self._wait_vision(now)
        self._apply_vision(now)
        self.executor.update(now, state)
        self.vehicle.flush(status.header.stamp)
        self.publish(status, state)
        return None

    def publish(self, status, state):
        stamp = status.header.stamp
        ex = self.executor
        x, y, z = state.position_enu_m
        row, col = world_to_cell(x, y, self.grid.cell_size_m, self.grid.start_cell)
        emergency = bool(getattr(ex, "_emergency", False)) or self.watchdog.active
        reason = ("battery" if getattr(ex, "_emergency", False) else
                  ("planner silent" if self.watchdog.active else ""))
        msg = MissionState(flight_state=ex.flight_state, cell_row=row, cell_col=col, altitude_m=z,
                           explored_fraction=ex.exploration.fraction, target_found=ex.exploration.target_found,
                           battery_fraction=state.battery_fraction, takeoff_count=ex.takeoffs,
                           command_count=ex.commands_received, emergency=emergency, emergency_reason=reason,
                           mission_time_s=stamp.to_sec(),
                           surface_type=SurfaceObservation.UNKNOWN if ex.surface_type is None else ex.surface_type)
        if ex.target_found_position_m is not None:
            msg.target_position.x, msg.target_position.y = ex.target_found_position_m
        msg.header.stamp, msg.header.frame_id = stamp, conv.MAP_FRAME
        self.pub_state.publish(msg)
        tf = TransformStamped()
        tf.header.stamp, tf.header.frame_id, tf.child_frame_id = stamp, conv.MAP_FRAME, "base_link"
        tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = x, y, z
        tf.transform.rotation.z, tf.transform.rotation.w = math.sin(status.yaw_rad / 2), math.cos(status.yaw_rad / 2)
        self.tf.sendTransform(tf)
        explored = ex.exploration.explored_count
        changed = explored != self.explored_published
        if changed:
            self.pub_map.publish(self._map_msg(stamp))
            self.explored_published = explored
        ticks = int(round(stamp.to_sec() / self.nav_dt))
        second = ticks % int(round(1.0 / self.nav_dt)) == 0
        if second:
            self.path.poses.append(conv.pose_stamped(state.position_enu_m, status.yaw_rad, stamp))
        if (second or changed) and self.pub_markers.get_num_connections() > 0:
            target = self.grid.target_cells()[0] if self.grid.target_cells() else None
            text = conv.status_text(ex.flight_state, ex.exploration.fraction, state.battery_fraction,
                                    ex.exploration.target_found)
            self.pub_markers.publish(conv.mission_markers(self._live_grid(), target, ex.exploration.target_found,
                                                          state.position_enu_m, text, stamp))
        if second and self.pub_path.get_num_connections() > 0:
            self.path.header.stamp = stamp
            self.pub_path.publish(self.path)

    def _live_grid(self):
        return type(self.grid)(name=self.grid.name, cells=self.executor.exploration.cells,
                               cell_size_m=self.grid.cell_size_m, start_cell=self.grid.start_cell)

    def _map_msg(self, stamp):
        return conv.map_message(self._live_grid(), stamp)

    def run(self):
        self.pub_map.publish(self._map_msg(rospy.Time.now()))
        wall0 = time.perf_counter()
        reason = None
        last_status = None
        while not rospy.is_shutdown() and reason is None:
            try:
                status = self.statuses.get(timeout=0.1)
            except queue.Empty:
                continue
            if last_status is not None and status.header.stamp <= last_status.header.stamp:
                self.vehicle.resend_last()  # the emulator repeats a state until it has our answer to it
                continue
            last_status = status
            reason = self.tick(status)
        if reason is None:
            return None   # shut down from outside: no result
        now = last_status.header.stamp.to_sec()
        if reason == "max_run_time":
            now = self.setup.max_run_time_s
        result = self.recorder.finish(now, reason, self.executor, self.vehicle.armed_time_s,
                                      timing={"total_s": round(time.perf_counter() - wall0, 4)})
        path = self.recorder.write(result, self.out_dir, self.run_name or None)
        rospy.loginfo("navigation: mission over (%s): %s; result %s" % (reason, result.summary(), path))
        print(result.summary(), flush=True)
        print("result: %s" % path, flush=True)
        self.result = result
        return result


def main(argv=None):
    rospy.init_node("uav4pe_navigation", argv=argv if argv is not None else sys.argv)
    try:
        setup = MissionSetup(str(rospy.get_param("~map", "map-16A")), str(rospy.get_param("~conf", "conf7.1")),
                             rospy.get_param("~seed", 0), float(rospy.get_param("~max_run_time", 0.0)),
                             str(rospy.get_param("~navigation", "navigation")),
                             str(rospy.get_param("~target_detection", "")))
        period_s = float(rospy.get_param("~planning_period_s", 10.0))
        if not period_s > 0:
            raise ValueError("~planning_period_s must be > 0, got %r" % period_s)
    except Exception as err:  # a bad map, configuration or parameter: say which and stop the launch
        rospy.logfatal("navigation: %s" % err)
        sys.stderr.write("navigation: %s\n" % err)
        return 1
    out = str(rospy.get_param("~out", "")) or os.path.join(os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")),
                                                          "runs")
    node = NavigationNode(setup, period_s, float(rospy.get_param("~first_decision_s", 0.0)),
                          float(rospy.get_param("~planner_wait_s", 5.0)),
                          float(rospy.get_param("~first_planner_wait_s", 60.0)),
                          float(rospy.get_param("~planner_timeout_periods", 3.0)),
                          float(rospy.get_param("~failsafe_hover_s", 5.0)), out, str(rospy.get_param("~run_name", "")),
                          run_type=str(rospy.get_param("~run_type", "simulation")))
    try:
        node.configure_vision_lockstep(float(rospy.get_param("~vision_rate_hz", 0.0)),
                                       float(rospy.get_param("~vision_wait_s", 5.0)),
                                       float(rospy.get_param("~first_vision_wait_s", 60.0)))
    except ValueError as err:
        rospy.logfatal("navigation: %s" % err)
        sys.stderr.write("navigation: %s\n" % err)
        return 1
    rospy.loginfo("navigation: %s, %s, up to %.0f s" % (setup.grid.name, setup.conf_name, setup.max_run_time_s))
    result = node.run()
    rospy.signal_shutdown("mission over")
    return 0 if result is not None else 1


if __name__ == "__main__":
    sys.exit(main())
