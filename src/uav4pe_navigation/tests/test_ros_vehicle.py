"""The emulator-backed vehicle of the ROS harness: one command per tick, and the last one sent again on request."""
from uav4pe_msgs.msg import VehicleCommand

from uav4pe_navigation.ros_vehicle import RosEmulatorVehicle


class FakePublisher:
    def __init__(self):
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)


def test_one_command_per_tick_carries_the_requests_and_the_last_setpoint():
    pub = FakePublisher()
    vehicle = RosEmulatorVehicle(pub)
    vehicle.request_mode("OFFBOARD")
    vehicle.request_arm(True)
    vehicle.send_velocity_target(0.1, 0.0, 0.0)
    vehicle.send_position_target(1.0, 2.0, 1.2, 0.5)
    vehicle.flush(stamp=7)
    (msg,) = pub.sent
    assert (msg.header.stamp, msg.mode_request, msg.arm_request) == (7, "OFFBOARD", VehicleCommand.ARM)
    assert msg.setpoint_type == VehicleCommand.SETPOINT_POSITION
    assert (msg.position.x, msg.position.y, msg.position.z, msg.yaw_rad) == (1.0, 2.0, 1.2, 0.5)
    vehicle.flush(stamp=8)
    assert pub.sent[1].setpoint_type == VehicleCommand.SETPOINT_NONE
    assert pub.sent[1].arm_request == VehicleCommand.ARM_NO_CHANGE and pub.sent[1].mode_request == ""


def test_resend_repeats_the_last_command_only():
    pub = FakePublisher()
    vehicle = RosEmulatorVehicle(pub)
    vehicle.resend_last()
    assert pub.sent == []
    vehicle.request_arm(True)
    vehicle.flush(stamp=3)
    vehicle.resend_last()
    assert len(pub.sent) == 2 and pub.sent[1] is pub.sent[0]
