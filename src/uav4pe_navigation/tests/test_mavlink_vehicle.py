"""The navigation's action executor flying the PX4 emulator through `MavlinkVehicle` (emulation mode without ROS),
and the real-mode safety layer: latched low-battery landing, geofence, emergency stop."""
import math

import pytest

from uav4pe_hardware.loopback import linked_pair, take_off, wait_until
from uav4pe_environments.maps import SAFE, load_map
from uav4pe_environments.vocabulary import Action, FlightState
from uav4pe_navigation.executor import ActionExecutor
from uav4pe_hardware.mavlink_vehicle import Geofence, MavlinkVehicle

SPEED = 4.0


def _fly(executor, vehicle, emulator, until, timeout_sim_s, tick_s=0.2):
    """Tick the executor at 5 Hz of emulator time until `until()` holds."""
    next_tick = emulator.sim_time_s
    deadline = emulator.sim_time_s + timeout_sim_s
    while emulator.sim_time_s < deadline:
        now = emulator.sim_time_s
        if now >= next_tick:
            executor.update(now, vehicle.state(now))
            next_tick = now + tick_s
            if until():
                return
        wait_until(lambda: emulator.sim_time_s >= next_tick, 2.0, "emulator time", period_s=0.002)
    raise AssertionError("not reached within %.0f s of emulator time" % timeout_sim_s)


def _mission_rig(emulator_kwargs, geofence=None):
    events = []
    pair = linked_pair(emulator_kwargs=dict(speed=SPEED, **emulator_kwargs))
    link, emulator = pair.__enter__()
    vehicle = MavlinkVehicle(link, geofence=geofence)
    vehicle.connect(timeout_s=5.0)
    grid_map = load_map("map-16A")
    executor = ActionExecutor(grid_map, vehicle, emit=events.append)
    return pair, link, emulator, vehicle, executor, events, grid_map


def test_executor_explores_and_lands_through_mavlink():
    pair, link, emulator, vehicle, executor, events, grid_map = _mission_rig({})
    try:
        link.wait_for(lambda t: t.position_enu_m is not None, 2.0)
        executor.command(Action.EXPLORE, emulator.sim_time_s)
        _fly(executor, vehicle, emulator, lambda: executor.exploration.explored_count >= 3, 120.0)
        assert link.telemetry().mode == "OFFBOARD" and link.telemetry().armed
        executor.command(Action.LAND, emulator.sim_time_s)
        _fly(executor, vehicle, emulator,
             lambda: executor.flight_state == FlightState.LANDED and not emulator.state().armed, 120.0)
        x, y, z = emulator.state().position_enu_m
        assert z == pytest.approx(0.0)
        row, col = executor._cell_of(x, y)
        assert grid_map.cells[row, col] == SAFE
        assert executor.takeoffs == 1 and vehicle.refusals == []
    finally:
        vehicle.close()
        pair.__exit__(None, None, None)


def test_low_battery_lands_and_stays_landed_until_charged():
    params = {"SIM_BAT_DRAIN": 60.0}
    pair, link, emulator, vehicle, executor, events, _ = _mission_rig(
        {"battery_model": "persistent", "initial_battery": 0.34, "params": params})
    try:
        link.wait_for(lambda t: t.position_enu_m is not None, 2.0)
        executor.command(Action.EXPLORE, emulator.sim_time_s)
        _fly(executor, vehicle, emulator, lambda: any(e["event"] == "takeoff_started" for e in events), 60.0)
        _fly(executor, vehicle, emulator,
             lambda: executor.flight_state == FlightState.LANDED and not emulator.state().armed, 120.0)
        assert executor.emergency_landings == 1
        assert emulator.state().battery_remaining <= 0.10
        executor.command(Action.EXPLORE, emulator.sim_time_s)
        start = emulator.sim_time_s
        _fly(executor, vehicle, emulator, lambda: emulator.sim_time_s - start > 8.0, 30.0)
        assert not emulator.state().armed                       # latched: no take-off below resume_fraction
        assert any(e["event"] == "takeoff_refused" for e in events)
        assert executor.takeoffs == 1
    finally:
        vehicle.close()
        pair.__exit__(None, None, None)


def test_geofence_breach_lands_and_blocks_rearming():
    with linked_pair(emulator_kwargs={"speed": SPEED}) as (link, emulator):
        vehicle = MavlinkVehicle(link, geofence=Geofence.square(2.0))
        vehicle.connect()
        take_off(link, emulator)
        vehicle.send_position_target(1.6, 0.0, 1.2)
        wait_until(lambda: vehicle.state(0.0) and vehicle.safety_reason is not None, 10.0, "geofence breach")
        assert "geofence breach" in vehicle.safety_reason
        wait_until(lambda: emulator.state().mode == "AUTO.LAND", 3.0, "landing")
        wait_until(lambda: not emulator.state().armed, 20.0, "touchdown")
        assert emulator.state().position_enu_m[0] < 1.7
        vehicle.request_arm(True)
        assert "safety layer" in vehicle.refusals[-1]
        vehicle.close()


def test_emergency_stop_lands_first_then_disarms():
    with linked_pair(emulator_kwargs={"speed": 1.0}) as (link, emulator):
        vehicle = MavlinkVehicle(link)
        vehicle.connect()
        take_off(link, emulator, height_m=1.5)
        assert vehicle.emergency_stop() == "land"
        wait_until(lambda: emulator.state().mode == "AUTO.LAND", 3.0, "landing")
        assert emulator.state().armed and emulator.state().in_air
        assert vehicle.emergency_stop() == "disarm"
        wait_until(lambda: not emulator.state().armed, 3.0, "forced disarm")
        assert emulator.state().position_enu_m[2] > 0.3       # motors stopped in the air (forced)
        vehicle.close()


def test_vehicle_state_and_refusal_are_reported_not_raised():
    with linked_pair(emulator_kwargs={"battery_model": "persistent", "initial_battery": 0.05}) as (link, emulator):
        vehicle = MavlinkVehicle(link)
        vehicle.connect()
        link.wait_for(lambda t: t.position_enu_m is not None, 2.0)
        state = vehicle.state(1.0)
        assert state.connected and not state.armed and state.mode == "AUTO.LOITER"
        assert state.battery_fraction == pytest.approx(0.05)
        vehicle.send_position_target(0.0, 0.0, 1.0)
        vehicle.request_mode("OFFBOARD")
        vehicle.request_arm(True)
        wait_until(lambda: any("low battery" in r for r in vehicle.refusals), 5.0, "arming refusal")
        assert emulator.state().mode == "OFFBOARD" and not emulator.state().armed
        assert link.wait_for(lambda t: t.mode == "OFFBOARD", 2.0) and not math.isnan(state.position_enu_m[0])
        vehicle.close()
