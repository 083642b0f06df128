"""Interoperability: MAVSDK (its C++ mavsdk_server, a standard MAVLink client) connects to the PX4 emulator, sees
its mode, battery and health, arms, flies in offboard and lands. Runs when the gRPC MAVSDK-Python (mavsdk<4,
which ships mavsdk_server in its wheel) is installed; it is not a project dependency."""
import asyncio
import socket

import pytest

mavsdk = pytest.importorskip("mavsdk")
pytest.importorskip("mavsdk.offboard")

from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator  # noqa: E402


async def _fly(port, report):
    from mavsdk import System
    from mavsdk.offboard import PositionNedYaw
    drone = System()
    await drone.connect(system_address="udpin://127.0.0.1:%d" % port)
    async for state in drone.core.connection_state():
        if state.is_connected:
            break
    async for mode in drone.telemetry.flight_mode():
        report["mode"] = str(mode)
        break
    async for battery in drone.telemetry.battery():
        report["battery"] = battery.remaining_percent
        break
    async for health in drone.telemetry.health():
        if health.is_armable:
            report["armable"] = True
            break
    await drone.action.arm()
    await drone.offboard.set_position_ned(PositionNedYaw(0.0, 0.0, 0.0, 0.0))
    await asyncio.sleep(1.5)  # PX4 v1.14+: the setpoint stream must run for more than 1 s
    await drone.offboard.start()
    await drone.offboard.set_position_ned(PositionNedYaw(0.5, 0.25, -1.0, 90.0))
    async for pv in drone.telemetry.position_velocity_ned():
        p = pv.position
        if abs(p.north_m - 0.5) < 0.05 and abs(p.east_m - 0.25) < 0.05 and abs(p.down_m + 1.0) < 0.05:
            report["reached"] = (p.north_m, p.east_m, p.down_m)
            break
    await drone.offboard.stop()
    await drone.action.land()
    async for armed in drone.telemetry.armed():
        if not armed:
            report["disarmed"] = True
            break


def test_mavsdk_connects_arms_flies_offboard_and_lands():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    emulator = Px4Emulator(EmulatorConfig(url="udp://127.0.0.1:0@127.0.0.1:%d" % port, speed=3.0)).start()
    report = {}
    try:
        asyncio.run(asyncio.wait_for(_fly(port, report), 90.0))
    finally:
        emulator.stop()
    assert report["mode"] == "HOLD" and report["battery"] == pytest.approx(100.0)
    assert report["armable"] and report["disarmed"] and "reached" in report
