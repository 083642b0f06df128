"""The uavasr-style dynamics and the battery models."""
import math

import pytest

from uav4pe_environments.battery import BatteryParams, make_battery
from uav4pe_environments.dynamics import DynamicsParams, UavasrDynamics


def test_critically_damped_step_response_matches_closed_form():
    dyn = UavasrDynamics(position_enu_m=(0.0, 0.0, 1.0), start_armed=True)
    dyn.set_position_setpoint(0.5, 0.0, 1.0)
    dyn.advance(100)  # 2 s at 50 Hz
    t = 2.0
    expected = 0.5 * (1 - (1 + t) * math.exp(-t))  # w0 = 1, critically damped, from rest
    assert dyn.x == pytest.approx(expected, abs=0.01)
    assert dyn.y == 0.0 and dyn.z == pytest.approx(1.0)
    assert dyn.time_s == pytest.approx(2.0)


def test_step_and_advance_are_the_same_arithmetic():
    a = UavasrDynamics(position_enu_m=(0, 0, 0.5), start_armed=True)
    b = UavasrDynamics(position_enu_m=(0, 0, 0.5), start_armed=True)
    for dyn in (a, b):
        dyn.set_position_setpoint(3.0, -2.0, 1.5)
    for _ in range(37):
        a.step()
    b.advance(37)
    assert a.position_enu_m == b.position_enu_m and a.velocity_enu_m_s == b.velocity_enu_m_s


def test_speed_limits_per_axis():
    dyn = UavasrDynamics(position_enu_m=(0, 0, 5.0), start_armed=True)
    dyn.set_position_setpoint(100.0, -100.0, 50.0)
    dyn.advance(500)
    assert abs(dyn.vx) == pytest.approx(2.5) and abs(dyn.vy) == pytest.approx(2.5)
    assert dyn.vz == pytest.approx(1.0)


def test_velocity_setpoint_tracks_velocity():
    dyn = UavasrDynamics(position_enu_m=(0, 0, 1.0), start_armed=True)
    dyn.set_velocity_setpoint(0.5, 0.0, 0.0)
    dyn.advance(500)
    assert dyn.vx == pytest.approx(0.5, abs=1e-3)
    assert dyn.x > 3.0


def test_ground_clamp_and_auto_disarm_after_flying_above_threshold():
    dyn = UavasrDynamics(start_armed=True)
    dyn.set_position_setpoint(0, 0, -1.0)  # pushing into the ground before flying: no disarm
    dyn.advance(100)
    assert dyn.z == 0.0 and dyn.vz == 0.0 and dyn.armed
    dyn.set_velocity_setpoint(0, 0, 1.0)
    dyn.advance(50)
    assert dyn.z > 0.2
    dyn.set_velocity_setpoint(0, 0, -1.0)
    dyn.advance(200)
    assert dyn.z == 0.0 and not dyn.armed and dyn.auto_disarms == 1


def test_disarmed_ignores_setpoints_and_modes_are_checked():
    dyn = UavasrDynamics()
    dyn.set_position_setpoint(1.0, 1.0, 1.0)
    dyn.advance(100)
    assert dyn.position_enu_m == (0.0, 0.0, 0.0)
    assert dyn.set_mode("AUTO.LAND") and dyn.mode == "AUTO.LAND"
    assert dyn.set_mode("auto_loiter") and dyn.mode == "AUTO.LOITER"     # one spelling, whatever the caller's
    assert not dyn.set_mode("FLY_FAST") and dyn.mode == "AUTO.LOITER"


def test_bad_parameters_are_rejected():
    with pytest.raises(ValueError, match="w0_xy"):
        DynamicsParams(w0_xy=0.0)


def test_draining_battery_empties_in_600_s_of_flight_and_charges_on_ground():
    battery = make_battery(BatteryParams())
    for _ in range(300):
        battery.update(1.0, 0.0)
    assert battery.fraction == pytest.approx(0.5)
    battery.update(400.0, 0.0)
    assert battery.fraction == 0.0
    battery.update(0.0, 600.0)
    assert battery.fraction == pytest.approx(0.5)
    battery.update(0.0, 1e6)
    assert battery.fraction == 1.0


def test_constant_battery_never_changes():
    battery = make_battery(BatteryParams(model="constant", constant_fraction=0.58))
    battery.update(1e4, 0.0)
    assert battery.fraction == 0.58


def test_battery_params_validated():
    with pytest.raises(ValueError, match="unknown battery model"):
        BatteryParams(model="nuclear")
    with pytest.raises(ValueError, match="flight_endurance_s"):
        BatteryParams(flight_endurance_s=0)
