"""uav4pe-preflight as a command with a ROS motion-capture topic: cleared with poses at 50 Hz (which it forwards
to the autopilot), refused with poses at 10 Hz."""
import math
import socket
import threading

import pytest

from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator


def _free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.mark.parametrize("rate_hz,exit_code,verdict", [(50.0, 0, "CLEARED FOR FLIGHT"), (10.0, 1, "NOT CLEARED: mocap")])
def test_preflight_command_with_a_mocap_topic(spawn, rospy_node, rate_hz, exit_code, verdict):
    from geometry_msgs.msg import PoseStamped
    port = _free_udp_port()
    emulator = Px4Emulator(EmulatorConfig(url="udp://127.0.0.1:0@127.0.0.1:%d" % port)).start()
    topic = "/preflight_mocap_%d" % int(rate_hz)
    publisher = rospy_node.Publisher(topic, PoseStamped, queue_size=10)
    stop = threading.Event()

    def publish():
        while not stop.wait(1.0 / rate_hz):
            s = emulator.state()
            msg = PoseStamped()
            msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = s.position_enu_m
            msg.pose.orientation.z, msg.pose.orientation.w = math.sin(s.yaw_enu_rad / 2), math.cos(s.yaw_enu_rad / 2)
            publisher.publish(msg)
    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    try:
        proc = spawn("uav4pe-preflight", "--fcu-url", "udpin://127.0.0.1:%d" % port, "--mocap-topic", topic,
                     "--sample-s", "2.5")
        out, _ = proc.communicate(timeout=60)
        text = out.decode()
        assert proc.returncode == exit_code, text
        assert verdict in text
        if exit_code == 0:
            assert emulator.state().vision_poses_received > 50
    finally:
        stop.set()
        thread.join()
        emulator.stop()
