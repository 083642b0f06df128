"""The emulator-backed Vehicle for the ROS harness: requests and setpoints of a navigation tick are gathered and
sent as one uav4pe_msgs/VehicleCommand; the state comes from the emulator's uav4pe_msgs/VehicleStatus.

Nothing here blocks: `flush` publishes, `set_status` stores.
"""
from uav4pe_msgs.msg import VehicleCommand

from uav4pe_environments.vehicle import Vehicle, VehicleState


class RosEmulatorVehicle(Vehicle):
    def __init__(self, command_publisher):
        self._pub = command_publisher
        self._status = None
        self._pending = self._fresh()
        self._last_sent = None

    @staticmethod
    def _fresh():
        return VehicleCommand(setpoint_type=VehicleCommand.SETPOINT_NONE, arm_request=VehicleCommand.ARM_NO_CHANGE)

    def set_status(self, status_msg):
        """The vehicle status the next navigation tick works from."""
        self._status = status_msg

    @property
    def has_status(self):
        return self._status is not None

    def state(self, now_s):
        s = self._status
        if s is None:
            return VehicleState(now_s, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), False, "", 1.0, connected=False)
        return VehicleState(now_s, (s.position.x, s.position.y, s.position.z),
                            (s.velocity.x, s.velocity.y, s.velocity.z), s.armed, s.mode, s.battery_fraction,
                            connected=not s.link_lost)

    @property
    def armed_time_s(self):
        return self._status.armed_time_s if self._status is not None else 0.0

    def request_arm(self, arm):
        self._pending.arm_request = VehicleCommand.ARM if arm else VehicleCommand.DISARM

    def request_mode(self, mode):
        self._pending.mode_request = str(mode)

    def send_position_target(self, x_enu_m, y_enu_m, z_enu_m, yaw_rad=0.0):
        p = self._pending
        p.setpoint_type = VehicleCommand.SETPOINT_POSITION
        p.position.x, p.position.y, p.position.z, p.yaw_rad = x_enu_m, y_enu_m, z_enu_m, yaw_rad

    def send_velocity_target(self, vx_enu_m_s, vy_enu_m_s, vz_enu_m_s, yaw_rad=0.0):
        p = self._pending
        p.setpoint_type = VehicleCommand.SETPOINT_VELOCITY
        p.velocity.x, p.velocity.y, p.velocity.z, p.yaw_rad = vx_enu_m_s, vy_enu_m_s, vz_enu_m_s, yaw_rad

    def flush(self, stamp):
        """Send this tick's command (also the lock-step acknowledgement of the tick) and start a new one."""
        msg, self._pending = self._pending, self._fresh()
        msg.header.stamp = stamp
        self._last_sent = msg
        self._pub.publish(msg)

    def resend_last(self):
        """Send the last tick's command again (the emulator repeats a state until it hears from us: a command
        published before its subscription was connected is lost). Applying it twice changes nothing."""
        if self._last_sent is not None:
            self._pub.publish(self._last_sent)
