"""The uavasr-style emulator node: the core dynamics and battery, and the simulated clock.

Subscribes
  ~command (uav4pe_msgs/VehicleCommand): the navigation's command of one tick (setpoint, arm and mode requests).
  ~setpoint/position (geometry_msgs/PoseStamped, ENU map frame): track this position at zero velocity.
  ~setpoint/velocity (geometry_msgs/TwistStamped, ENU): track this linear velocity.
  Commands and setpoints with NaN or infinite fields, or unknown enum values, are rejected with a throttled
  warning and change nothing.
Publishes
  ~pose (geometry_msgs/PoseStamped) and ~odom (nav_msgs/Odometry) every dynamics tick (50 Hz of ROS time);
  ~status (uav4pe_msgs/VehicleStatus) every navigation tick (5 Hz); ~battery (sensor_msgs/BatteryState) at 1 Hz;
  TF map -> ~body_frame (tf2), the UAV's pose, with every status (the emulator owns the vehicle's pose);
  /clock (rosgraph_msgs/Clock) when ~publish_clock is true: every dynamics tick, or in lock-step every
  navigation tick (ROS time then moves in navigation ticks, which is all the other nodes wait on).
  ~pose and ~odom are skipped while nobody subscribes.
Services
  ~arming (std_srvs/SetBool): arm (true) or disarm (false); always accepted, as uavasr does.
  ~set_mode (uav4pe_msgs/SetMode): PX4-style mode name; unknown names are refused.
Parameters
  ~rate_hz (50), ~w0_xy (1.0), ~w0_z (1.0), ~max_vel_xy (2.5), ~max_vel_z (1.0), ~auto_disarm_height_m (0.2):
      the uavasr dynamics (uav4pe_environments.dynamics.DynamicsParams).
  ~battery_model ("draining" | "constant"), ~battery_initial_fraction (1.0), ~flight_endurance_s (600),
      ~charge_time_s (1200), ~battery_constant_fraction (0.58): the battery (uav4pe_environments.battery).
  ~status_rate_hz (5): the navigation tick rate; must divide ~rate_hz. ~body_frame (str, "base_link").
  ~publish_clock (bool, true): own /clock (the launch file sets /use_sim_time).
  ~speed (float, 0): simulated seconds per wall-clock second; 0 runs as fast as the lock-step allows.
  ~lockstep (bool, true): after each status message wait for the navigation's ~command of that tick before
      advancing (so the ROS mode flies exactly like the headless simulator); ~lockstep_timeout_s (30.0) and
      ~startup_timeout_s (120.0) bound the wait on the wall clock, after which the emulator carries on alone.
As the owner of /clock the node paces itself on the wall clock (it defines ROS time); the other nodes use ROS time.
"""
import math
import queue
import sys
import threading
import time

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState
from std_srvs.srv import SetBool, SetBoolResponse
from uav4pe_msgs.msg import VehicleCommand, VehicleStatus
from uav4pe_msgs.srv import SetMode, SetModeResponse

from uav4pe_environments import frames, ros_frames
from uav4pe_environments.battery import BatteryParams
from uav4pe_environments.dynamics import DynamicsParams
from uav4pe_environments.schedule import reached
from uav4pe_environments.vehicle import EmulatedVehicle

MAP_FRAME = ros_frames.MAP_FRAME


def _finite(*values):
    return all(math.isfinite(v) for v in values)


def battery_message(stamp, frame_id, fraction, armed):
    """The sensor_msgs/BatteryState of the emulated 3S LiPo (9.9 V empty .. 12.6 V full, linear)."""
    battery = BatteryState(percentage=fraction, voltage=9.9 + 2.7 * fraction, current=float("nan"),
                           charge=float("nan"), capacity=float("nan"), design_capacity=float("nan"), present=True,
                           power_supply_status=BatteryState.POWER_SUPPLY_STATUS_DISCHARGING if armed
                           else BatteryState.POWER_SUPPLY_STATUS_NOT_CHARGING,
                           power_supply_health=BatteryState.POWER_SUPPLY_HEALTH_UNKNOWN,
                           power_supply_technology=BatteryState.POWER_SUPPLY_TECHNOLOGY_LIPO, location="uavasr")
    battery.header.stamp, battery.header.frame_id = stamp, frame_id
    return battery


def command_problem(msg):
    """Why a VehicleCommand cannot be applied, or None."""
    if msg.setpoint_type not in (VehicleCommand.SETPOINT_NONE, VehicleCommand.SETPOINT_POSITION,
                                 VehicleCommand.SETPOINT_VELOCITY):
        return "unknown setpoint_type %d" % msg.setpoint_type
    if msg.arm_request not in (VehicleCommand.ARM_NO_CHANGE, VehicleCommand.DISARM, VehicleCommand.ARM):
        return "unknown arm_request %d" % msg.arm_request
    p, v = msg.position, msg.velocity
    if not _finite(p.x, p.y, p.z, v.x, v.y, v.z, msg.yaw_rad):
        return "non-finite setpoint field"
    return None


class EmulatorNode:
    """Owns an EmulatedVehicle. Callbacks only apply requests under a lock; the main loop steps and publishes."""

    def __init__(self, vehicle, speed, publish_clock, status_rate_hz, lockstep, lockstep_timeout_s,
                 startup_timeout_s, body_frame=ros_frames.BODY_FRAME):
        self.vehicle = vehicle
        self.body_frame = body_frame
        self.tf = tf2_ros.TransformBroadcaster()
        self.speed = speed
        self.lock = threading.Lock()
        rate = vehicle.dynamics.params.rate_hz
        self.ticks_per_status = int(round(rate / status_rate_hz))
        self.ticks_per_battery = int(round(rate))
        self.lockstep = lockstep
        self.lockstep_timeout_s = lockstep_timeout_s
        self.startup_timeout_s = startup_timeout_s
        self.acks = queue.Queue()
        self.rejected = 0
        self.pub_pose = rospy.Publisher("~pose", PoseStamped, queue_size=5)
        self.pub_odom = rospy.Publisher("~odom", Odometry, queue_size=5)
        self.pub_battery = rospy.Publisher("~battery", BatteryState, queue_size=2)
        self.pub_status = rospy.Publisher("~status", VehicleStatus, queue_size=20)
        self.pub_clock = rospy.Publisher("/clock", Clock, queue_size=10) if publish_clock else None
        rospy.Subscriber("~command", VehicleCommand, self.on_command, queue_size=50)
        rospy.Subscriber("~setpoint/position", PoseStamped, self.on_position, queue_size=5)
        rospy.Subscriber("~setpoint/velocity", TwistStamped, self.on_velocity, queue_size=5)
        rospy.Service("~arming", SetBool, self.on_arming)
        rospy.Service("~set_mode", SetMode, self.on_set_mode)

    # --- callbacks --------------------------------------------------------------------------------------------
    def _reject(self, what):
        self.rejected += 1
        rospy.logwarn_throttle(5.0, "emulator: rejected %s" % what)

    def on_command(self, msg):
        problem = command_problem(msg)
        if problem is not None:
            self._reject("a VehicleCommand: %s" % problem)
        else:
            self.apply_command(msg)
        self.acks.put(msg.header.stamp.to_sec())

    def apply_command(self, msg):
        with self.lock:
            v = self.vehicle
            if msg.arm_request != VehicleCommand.ARM_NO_CHANGE:
                v.request_arm(msg.arm_request == VehicleCommand.ARM)
            if msg.mode_request:
                v.request_mode(msg.mode_request)
            if msg.setpoint_type == VehicleCommand.SETPOINT_POSITION:
                v.send_position_target(msg.position.x, msg.position.y, msg.position.z, msg.yaw_rad)
            elif msg.setpoint_type == VehicleCommand.SETPOINT_VELOCITY:
                v.send_velocity_target(msg.velocity.x, msg.velocity.y, msg.velocity.z, msg.yaw_rad)

    def on_position(self, msg):
        p, q = msg.pose.position, msg.pose.orientation
        if not _finite(p.x, p.y, p.z, q.z, q.w):
            self._reject("a position setpoint with a non-finite field")
            return
        yaw = frames.quaternion_to_yaw(q.w, q.x, q.y, q.z)
        with self.lock:
            self.vehicle.send_position_target(p.x, p.y, p.z, yaw)

    def on_velocity(self, msg):
        v = msg.twist.linear
        if not _finite(v.x, v.y, v.z):
            self._reject("a velocity setpoint with a non-finite field")
            return
        with self.lock:
            self.vehicle.send_velocity_target(v.x, v.y, v.z, self.vehicle.dynamics.yaw_rad)

    def on_arming(self, req):
        with self.lock:
            self.vehicle.request_arm(bool(req.data))
            armed = self.vehicle.dynamics.armed
        return SetBoolResponse(success=(armed == bool(req.data)), message="armed" if armed else "disarmed")

    def on_set_mode(self, req):
        with self.lock:
            before = self.vehicle.refused_requests
            self.vehicle.request_mode(req.mode)
            refused = self.vehicle.refused_requests != before
            mode = self.vehicle.dynamics.mode
        return SetModeResponse(success=not refused, mode=mode,
                               message=("unknown mode '%s'" % req.mode) if refused else "")

    # --- publishing -------------------------------------------------------------------------------------------
    def snapshot(self):
        with self.lock:
            d = self.vehicle.dynamics
            return dict(x=d.x, y=d.y, z=d.z, vx=d.vx, vy=d.vy, vz=d.vz, yaw=d.yaw_rad, armed=d.armed, mode=d.mode,
                        landed=d.z <= 0.0, battery=self.vehicle.battery.fraction, armed_time_s=d.armed_time_s,
                        time_s=d.time_s)

    def publish(self, s, tick):
        stamp = rospy.Time.from_sec(s["time_s"])
        boundary = tick % self.ticks_per_status == 0
        if self.pub_clock is not None and (boundary or not self.lockstep):
            self.pub_clock.publish(Clock(clock=stamp))
        if boundary:
            self.publish_status(s, stamp)
            self.tf.sendTransform(ros_frames.transform_stamped(stamp, MAP_FRAME, self.body_frame,
                                                               (s["x"], s["y"], s["z"]),
                                                               frames.yaw_to_quaternion(s["yaw"])))
        if tick % self.ticks_per_battery == 0:
            self.pub_battery.publish(battery_message(stamp, self.body_frame, s["battery"], s["armed"]))
        if self.pub_pose.get_num_connections() == 0 and self.pub_odom.get_num_connections() == 0 \
                and tick % self.ticks_per_battery != 0:
            return boundary
        pose = ros_frames.pose_stamped(stamp, (s["x"], s["y"], s["z"]), frames.yaw_to_quaternion(s["yaw"]))
        self.pub_pose.publish(pose)
        odom = Odometry()
        odom.header = pose.header
        odom.child_frame_id = self.body_frame
        odom.pose.pose = pose.pose
        odom.twist.twist.linear.x, odom.twist.twist.linear.y, odom.twist.twist.linear.z = s["vx"], s["vy"], s["vz"]
        self.pub_odom.publish(odom)
        return boundary

    def publish_status(self, s, stamp):
        status = VehicleStatus(yaw_rad=s["yaw"], armed=s["armed"], mode=s["mode"], landed=s["landed"],
                               battery_fraction=s["battery"], armed_time_s=s["armed_time_s"])
        status.header.stamp, status.header.frame_id = stamp, MAP_FRAME
        status.position.x, status.position.y, status.position.z = s["x"], s["y"], s["z"]
        status.velocity.x, status.velocity.y, status.velocity.z = s["vx"], s["vy"], s["vz"]
        self.pub_status.publish(status)

    def clock_repeater(self, time_s):
        """While a tick waits for its answer, /clock is sent again at the same time (a no-op for the nodes that
        have it): a node that subscribed after it was sent (rosbag record, which starts only once the clock is
        valid, while the navigation holds the mission for it) gets the time it waits for."""
        if self.pub_clock is None:
            return None
        clock = Clock(clock=rospy.Time.from_sec(time_s))
        return lambda: self.pub_clock.publish(clock)

    def wait_for_ack(self, tick_time_s, timeout_s, republish):
        """Wait (wall clock) for the navigation's command of this tick; True if it came."""
        deadline = time.monotonic() + timeout_s
        next_republish = time.monotonic() + 0.25
        while not rospy.is_shutdown():
            now = time.monotonic()
            if now >= deadline:
                return False
            try:
                stamp = self.acks.get(timeout=min(0.05, deadline - now))
            except queue.Empty:
                if republish is not None and time.monotonic() >= next_republish:
                    republish()  # late subscribers get the state (at start-up) or the clock again
                    next_republish = time.monotonic() + 0.25
                continue
            if reached(stamp, tick_time_s):  # (an answer to this tick or a later one)
                return True
        return False

    # --- the loop ---------------------------------------------------------------------------------------------
    def run(self):
        dt = self.vehicle.dynamics.dt_s
        tick = 0
        first = self.snapshot()
        self.publish(first, tick)
        if self.lockstep and not self.wait_for_ack(0.0, self.startup_timeout_s, lambda: self.publish(first, 0)):
            rospy.logwarn("emulator: no navigation command within %.0f s of start-up; running without lock-step"
                          % self.startup_timeout_s)
            self.lockstep = False
        wall0 = time.monotonic()
        missed = 0
        while not rospy.is_shutdown():
            # With nobody listening to the 50 Hz pose, step straight to the next navigation tick in one call.
            listening = self.pub_pose.get_num_connections() or self.pub_odom.get_num_connections()
            n = 1 if (listening or not self.lockstep) else self.ticks_per_status - tick % self.ticks_per_status
            with self.lock:
                self.vehicle.advance(n)
            tick += n
            s = self.snapshot()
            s["time_s"] = round(tick * dt, 6)  # stamps from the tick count: no drift from summing dt
            boundary = self.publish(s, tick)
            if self.lockstep and boundary and not self.wait_for_ack(s["time_s"], self.lockstep_timeout_s,
                                                                    self.clock_repeater(s["time_s"])) \
                    and not rospy.is_shutdown():
                missed += 1
                rospy.logwarn_throttle(10.0, "emulator: navigation did not answer tick %.2f s (%d missed)"
                                       % (s["time_s"], missed))
            if self.speed > 0:
                delay = wall0 + tick * dt / self.speed - time.monotonic()
                if delay > 0:
                    time.sleep(delay)


def _params():
    dyn = DynamicsParams(rate_hz=float(rospy.get_param("~rate_hz", 50.0)),
                         w0_xy=float(rospy.get_param("~w0_xy", 1.0)), w0_z=float(rospy.get_param("~w0_z", 1.0)),
                         max_vel_xy=float(rospy.get_param("~max_vel_xy", 2.5)),
                         max_vel_z=float(rospy.get_param("~max_vel_z", 1.0)),
                         auto_disarm_height_m=float(rospy.get_param("~auto_disarm_height_m", 0.2)))
    bat = BatteryParams(model=str(rospy.get_param("~battery_model", "draining")),
                        initial_fraction=float(rospy.get_param("~battery_initial_fraction", 1.0)),
                        flight_endurance_s=float(rospy.get_param("~flight_endurance_s", 600.0)),
                        charge_time_s=float(rospy.get_param("~charge_time_s", 1200.0)),
                        constant_fraction=float(rospy.get_param("~battery_constant_fraction", 0.58)))
    status_rate_hz = float(rospy.get_param("~status_rate_hz", 5.0))
    ratio = dyn.rate_hz / status_rate_hz if status_rate_hz > 0 else 0.0
    if status_rate_hz <= 0 or abs(ratio - round(ratio)) > 1e-6:
        raise ValueError("~status_rate_hz (%g) must divide ~rate_hz (%g)" % (status_rate_hz, dyn.rate_hz))
    speed = float(rospy.get_param("~speed", 0.0))
    if speed < 0 or not math.isfinite(speed):
        raise ValueError("~speed must be >= 0 (0 = as fast as possible), got %r" % speed)
    return dyn, bat, status_rate_hz, speed


def main(argv=None):
    rospy.init_node("uavasr", argv=argv if argv is not None else sys.argv)
    try:
        dyn, bat, status_rate_hz, speed = _params()
    except ValueError as err:
        rospy.logfatal("emulator: %s" % err)
        sys.stderr.write("emulator: %s\n" % err)
        return 1
    node = EmulatorNode(EmulatedVehicle(dyn, bat), speed, bool(rospy.get_param("~publish_clock", True)),
                        status_rate_hz, bool(rospy.get_param("~lockstep", True)),
                        float(rospy.get_param("~lockstep_timeout_s", 30.0)),
                        float(rospy.get_param("~startup_timeout_s", 120.0)),
                        str(rospy.get_param("~body_frame", ros_frames.BODY_FRAME)))
    rospy.loginfo("emulator: uavasr dynamics at %.0f Hz, battery %s, speed %s, lock-step %s", dyn.rate_hz,
                  bat.model, "max" if speed == 0 else "%gx" % speed, node.lockstep)
    node.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
