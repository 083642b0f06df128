"""Interoperability with MAVSDK (mavsdk 4.x, the native binding: MAVSDK's C++ core in-process through ctypes; it
is in the development profile and installed by setup.sh). The flight follows the order of MAVSDK's own examples
(takeoff_and_land, offboard_position_ned, goto): connect, wait for health_all_ok, arm, take off, set a position
setpoint then start offboard at once, two setpoints, stop offboard, goto_location, land, wait for the disarm.
Every wait is on a condition with a deadline."""
import asyncio
import contextlib
import math
import socket

import pytest
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
from mavsdk.asyncio.plugins.action import ActionAsync
from mavsdk.asyncio.plugins.mission import MissionAsync, MissionItem, MissionPlan
from mavsdk.asyncio.plugins.offboard import OffboardAsync, PositionNedYaw
from mavsdk.asyncio.plugins.param import ParamAsync, ParamError
from mavsdk.asyncio.plugins.telemetry import TelemetryAsync

from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator
from uav4pe_hardware.px4_emulator.geodesy import MapProjection

HOME = (47.397742, 8.545594, 488.0)     # PX4 SITL's default home (Zurich)


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextlib.contextmanager
def _emulator(**config):
    port = _free_udp_port()
    emulator = Px4Emulator(EmulatorConfig(url="udp://127.0.0.1:0@127.0.0.1:%d" % port, home_lat_deg=HOME[0],
                                          home_lon_deg=HOME[1], home_alt_m=HOME[2], **config)).start()
    try:
        yield emulator, port
    finally:
        emulator.stop()


async def _first(subscribe, predicate=lambda value: True, timeout_s=10.0, what="telemetry"):
    """The first value of a MAVSDK subscription that satisfies `predicate`, within `timeout_s`."""
    async def wait():
        async with contextlib.aclosing(subscribe()) as values:
            async for value in values:
                if predicate(value):
                    return value
    try:
        return await asyncio.wait_for(wait(), timeout_s)
    except asyncio.TimeoutError:
        raise AssertionError("MAVSDK: no %s within %.0f s" % (what, timeout_s)) from None


async def _connect(port):
    mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    await mavsdk.add_any_connection("udpin://127.0.0.1:%d" % port)
    drone = await mavsdk.first_autopilot(timeout_s=10.0)
    assert drone is not None, "MAVSDK found no autopilot"
    return mavsdk, drone


def _run(coroutine, timeout_s=120.0):
    asyncio.run(asyncio.wait_for(coroutine, timeout_s))


def _near(position, lat, lon, tolerance_m):
    north, east = MapProjection(lat, lon).project(position.latitude_deg, position.longitude_deg)
    return math.hypot(north, east) < tolerance_m


def test_mavsdk_flies_takeoff_offboard_goto_and_land_like_its_examples():
    report = {}

    async def fly(port):
        mavsdk, drone = await _connect(port)
        try:
            telemetry, action, offboard = TelemetryAsync(drone), ActionAsync(drone), OffboardAsync(drone)
            await _first(telemetry.subscribe_health_all_ok, bool, what="health_all_ok")
            home = await _first(telemetry.subscribe_home, what="home position")
            report["home"] = (home.latitude_deg, home.longitude_deg, home.absolute_altitude_m)
            report["mode_before"] = await _first(telemetry.subscribe_flight_mode)
            await action.arm()
            await action.takeoff()
            await _first(telemetry.subscribe_position, lambda p: p.relative_altitude_m > 2.3, 20.0, "take-off")
            await offboard.set_position_ned(PositionNedYaw(0.0, 0.0, -2.5, 0.0))
            await offboard.start()                                     # at once, as the examples do
            report["offboard"] = await _first(telemetry.subscribe_flight_mode, lambda m: m.name == "OFFBOARD")
            for north, east, down, yaw in ((2.0, 0.0, -2.5, 90.0), (2.0, 2.0, -3.0, 180.0)):
                await offboard.set_position_ned(PositionNedYaw(north, east, down, yaw))
                pv = await _first(telemetry.subscribe_position_velocity_ned,
                                  lambda v: math.dist((v.position.north_m, v.position.east_m, v.position.down_m),
                                                      (north, east, down)) < 0.1, 30.0, "offboard setpoint")
                report.setdefault("setpoints", []).append((pv.position.north_m, pv.position.east_m))
            report["heading"] = (await _first(telemetry.subscribe_heading)).heading_deg
            await offboard.stop()
            report["after_offboard"] = await _first(telemetry.subscribe_flight_mode, lambda m: m.name == "HOLD")
            lat, lon = MapProjection(home.latitude_deg, home.longitude_deg).reproject(-1.0, 3.0)
            await action.goto_location(lat, lon, home.absolute_altitude_m + 2.0, 0.0)
            report["goto"] = await _first(telemetry.subscribe_position, lambda p: _near(p, lat, lon, 0.3)
                                          and abs(p.relative_altitude_m - 2.0) < 0.3, 30.0, "goto_location")
            await action.land()
            report["disarmed"] = not await _first(telemetry.subscribe_armed, lambda armed: not armed, 30.0,
                                                   "disarm after landing")
        finally:
            mavsdk.destroy()

    with _emulator(speed=3.0) as (emulator, port):
        _run(fly(port))
        final = emulator.state()
    assert report["home"] == pytest.approx(HOME, abs=1e-4)
    assert report["mode_before"].name == "HOLD" and report["after_offboard"].name == "HOLD"
    assert report["setpoints"] == [pytest.approx((2.0, 0.0), abs=0.1), pytest.approx((2.0, 2.0), abs=0.1)]
    assert report["heading"] == pytest.approx(180.0, abs=2.0)
    assert report["disarmed"] and final.position_enu_m == pytest.approx((3.0, -1.0, 0.0), abs=0.3)
    assert final.handler_faults == 0


def test_mavsdk_telemetry_topics_px4_streams_feed():
    got = {}

    async def read(port):
        mavsdk, drone = await _connect(port)
        try:
            telemetry = TelemetryAsync(drone)
            for name in ("attitude_quaternion", "attitude_euler", "altitude", "odometry", "raw_gps", "gps_info",
                         "fixedwing_metrics", "heading", "battery", "landed_state", "position", "home"):
                got[name] = await _first(getattr(telemetry, "subscribe_" + name), timeout_s=5.0, what=name)
            action = ActionAsync(drone)                   # a plain disarm on the ground (NaN in param2..7)
            await action.arm()
            await action.disarm()
            got["disarmed"] = not await _first(telemetry.subscribe_armed, lambda armed: not armed)
            got["still_talking"] = await _first(telemetry.subscribe_landed_state)
        finally:
            mavsdk.destroy()

    with _emulator() as (emulator, port):
        _run(read(port), 60.0)
        faults = emulator.state().handler_faults
    q = got["attitude_quaternion"]
    assert math.isclose(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, abs_tol=1e-4)
    assert got["altitude"].altitude_amsl_m == pytest.approx(HOME[2], abs=0.01)
    assert got["raw_gps"].latitude_deg == pytest.approx(HOME[0], abs=1e-6)
    assert got["gps_info"].num_satellites > 0 and got["gps_info"].fix_type.name == "FIX_3D"
    assert got["odometry"].position_body.z_m == pytest.approx(0.0, abs=0.01)
    assert got["fixedwing_metrics"].groundspeed_m_s == pytest.approx(0.0, abs=0.01)   # VFR_HUD
    assert got["battery"].remaining_percent == pytest.approx(100.0)
    assert got["landed_state"].name == "ON_GROUND"
    assert got["disarmed"] and got["still_talking"].name == "ON_GROUND" and faults == 0


def test_mavsdk_param_get_set_round_trip_int_and_float():
    results = {}

    async def params(port):
        mavsdk, drone = await _connect(port)
        try:
            param = ParamAsync(drone)
            results["int_before"] = await param.get_param_int("COM_RC_IN_MODE")
            await param.set_param_int("COM_RC_IN_MODE", 3)
            results["int_after"] = await param.get_param_int("COM_RC_IN_MODE")
            results["float_before"] = await param.get_param_float("COM_OF_LOSS_T")
            await param.set_param_float("COM_OF_LOSS_T", 0.7)
            results["float_after"] = await param.get_param_float("COM_OF_LOSS_T")
            with pytest.raises(ParamError):
                await param.set_param_int("BAT1_N_CELLS", 0)          # outside 1..16: PX4-style refusal
            results["cells"] = await param.get_param_int("BAT1_N_CELLS")
        finally:
            mavsdk.destroy()

    with _emulator() as (emulator, port):
        _run(params(port), 90.0)
        stored = dict(emulator.params)
    assert (results["int_before"], results["int_after"], stored["COM_RC_IN_MODE"]) == (4, 3, 3)
    assert results["float_before"] == pytest.approx(1.0)
    assert results["float_after"] == pytest.approx(0.7) and stored["COM_OF_LOSS_T"] == pytest.approx(0.7)
    assert results["cells"] == 3 and stored["BAT1_N_CELLS"] == 3


def test_mavsdk_mission_upload_and_flight():
    report = {"track": []}

    async def mission_flight(port):
        mavsdk, drone = await _connect(port)
        try:
            telemetry, action, mission = TelemetryAsync(drone), ActionAsync(drone), MissionAsync(drone)
            await _first(telemetry.subscribe_health_all_ok, bool, what="health_all_ok")
            home = await _first(telemetry.subscribe_home)
            projection = MapProjection(home.latitude_deg, home.longitude_deg)

            def item(north, east, altitude, vehicle_action=MissionItem.VehicleAction.NONE):
                lat, lon = projection.reproject(north, east)
                return MissionItem(latitude_deg=lat, longitude_deg=lon, relative_altitude_m=altitude, speed_m_s=2.0,
                                   is_fly_through=False, acceptance_radius_m=0.3, vehicle_action=vehicle_action)
            plan = MissionPlan([item(0.0, 0.0, 2.0, MissionItem.VehicleAction.TAKEOFF), item(4.0, 0.0, 2.0),
                                item(4.0, 3.0, 3.0), item(4.0, 3.0, 0.0, MissionItem.VehicleAction.LAND)])
            await mission.upload_mission(plan)
            report["downloaded"] = len((await mission.download_mission()).mission_items)

            async def track():
                async with contextlib.aclosing(telemetry.subscribe_position_velocity_ned()) as values:
                    async for pv in values:
                        report["track"].append((pv.position.north_m, pv.position.east_m, -pv.position.down_m))
            tracker = asyncio.create_task(track())
            await action.arm()
            await mission.start_mission()
            deadline = asyncio.get_running_loop().time() + 60.0
            while not await mission.is_mission_finished():
                assert asyncio.get_running_loop().time() < deadline, "mission not finished within 60 s"
                await _first(mission.subscribe_mission_progress, timeout_s=5.0)
            report["disarmed"] = not await _first(telemetry.subscribe_armed, lambda armed: not armed, 30.0,
                                                   "disarm after the mission's landing")
            tracker.cancel()
        finally:
            mavsdk.destroy()

    with _emulator(speed=3.0) as (emulator, port):
        _run(mission_flight(port), 120.0)
        final = emulator.state()
    assert report["downloaded"] == 4 and report["disarmed"]
    for waypoint in ((4.0, 0.0, 2.0), (4.0, 3.0, 3.0)):                    # north, east, up
        assert min(math.dist(p, waypoint) for p in report["track"]) < 0.4, waypoint
    assert final.position_enu_m == pytest.approx((3.0, 4.0, 0.0), abs=0.2)   # landed at the last item
