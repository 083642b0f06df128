"""A PX4 emulator and a MAVLink link wired to each other over UDP loopback on free ports: for tests, benchmarks
and trying a script against the emulator without a network."""
import contextlib
import time

from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator
from uav4pe_hardware.mavlink_link import LinkConfig, MavlinkLink


def wait_until(predicate, timeout_s, what, period_s=0.01):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(period_s)
    raise AssertionError("timed out after %.1f s waiting for %s" % (timeout_s, what))


@contextlib.contextmanager
def linked_pair(emulator_kwargs=None, link_kwargs=None, link_callbacks=None, connect=True):
    """A started emulator and a link connected to it, both on ephemeral loopback ports (udpin on the link side,
    like MAVSDK on 14540; the emulator binds its own port and sends to the link's)."""
    link = MavlinkLink(LinkConfig(url="udpin://127.0.0.1:0", **(link_kwargs or {})), **(link_callbacks or {}))
    link_port = link.local_address[1]
    config = EmulatorConfig(url="udp://127.0.0.1:0@127.0.0.1:%d" % link_port, **(emulator_kwargs or {}))
    emulator = Px4Emulator(config).start()
    try:
        if connect:
            link.connect(timeout_s=5.0)
        else:
            link.open()
        yield link, emulator
    finally:
        link.close()
        emulator.stop()


def take_off(link, emulator, height_m=1.2, timeout_s=15.0):
    """Stream a hover setpoint, switch to OFFBOARD, arm and wait for the height."""
    link.set_position_setpoint_enu((0.0, 0.0, height_m), 0.0)
    link.request_offboard()
    link.arm()
    wait_until(lambda: emulator.state().position_enu_m[2] > height_m - 0.1, timeout_s, "take-off to %.1f m" % height_m)
