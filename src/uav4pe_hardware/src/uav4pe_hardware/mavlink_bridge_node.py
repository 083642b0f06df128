"""The MAVLink bridge node: the vehicle of emulation and real modes, in the place the uavasr emulator takes in
simulation mode, so the navigation node runs unchanged. It flies a PX4 autopilot (PX4 SITL, the bundled
`uav4pe-px4-emulator`, or the real UAV over serial) through `uav4pe_hardware.mavlink_vehicle.MavlinkVehicle`.

Subscribes
  ~command (uav4pe_msgs/VehicleCommand): the navigation's setpoint, arm and mode requests of one tick.
  ~mocap (geometry_msgs/PoseStamped, ENU map frame; only with ~forward_mocap): motion-capture poses, forwarded
      to the autopilot as VISION_POSITION_ESTIMATE (ENU/FLU -> NED/FRD) as they arrive.
  ~emergency_stop (std_msgs/Empty): the first message lands now, a second one disarms (motors off, even airborne).
Publishes
  ~status (uav4pe_msgs/VehicleStatus) every navigation tick (~status_rate_hz of ROS time), from the autopilot's
      telemetry; ~pose (geometry_msgs/PoseStamped) at ~pose_rate_hz; ~battery (sensor_msgs/BatteryState) at 1 Hz;
      ~safety (std_msgs/String, latched): why the safety layer landed the UAV ("" while all is well);
  TF map -> ~body_frame (tf2) at ~pose_rate_hz, the autopilot's pose (the bridge owns the vehicle's pose here);
  /diagnostics (diagnostic_msgs/DiagnosticArray, diagnostic_updater, 1 Hz of ROS time): "MAVLink link" (heartbeat
      age, link losses, frames lost, mode, setpoint stream, rejected messages, safety) and "battery";
  /clock (rosgraph_msgs/Clock) when ~publish_clock (the emulation mode): the mission clock, 0 at start-up, running
      ~speed times the wall clock (the emulator's physics speed; 1 for PX4 SITL). Without it (the real mode) every
      stamp is ROS time, which is then the wall clock, like the motion capture's and the camera's.
Parameters
  ~fcu_url (str, "udp://127.0.0.1:14540@127.0.0.1:14580"): autopilot link URL (uav4pe_hardware.mavlink_transport),
      or param:NAME for the URL in the parameter NAME (uav4pe_hardware.link_params: emulation.launch's free port);
      nothing listens beyond loopback unless the URL names another address.
  ~connect_timeout_s (30.0), ~speed (1.0), ~publish_clock (true), ~status_rate_hz (5.0), ~pose_rate_hz (30.0),
  ~body_frame (str, "base_link").
  ~geofence_side_m (4.0; 0 disables), ~geofence_max_height_m (2.5), ~geofence_centre_x (0.0), ~geofence_centre_y
      (0.0): the flying area; leaving it lands the UAV and blocks further take-offs.
  ~command_timeout_s (10.0 wall seconds; 0: never): with no navigation command for that long (the navigation
      died, or hangs) the bridge stops streaming setpoints, so that PX4's offboard-loss failsafe takes over (hold
      COM_FAIL_ACT_T, then land in place) instead of the UAV holding the last setpoint until its battery runs out.
      Longer than the navigation's own waits for a due planner decision or camera frame (5 s each by default).
  ~forward_mocap (false): subscribe ~mocap and forward it.
  ~preflight (false): before the mission clock starts, run the uav4pe-preflight checks (with the mocap stream when
      ~forward_mocap) and exit with the report if the flight is not cleared. ~preflight_min_battery (the manifest's
      0.6), ~preflight_sample_s (2.0).
"""
import math
import sys
import threading
import time

import diagnostic_updater
import rospy
import tf2_ros
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState
from std_msgs.msg import Empty, String
from uav4pe_msgs.msg import VehicleCommand, VehicleStatus

from uav4pe_environments import frames, ros_frames
from uav4pe_hardware import link_params
from uav4pe_hardware.mavlink_link import LANDED_ON_GROUND, LinkConfig, MavlinkLink
from uav4pe_hardware.mavlink_vehicle import Geofence, MavlinkVehicle

MAP_FRAME = ros_frames.MAP_FRAME
#: the heartbeat age above which the link diagnostic warns (PX4 sends 1 Hz; the link counts as lost at 2 s)
HEARTBEAT_WARN_S = 1.5
LOW_BATTERY_WARN = 0.3
DEFAULT_FCU_URL = "udp://127.0.0.1:14540@127.0.0.1:14580"


class MavlinkBridge:
    """Callbacks convert and hand over; the main loop owns the clock and publishing."""

    def __init__(self, vehicle: MavlinkVehicle, speed: float, publish_clock: bool, status_rate_hz: float,
                 pose_rate_hz: float, forward_mocap: bool, mocap_monitor=None, command_timeout_s: float = 10.0,
                 body_frame=ros_frames.BODY_FRAME):
        self.vehicle = vehicle
        self.command_timeout_s = command_timeout_s
        self._last_command_wall_s = None   # time.monotonic() of the last navigation command
        self._stream_stopped = False
        self.body_frame = body_frame
        self.tf = tf2_ros.TransformBroadcaster()
        self.diagnostics = diagnostic_updater.Updater()
        self.diagnostics.setHardwareID(vehicle.link.config.url)
        self.diagnostics.add("MAVLink link", self.diagnose_link)
        self.diagnostics.add("battery", self.diagnose_battery)
        self.link = vehicle.link
        self.speed = speed
        self.status_rate_hz = status_rate_hz
        self.pose_rate_hz = pose_rate_hz
        self.mocap_monitor = mocap_monitor
        self.armed_time_s = 0.0
        self._lock = threading.Lock()
        self.rejected = 0
        self.pub_status = rospy.Publisher("~status", VehicleStatus, queue_size=20)
        self.pub_pose = rospy.Publisher("~pose", PoseStamped, queue_size=5)
        self.pub_battery = rospy.Publisher("~battery", BatteryState, queue_size=2)
        self.pub_safety = rospy.Publisher("~safety", String, queue_size=1, latch=True)
        self.pub_clock = rospy.Publisher("/clock", Clock, queue_size=10) if publish_clock else None
        self._published_safety = None
        rospy.Subscriber("~command", VehicleCommand, self.on_command, queue_size=50)
        rospy.Subscriber("~emergency_stop", Empty, self.on_emergency_stop, queue_size=5)
        if forward_mocap:
            rospy.Subscriber("~mocap", PoseStamped, self.on_mocap, queue_size=20)

    # --- callbacks ------------------------------------------------------------------------------------------
    def on_command(self, msg):
        p, v = msg.position, msg.velocity
        if not all(math.isfinite(x) for x in (p.x, p.y, p.z, v.x, v.y, v.z, msg.yaw_rad)) or \
                msg.setpoint_type > VehicleCommand.SETPOINT_VELOCITY or \
                msg.arm_request not in (VehicleCommand.ARM_NO_CHANGE, VehicleCommand.DISARM, VehicleCommand.ARM):
            self.rejected += 1
            rospy.logwarn_throttle(5.0, "mavlink bridge: rejected a VehicleCommand with a bad field")
            return
        vehicle = self.vehicle
        with self._lock:
            self._last_command_wall_s = time.monotonic()
            self._stream_stopped = False
        # order matters for PX4: setpoint first (the stream must run before OFFBOARD), then mode, then arming
        if msg.setpoint_type == VehicleCommand.SETPOINT_POSITION:
            vehicle.send_position_target(p.x, p.y, p.z, msg.yaw_rad)
        elif msg.setpoint_type == VehicleCommand.SETPOINT_VELOCITY:
            vehicle.send_velocity_target(v.x, v.y, v.z, msg.yaw_rad)
        if msg.mode_request:
            vehicle.request_mode(msg.mode_request)
        if msg.arm_request != VehicleCommand.ARM_NO_CHANGE:
            vehicle.request_arm(msg.arm_request == VehicleCommand.ARM)

    def on_mocap(self, msg):
        p, q = msg.pose.position, msg.pose.orientation
        if not all(math.isfinite(x) for x in (p.x, p.y, p.z, q.x, q.y, q.z, q.w)) or (q.x, q.y, q.z, q.w) == (0, 0,
                                                                                                          0, 0):
            self.rejected += 1
            rospy.logwarn_throttle(5.0, "mavlink bridge: rejected a mocap pose with a bad field")
            return
        if self.mocap_monitor is not None:
            self.mocap_monitor.observe((p.x, p.y, p.z))
        self.link.send_vision_position_estimate((p.x, p.y, p.z), frames.quaternion_to_euler(q.w, q.x, q.y, q.z))

    def on_emergency_stop(self, _msg):
        done = self.vehicle.emergency_stop()
        rospy.logwarn("mavlink bridge: EMERGENCY STOP (%s)" % ("landing now" if done == "land" else
                                                               "forced disarm"))

    def check_navigation(self, now_wall_s: float) -> bool:
        """Stop the setpoint stream when the navigation has been silent for ~command_timeout_s (PX4's offboard-loss
        failsafe then lands the UAV); True when it was stopped now."""
        with self._lock:
            last = self._last_command_wall_s
            if (self.command_timeout_s <= 0 or last is None or self._stream_stopped
                    or now_wall_s - last < self.command_timeout_s):
                return False
            self._stream_stopped = True
        self.link.stop_setpoint_stream()
        rospy.logwarn("mavlink bridge: no navigation command for %.1f s: setpoint stream stopped, the autopilot's "
                      "offboard-loss failsafe takes over (PX4: hold, then land in place)" % (now_wall_s - last))
        return True

    # --- publishing -----------------------------------------------------------------------------------------
    def publish_status(self, stamp, mission_s):
        t = self.link.telemetry()
        state = self.vehicle.state(mission_s)
        x, y, z = state.position_enu_m if all(math.isfinite(c) for c in state.position_enu_m) else (0.0, 0.0,
                                                                                                     0.0)
        status = VehicleStatus(yaw_rad=t.yaw_enu_rad if math.isfinite(t.yaw_enu_rad) else 0.0, armed=state.armed,
                               mode=state.mode, landed=t.landed_state == LANDED_ON_GROUND,
                               battery_fraction=state.battery_fraction, armed_time_s=self.armed_time_s,
                               link_lost=not state.connected)
        status.header.stamp, status.header.frame_id = stamp, MAP_FRAME
        status.position.x, status.position.y, status.position.z = x, y, z
        status.velocity.x, status.velocity.y, status.velocity.z = state.velocity_enu_m_s
        self.pub_status.publish(status)
        reason = self.vehicle.safety_reason or ""
        if reason != self._published_safety:
            self.pub_safety.publish(String(data=reason))
            self._published_safety = reason
            if reason:
                rospy.logwarn("mavlink bridge: safety landing: %s" % reason)
        return t

    def publish_pose(self, stamp):
        """The pose topic and the map -> base_link transform, from the autopilot's position and attitude."""
        t = self.link.telemetry()
        if t.position_enu_m is None or not all(math.isfinite(c) for c in t.position_enu_m):
            return
        q = frames.euler_to_quaternion(*t.attitude_rpy_enu_rad) if t.attitude_rpy_enu_rad is not None else \
            (1.0, 0.0, 0.0, 0.0)
        self.tf.sendTransform(ros_frames.transform_stamped(stamp, MAP_FRAME, self.body_frame, t.position_enu_m, q))
        if self.pub_pose.get_num_connections() > 0:
            self.pub_pose.publish(ros_frames.pose_stamped(stamp, t.position_enu_m, q))

    def publish_battery(self, stamp):
        t = self.link.telemetry()
        battery = BatteryState(percentage=t.battery_remaining if math.isfinite(t.battery_remaining) else float("nan"),
                               voltage=t.battery_voltage_v, current=t.battery_current_a, charge=float("nan"),
                               capacity=float("nan"), design_capacity=float("nan"), present=True,
                               power_supply_status=BatteryState.POWER_SUPPLY_STATUS_DISCHARGING if t.armed
                               else BatteryState.POWER_SUPPLY_STATUS_NOT_CHARGING,
                               power_supply_health=BatteryState.POWER_SUPPLY_HEALTH_UNKNOWN,
                               power_supply_technology=BatteryState.POWER_SUPPLY_TECHNOLOGY_LIPO,
                               location="autopilot %d" % t.autopilot_system)
        battery.header.stamp, battery.header.frame_id = stamp, self.body_frame
        self.pub_battery.publish(battery)

    # --- diagnostics (diagnostic_updater tasks; called from the main loop) -------------------------------------
    def diagnose_link(self, stat):
        t = self.link.telemetry()
        stats = self.link.stats
        age = time.monotonic() - t.heartbeat_time_s if math.isfinite(t.heartbeat_time_s) else math.inf
        if t.link_lost or not t.connected:
            stat.summary(DiagnosticStatus.ERROR, "link lost" if t.link_lost else "no heartbeat yet")
        elif self.vehicle.safety_reason:
            stat.summary(DiagnosticStatus.ERROR, "safety landing: %s" % self.vehicle.safety_reason)
        elif age > HEARTBEAT_WARN_S or t.failsafe_active:
            stat.summary(DiagnosticStatus.WARN, "autopilot failsafe" if t.failsafe_active else
                         "heartbeat %.1f s old" % age)
        else:
            stat.summary(DiagnosticStatus.OK, "connected, %s%s" % (t.mode, ", armed" if t.armed else ""))
        stat.add("url", self.link.config.url)
        stat.add("autopilot", "%d/%d" % (t.autopilot_system, t.autopilot_component))
        stat.add("mode", t.mode)
        stat.add("armed", str(t.armed))
        stat.add("landed state", t.landed_state_name)
        stat.add("heartbeat age (s)", "%.2f" % age)
        stat.add("heartbeats received", str(stats.heartbeats_in))
        stat.add("link losses", str(stats.link_losses))
        stat.add("frames lost (sequence gaps)", str(stats.sequence_gaps))
        stat.add("position rate (Hz)", "%.1f" % self.link.position_rate_hz())
        stat.add("setpoints sent", str(stats.setpoints_out))
        stat.add("rejected ROS messages", str(self.rejected))
        return stat

    def diagnose_battery(self, stat):
        t = self.link.telemetry()
        if not math.isfinite(t.battery_remaining):
            stat.summary(DiagnosticStatus.WARN, "no battery report yet")
        elif t.battery_remaining < LOW_BATTERY_WARN:
            stat.summary(DiagnosticStatus.WARN, "low: %.0f %%" % (100 * t.battery_remaining))
        else:
            stat.summary(DiagnosticStatus.OK, "%.0f %%" % (100 * t.battery_remaining))
        stat.add("remaining", "%.3f" % t.battery_remaining)
        stat.add("voltage (V)", "%.2f" % t.battery_voltage_v)
        stat.add("current (A)", "%.2f" % t.battery_current_a)
        return stat

    def run(self):
        """The mission clock: /clock every 10 ms of wall time, status / pose / battery on their ROS-time grids."""
        status_dt = 1.0 / self.status_rate_hz
        pose_dt = 1.0 / self.pose_rate_hz if self.pose_rate_hz > 0 else math.inf
        wall0 = time.monotonic()
        next_status, next_pose, next_battery = 0.0, 0.0, 0.0
        last_mission = 0.0
        while not rospy.is_shutdown():
            self.check_navigation(time.monotonic())
            mission_s = (time.monotonic() - wall0) * self.speed
            if self.link.telemetry().armed:
                self.armed_time_s += mission_s - last_mission
            last_mission = mission_s
            if self.pub_clock is not None:
                self.pub_clock.publish(Clock(clock=rospy.Time.from_sec(mission_s)))
            if mission_s >= next_status - 1e-9:
                tick = round(mission_s / status_dt) * status_dt if self.pub_clock is not None else None
                stamp = rospy.Time.from_sec(tick) if tick is not None else rospy.Time.now()
                self.publish_status(stamp, mission_s)
                next_status = (math.floor(mission_s / status_dt + 1e-9) + 1) * status_dt
            if mission_s >= next_pose:
                self.publish_pose(rospy.Time.from_sec(mission_s) if self.pub_clock is not None else rospy.Time.now())
                next_pose = mission_s + pose_dt
            if mission_s >= next_battery:
                self.publish_battery(rospy.Time.from_sec(mission_s) if self.pub_clock is not None else
                                     rospy.Time.now())
                next_battery = mission_s + 1.0
            self.diagnostics.update()
            time.sleep(0.01)


def _preflight(link, monitor, min_battery, sample_s, require_mocap):
    from dataclasses import replace

    from uav4pe_hardware.manifest import load_manifest
    from uav4pe_hardware.preflight import PreflightConfig, run_preflight
    thresholds = load_manifest().preflight
    if min_battery is not None:
        thresholds = replace(thresholds, min_battery_fraction=min_battery)
    thresholds = replace(thresholds, sample_s=sample_s)
    report = run_preflight(link, monitor, PreflightConfig(thresholds, require_mocap=require_mocap))
    return report


def main(argv=None):
    rospy.init_node("mavlink", argv=argv if argv is not None else sys.argv)
    try:
        url = link_params.resolve(str(rospy.get_param("~fcu_url", DEFAULT_FCU_URL)), rospy.get_param)
        speed = float(rospy.get_param("~speed", 1.0))
        if not (speed > 0 and math.isfinite(speed)):
            raise ValueError("~speed must be > 0, got %r" % speed)
        status_rate_hz = float(rospy.get_param("~status_rate_hz", 5.0))
        if not status_rate_hz > 0:
            raise ValueError("~status_rate_hz must be > 0, got %r" % status_rate_hz)
        side = float(rospy.get_param("~geofence_side_m", 4.0))
        geofence = Geofence.square(side, float(rospy.get_param("~geofence_max_height_m", 2.5)),
                                   (float(rospy.get_param("~geofence_centre_x", 0.0)),
                                    float(rospy.get_param("~geofence_centre_y", 0.0)))) if side > 0 else None
        link = MavlinkLink(LinkConfig(url=url), logger=lambda m: rospy.loginfo("mavlink: %s" % m))
        vehicle = MavlinkVehicle(link, geofence=geofence, log=lambda m: rospy.logwarn("mavlink vehicle: %s" % m))
    except (ValueError, ConnectionError, OSError) as err:
        rospy.logfatal("mavlink bridge: %s" % err)
        sys.stderr.write("mavlink bridge: %s\n" % err)
        return 1
    forward_mocap = bool(rospy.get_param("~forward_mocap", False))
    monitor = None
    if forward_mocap:
        from uav4pe_hardware.preflight import MocapMonitor
        monitor = MocapMonitor()
    bridge = MavlinkBridge(vehicle, speed, bool(rospy.get_param("~publish_clock", True)), status_rate_hz,
                           float(rospy.get_param("~pose_rate_hz", 30.0)), forward_mocap, monitor,
                           command_timeout_s=float(rospy.get_param("~command_timeout_s", 10.0)),
                           body_frame=str(rospy.get_param("~body_frame", ros_frames.BODY_FRAME)))
    try:
        vehicle.connect(float(rospy.get_param("~connect_timeout_s", 30.0)))
    except Exception as err:  # no heartbeat / link error: say so and end the launch
        rospy.logfatal("mavlink bridge: %s" % err)
        sys.stderr.write("mavlink bridge: %s\n" % err)
        vehicle.close()
        return 1
    t = link.telemetry()
    rospy.loginfo("mavlink bridge: autopilot %d/%d on %s, mode %s, battery %.0f %%" % (
        t.autopilot_system, t.autopilot_component, url, t.mode, 100 * t.battery_remaining))
    if bool(rospy.get_param("~preflight", False)):
        min_battery = rospy.get_param("~preflight_min_battery", None)
        report = _preflight(link, monitor, None if min_battery is None else float(min_battery),
                            float(rospy.get_param("~preflight_sample_s", 2.0)), require_mocap=forward_mocap)
        for line in report.text().splitlines():
            (rospy.loginfo if report.cleared else rospy.logerr)("preflight: %s" % line)
        print(report.text(), flush=True)
        if not report.cleared:
            rospy.logfatal("mavlink bridge: preflight NOT CLEARED; not starting the mission")
            vehicle.close()
            return 2
    try:
        bridge.run()
    finally:
        vehicle.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
