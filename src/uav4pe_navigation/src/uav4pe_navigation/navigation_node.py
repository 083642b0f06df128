"""The navigation node: the mission loop (uav4pe_navigation.mission) on ROS messages, on ROS time.

Subscribes
  ~command (uav4pe_msgs/Action, default /uav4pe_mission_planner/command): planner actions, each stamped with its
      due time. Unknown action numbers are rejected with a throttled warning and change nothing.
  ~vehicle_status (uav4pe_msgs/VehicleStatus, default /uavasr/status): the vehicle's state; one navigation tick
      runs per message (lock-step with the emulator: a repeated state is answered with the last command again).
  ~vision/surface (uav4pe_msgs/SurfaceObservation) and ~vision/markers (uav4pe_msgs/MarkerDetectionArray), from
      the vision node (remap to /uav4pe_vision/surface and /uav4pe_vision/markers): the surface under the UAV
      (reported in ~state) and the target marker, which finds the target with ~target_detection vision.
Publishes
  ~vehicle_command (uav4pe_msgs/VehicleCommand, default /uavasr/command): one per tick (setpoint, arm, mode).
  ~state (uav4pe_msgs/MissionState): every navigation tick (5 Hz of ROS time).
  ~map (uav4pe_msgs/Map, latched): at start and whenever a cell is explored.
  ~path (nav_msgs/Path): the flown trajectory, 1 Hz; ~markers (visualization_msgs/MarkerArray): cells, target,
      UAV and the status text, 1 Hz and on every explored cell (both only while someone subscribes).
  TF map -> base_link (tf2), every tick.
Parameters
  ~map (str, "map-16A"): map name or file. ~conf (str, "conf7.1"): configuration name or file (the run length,
  the planner's n_steps and the result record). ~seed (int, 0): recorded in the result. ~max_run_time (float,
  0 = the configuration's). ~navigation (str, "navigation"): navigation settings preset or YAML file.
  ~target_detection (str, "" = the navigation settings' value): "vision" (the camera finds the target; the
  simulation launch file's default, with the camera and vision nodes) or "position" (reaching the target cell).
  The schedule (uav4pe_navigation.mission.LoopSettings): ~planning_period_s (10.0), ~first_decision_s (0.0): when
  planner decisions are due; the tick at a due time waits up to ~planner_wait_s (5.0) wall seconds for it
  (~first_planner_wait_s = 60 for the first), so that the mission is the same as in the headless simulator.
  ~planner_timeout_periods (3): with no planner action for that many periods the navigation hovers, then
  (~failsafe_hover_s = 5) lands on the nearest safe cell. ~vision_rate_hz (0 = do not wait): the camera's frame
  rate; with vision detection the tick at or after each frame time waits up to ~vision_wait_s (5.0;
  ~first_vision_wait_s = 60) for that frame's results; after a timeout the node warns and stops waiting.
  ~out (str, "" = $ROS_HOME/runs): folder of the run's event log and result file. ~run_name (str, "").
  ~run_type (str, "simulation"): the result's type ("simulation", "emulation" or "real"; the CSV's type column).
The node exits (and, being required, ends the launch) when the map is explored and the UAV landed, or at the
maximum run time, after writing the event log and the result. Bad parameters stop it at once, named.
"""
import os
import queue
import sys
import time

import rospy
import tf2_ros
from nav_msgs.msg import Path
from uav4pe_msgs.msg import (Action, MarkerDetectionArray, MissionState, SurfaceObservation, VehicleCommand,
                             VehicleStatus)
from uav4pe_msgs.msg import Map as MapMsg
from visualization_msgs.msg import MarkerArray

from uav4pe_environments.schedule import Periodic
from uav4pe_navigation import ros_conversions as conv
from uav4pe_navigation.executor import ActionExecutor
from uav4pe_navigation.inboxes import DecisionInbox, VisionInbox
from uav4pe_navigation.mission import LoopSettings, MissionLoop
from uav4pe_navigation.mission_setup import load_mission_setup
from uav4pe_navigation.recorder import MissionRecorder
from uav4pe_navigation.ros_vehicle import RosEmulatorVehicle

EVERY_SECOND = Periodic(1.0)  # the path and the rviz view


class NavigationNode:
    """Wires the mission loop to ROS; the loop runs in the main thread (`run`), callbacks only convert and queue."""

    def __init__(self, setup, settings, out_dir, run_name="", run_type="simulation"):
        self.grid, self.out_dir, self.run_name = setup.grid, out_dir, run_name
        self.vehicle = RosEmulatorVehicle(rospy.Publisher("~vehicle_command", VehicleCommand, queue_size=50))
        self.recorder = MissionRecorder(setup.conf_name, self.grid.name, setup.seed, setup.max_run_time_s,
                                        setup.nav_config.strategy, setup.nav_config.battery.model,
                                        setup.navigation_name, settings.planning_period_s, kind=run_type)
        self.executor = ActionExecutor(self.grid, self.vehicle, setup.nav_config, emit=self.recorder.log)
        self.loop = MissionLoop(self.executor, self.recorder, setup.max_run_time_s, settings,
                                max_decisions=setup.max_decisions, warn=rospy.logwarn)
        self.decisions = DecisionInbox(should_stop=rospy.is_shutdown)
        self.vision = VisionInbox(should_stop=rospy.is_shutdown)
        self.statuses = queue.Queue()
        self.pub_state = rospy.Publisher("~state", MissionState, queue_size=20)
        self.pub_map = rospy.Publisher("~map", MapMsg, queue_size=1, latch=True)
        self.pub_path = rospy.Publisher("~path", Path, queue_size=1)
        self.pub_markers = rospy.Publisher("~markers", MarkerArray, queue_size=1)
        self.tf = tf2_ros.TransformBroadcaster()
        self.path = Path()
        self.path.header.frame_id = conv.MAP_FRAME
        self.explored_published = -1
        self.result = None
        rospy.Subscriber("~command", Action, self.on_action, queue_size=100)
        rospy.Subscriber("~vehicle_status", VehicleStatus, self.on_status, queue_size=1000)
        rospy.Subscriber("~vision/surface", SurfaceObservation, self.on_surface, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("~vision/markers", MarkerDetectionArray, self.on_markers, queue_size=10, tcp_nodelay=True)

    # --- callbacks: convert and queue, nothing else -------------------------------------------------------------
    def on_action(self, msg):
        decision = conv.decision(msg)
        if decision is None:
            rospy.logwarn_throttle(5.0, "navigation: ignoring an Action with unknown action %d" % msg.action)
            return
        self.decisions.put(decision)

    def on_status(self, msg):
        if not conv.status_is_finite(msg):
            rospy.logwarn_throttle(5.0, "navigation: ignoring a VehicleStatus with a non-finite field")
            return
        self.statuses.put(msg)

    def on_surface(self, msg):
        observation = conv.surface_observation(msg)
        if observation is None:
            rospy.logwarn_throttle(5.0, "navigation: ignoring a SurfaceObservation with unknown type %d"
                                   % msg.surface_type)
            return
        self.vision.put("surface", observation.stamp_s, observation)

    def on_markers(self, msg):
        self.vision.put("markers", msg.header.stamp.to_sec(), conv.target_observation(msg))

    # --- the mission (main thread) ------------------------------------------------------------------------------
    def tick(self, status):
        """One navigation tick; returns the end reason when the mission is over, else None."""
        now = self.loop.tick_time(status.header.stamp.to_sec())
        self.vehicle.set_status(status)
        state = self.vehicle.state(now)
        reason = self.loop.tick(now, state, self.decisions, self.vision)
        if reason is None:
            self.vehicle.flush(status.header.stamp)
            self.publish(status.header.stamp, status.yaw_rad, state)
        return reason

    def publish(self, stamp, yaw_rad, state):
        ex = self.executor
        self.pub_state.publish(conv.mission_state(ex, state, self.grid, self.loop.emergency_reason, stamp))
        self.tf.sendTransform(conv.base_link_transform(state.position_enu_m, yaw_rad, stamp))
        changed = ex.exploration.explored_count != self.explored_published
        if changed:
            self.pub_map.publish(conv.map_message(conv.live_grid(self.grid, ex), stamp))
            self.explored_published = ex.exploration.explored_count
        second = EVERY_SECOND.due(stamp.to_sec())
        if second:
            self.path.poses.append(conv.pose_stamped(state.position_enu_m, yaw_rad, stamp))
        if (second or changed) and self.pub_markers.get_num_connections() > 0:
            self.pub_markers.publish(conv.mission_view(ex, self.grid, state, stamp))
        if second and self.pub_path.get_num_connections() > 0:
            self.path.header.stamp = stamp
            self.pub_path.publish(self.path)

    def run(self):
        self.pub_map.publish(conv.map_message(conv.live_grid(self.grid, self.executor), rospy.Time.now()))
        wall0 = time.perf_counter()
        reason, last = None, None
        while not rospy.is_shutdown() and reason is None:
            try:
                status = self.statuses.get(timeout=0.1)
            except queue.Empty:
                continue
            if last is not None and status.header.stamp <= last.header.stamp:
                self.vehicle.resend_last()  # the emulator repeats a state until it has our answer to it
                continue
            last = status
            reason = self.tick(status)
        if reason is None:
            return None   # shut down from outside: no result
        result = self.loop.finish(self.loop.tick_time(last.header.stamp.to_sec()), reason, self.vehicle.armed_time_s,
                                  timing={"total_s": round(time.perf_counter() - wall0, 4)})
        path = self.recorder.write(result, self.out_dir, self.run_name or None)
        rospy.loginfo("navigation: mission over (%s): %s; result %s" % (reason, result.summary(), path))
        print(result.summary(), flush=True)
        print("result: %s" % path, flush=True)
        self.result = result
        return result


def main(argv=None):
    rospy.init_node("uav4pe_navigation", argv=argv if argv is not None else sys.argv)

    def param(name, default):
        return rospy.get_param("~" + name, default)

    out = str(param("out", "")) or os.path.join(os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")), "runs")
    try:
        setup = load_mission_setup(str(param("conf", "conf7.1")), str(param("map", "map-16A")), param("seed", 0),
                                   float(param("max_run_time", 0.0)) or None, str(param("navigation", "navigation")),
                                   target_detection=str(param("target_detection", "")))
        node = NavigationNode(setup, LoopSettings.from_lookup(param), out, str(param("run_name", "")),
                              run_type=str(param("run_type", "simulation")))
    except Exception as err:  # a bad map, configuration or parameter: say which and stop the launch
        rospy.logfatal("navigation: %s" % err)
        sys.stderr.write("navigation: %s\n" % err)
        return 1
    rospy.loginfo("navigation: %s, %s, up to %.0f s" % (setup.grid.name, setup.conf_name, setup.max_run_time_s))
    result = node.run()
    rospy.signal_shutdown("mission over")
    return 0 if result is not None else 1


if __name__ == "__main__":
    sys.exit(main())
