"""When the MAVLink bridge dies, or the navigation behind it, the autopilot's offboard-loss failsafe lands the UAV,
as PX4 v1.14 does with its default parameters: the setpoint stream stops, COM_OF_LOSS_T (1 s) later the vehicle
holds (AUTO.LOITER, "Failsafe: offboard signal lost"), COM_FAIL_ACT_T (5 s) later it lands in place (AUTO.LAND)
and disarms on the ground. The bundled emulator runs in this process with its default parameters; the bridge is
the real node, fed VehicleCommands as the navigation sends them."""
import os
import signal
import socket
import sys
import threading
import time

import pytest

from conftest import wait_for
from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator


BRIDGE = "failsafe_test_bridge"   # the bridge node's name here (not the launch files' /mavlink)


def _free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class Navigation:
    """Stands in for the navigation node: at 5 Hz a position setpoint at 1.2 m over the origin; after 1.5 s of
    setpoints also OFFBOARD and arm (PX4 wants the stream running first). `stop()` is the navigation dying."""

    def __init__(self, rospy):
        from uav4pe_msgs.msg import VehicleCommand
        self.msg_type = VehicleCommand
        self.pub = rospy.Publisher("/%s/command" % BRIDGE, VehicleCommand, queue_size=10)
        self.started = time.monotonic()
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        VehicleCommand = self.msg_type
        while not self._stop.wait(0.2):
            msg = VehicleCommand(setpoint_type=VehicleCommand.SETPOINT_POSITION,
                                 arm_request=VehicleCommand.ARM_NO_CHANGE)
            msg.position.z = 1.2
            if time.monotonic() - self.started > 1.5:
                msg.mode_request, msg.arm_request = "OFFBOARD", VehicleCommand.ARM
            self.pub.publish(msg)

    def stop(self):
        self._stop.set()
        self.thread.join()
        self.pub.unregister()


@pytest.fixture
def airborne(spawn, rospy_node):
    """The emulator (PX4's default parameters, speed 1) and the bridge node; the UAV hovering at 1.2 m."""
    px4_port, bridge_port = _free_udp_port(), _free_udp_port()
    emulator = Px4Emulator(EmulatorConfig(url="udp://127.0.0.1:%d@127.0.0.1:%d" % (px4_port, bridge_port))).start()
    bridge = spawn(sys.executable, "-m", "uav4pe_hardware.mavlink_bridge_node", "__name:=" + BRIDGE,
                   "_fcu_url:=udp://127.0.0.1:%d@127.0.0.1:%d" % (bridge_port, px4_port), "_publish_clock:=false",
                   stdout=open(os.devnull, "w"))
    navigation = None
    try:
        navigation = Navigation(rospy_node)
        wait_for(lambda: emulator.state().setpoints_received > 0, 60.0, what="the bridge streaming setpoints")
        wait_for(lambda: emulator.state().armed and emulator.state().mode == "OFFBOARD"
                 and emulator.state().position_enu_m[2] > 1.0, 90.0, what="take-off in OFFBOARD")
        yield emulator, bridge, navigation
    finally:
        if navigation is not None:
            navigation.stop()
        emulator.stop()
        # its private parameters stay on the session's master: do not let them reach another test's bridge
        if rospy_node.has_param("/" + BRIDGE):
            rospy_node.delete_param("/" + BRIDGE)


def _failsafe_sequence(emulator, lost_at, earliest_hold_s):
    """The failsafe after the stream stopped at wall time `lost_at`: hold, then land in place, then disarm."""
    x0, y0, _ = emulator.state().position_enu_m
    hold = wait_for(lambda: emulator.state().mode == "AUTO.LOITER" and time.monotonic(), earliest_hold_s + 30.0,
                    what="the offboard-loss hold")
    assert emulator.state().failsafe == "offboard_loss"
    assert hold - lost_at >= earliest_hold_s       # not before the stream had been silent COM_OF_LOSS_T (1 s)
    assert emulator.state().armed and emulator.state().position_enu_m[2] > 0.8   # holding in the air
    land = wait_for(lambda: emulator.state().mode == "AUTO.LAND" and time.monotonic(), 30.0,
                    what="the failsafe landing")
    assert emulator.state().failsafe == "offboard_loss_land"
    assert land - hold >= 5.0 - 0.3                # COM_FAIL_ACT_T of hold before the action (5 s, speed 1)
    wait_for(lambda: not emulator.state().armed, 60.0, what="touchdown and disarm")
    x, y, z = emulator.state().position_enu_m
    assert abs(z) < 0.05 and abs(x - x0) < 0.3 and abs(y - y0) < 0.3   # in place: PX4 knows no safe cells


def test_bridge_killed_mid_flight_px4_holds_then_lands_in_place(airborne):
    emulator, bridge, navigation = airborne
    os.kill(bridge.pid, signal.SIGKILL)
    lost_at = time.monotonic()
    _failsafe_sequence(emulator, lost_at, earliest_hold_s=1.0 - 0.3)


def test_navigation_dead_the_bridge_stops_streaming_and_px4_lands(airborne):
    emulator, bridge, navigation = airborne
    navigation.stop()
    silent_since = time.monotonic()
    # the bridge holds the last setpoint for ~command_timeout_s (10 s by default), then stops the stream
    _failsafe_sequence(emulator, silent_since, earliest_hold_s=10.0 + 1.0 - 0.5)
    assert bridge.poll() is None   # the bridge itself is still running
