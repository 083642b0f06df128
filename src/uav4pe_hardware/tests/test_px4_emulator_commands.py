"""The emulator's commander against PX4 v1.14's answers: invalid values, the added commands, targets, attitude and
global setpoints (core driven without sockets on a fake clock)."""
import math

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from px4_rig import NAN, Companion, Rig
from uav4pe_hardware.px4_emulator.geodesy import MapProjection

C = mavlink2
INF = math.inf
ARM = C.MAV_CMD_COMPONENT_ARM_DISARM


def _packs(rig):
    """Every queued message packs (no NaN reached an integer field) and a HEARTBEAT is among them."""
    mav = C.MAVLink(None)
    kinds = set()
    for message in rig.messages(clear=True):
        message.pack(mav)
        kinds.add(message.get_type())
    return kinds


@pytest.mark.parametrize("command, params, result", [
    (ARM, (NAN,), C.MAV_RESULT_DENIED),
    (ARM, (INF,), C.MAV_RESULT_DENIED),
    (ARM, (2.0,), C.MAV_RESULT_DENIED),
    (ARM, (0.0, NAN, NAN, NAN, NAN, NAN, NAN), C.MAV_RESULT_ACCEPTED),     # MAVSDK's disarm on the ground
    (C.MAV_CMD_DO_SET_MODE, (NAN, 6.0), C.MAV_RESULT_DENIED),
    (C.MAV_CMD_DO_SET_MODE, (1.0, INF), C.MAV_RESULT_DENIED),
    (C.MAV_CMD_SET_MESSAGE_INTERVAL, (NAN, 1e5), C.MAV_RESULT_FAILED),
    (C.MAV_CMD_SET_MESSAGE_INTERVAL, (C.MAVLINK_MSG_ID_ATTITUDE, INF), C.MAV_RESULT_FAILED),
    (C.MAV_CMD_REQUEST_MESSAGE, (-INF,), C.MAV_RESULT_FAILED),
    (C.MAV_CMD_REQUEST_MESSAGE, (9999.0,), C.MAV_RESULT_DENIED),
    (C.MAV_CMD_DO_REPOSITION, (NAN, NAN, 0, NAN, NAN, NAN, NAN), C.MAV_RESULT_UNSUPPORTED),
    (C.MAV_CMD_DO_SET_HOME, (0.0, 0, 0, 0, NAN, 153.0, 10.0), C.MAV_RESULT_DENIED),
    (C.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, (NAN,), C.MAV_RESULT_DENIED),
    (C.MAV_CMD_DO_MOTOR_TEST, (1, NAN, 10, 1, 1), C.MAV_RESULT_UNSUPPORTED),
    (C.MAV_CMD_NAV_TAKEOFF, (NAN, NAN, NAN, NAN, NAN, NAN, INF), C.MAV_RESULT_ACCEPTED),  # default altitude
])
def test_non_finite_and_invalid_parameters_get_an_answer_and_the_vehicle_keeps_talking(command, params, result):
    rig = Rig()
    assert rig.command(command, *params) == (command, result)
    rig.run(1.1, stream=False)
    assert {"HEARTBEAT", "GLOBAL_POSITION_INT", "ATTITUDE"} <= _packs(rig)
    if command == C.MAV_CMD_NAV_TAKEOFF:
        assert rig.emulator.navigator.takeoff_alt_m == pytest.approx(rig.emulator.params["MIS_TAKEOFF_ALT"])


def test_arm_disarm_with_a_non_binary_param_explains_why():
    rig = Rig()
    rig.command(ARM, NAN)
    assert "Unsupported ARM_DISARM param: nan" in rig.texts() and not rig.emulator.armed


def test_setpoints_with_nan_yaw_and_extreme_values_keep_the_vehicle_finite():
    rig = Rig()
    rig.hover(1.0)
    yaw_before = rig.emulator.dynamics.yaw_enu_rad
    rig.run(1.0, yaw=NAN, z_up=1.0)
    assert rig.emulator.dynamics.yaw_enu_rad == pytest.approx(yaw_before)          # NaN yaw: keep the heading
    rig.run(1.0, x_north=3.4e38, y_east=-INF, z_up=1.0, yaw=1e38)
    rig.run(1.0, mask=0b110111000111, z_up=NAN)                                     # velocity, all NaN
    state = rig.emulator.state()
    assert all(math.isfinite(v) for v in state.position_enu_m + state.velocity_enu_mps)
    assert "HEARTBEAT" in _packs(rig)


def test_forced_disarm_in_the_air_and_arming_checks_that_force_does_not_skip():
    rig = Rig(battery_model="persistent", initial_battery=0.5)
    rig.hover(1.5)
    assert rig.command(ARM, 0) == (ARM, C.MAV_RESULT_TEMPORARILY_REJECTED)
    assert "Disarming denied: not landed" in rig.texts() and rig.emulator.armed
    assert rig.command(ARM, 0, 21196) == (ARM, C.MAV_RESULT_ACCEPTED) and not rig.emulator.armed
    low = Rig(battery_model="persistent", initial_battery=0.1)
    assert low.command(ARM, 1, 21196) == (ARM, C.MAV_RESULT_TEMPORARILY_REJECTED)   # PX4 checks external arms
    assert any("low battery" in t for t in low.texts())


def test_goto_location_is_do_reposition_in_hold_at_the_cruise_speed():
    rig = Rig()
    e = rig.emulator
    rig.hover(2.0)
    projection = MapProjection(e.config.home_lat_deg, e.config.home_lon_deg)
    lat, lon = projection.reproject(6.0, -4.0)                   # 6 m north, 4 m west of the origin
    assert rig.command(C.MAV_CMD_DO_CHANGE_SPEED, 1, 1.0, -1, 0) == (C.MAV_CMD_DO_CHANGE_SPEED,
                                                                      C.MAV_RESULT_ACCEPTED)
    rig.send(rig.companion.command_int(C.MAV_CMD_DO_REPOSITION, C.MAV_FRAME_GLOBAL_INT, p2=1.0, p4=NAN,
                                       x=int(round(lat * 1e7)), y=int(round(lon * 1e7)), z=e.config.home_alt_m + 3))
    assert rig.acks()[-1] == (C.MAV_CMD_DO_REPOSITION, C.MAV_RESULT_ACCEPTED) and e.mode == "AUTO.LOITER"
    speeds = []
    for _ in range(60):
        rig.run(0.1, stream=False)
        speeds.append(math.hypot(*e.dynamics.velocity_enu_mps[:2]))
    assert max(speeds) == pytest.approx(1.0, abs=0.1)            # DO_CHANGE_SPEED's 1 m/s, not the 2.5 m/s limit
    rig.run_until(lambda: math.dist(e.state().position_enu_m, (-4.0, 6.0, 3.0)) < 0.1, 30.0, what="goto")
    rig.send(rig.companion.command(C.MAV_CMD_DO_REPOSITION, -1, 0, 0, NAN, NAN, NAN, NAN))
    assert rig.acks()[-1] == (C.MAV_CMD_DO_REPOSITION, C.MAV_RESULT_UNSUPPORTED)   # no "change mode" flag


def test_reposition_while_disarmed_only_switches_to_hold():
    rig = Rig()
    rig.send(rig.companion.command(C.MAV_CMD_DO_REPOSITION, -1, 1, 0, NAN, -27.4776, 153.0285, 5.0))
    assert rig.acks()[-1][1] == C.MAV_RESULT_ACCEPTED
    rig.run(2.0, stream=False)
    assert rig.emulator.state().position_enu_m == (0.0, 0.0, 0.0)


def test_do_set_home_moves_home_position_and_keeps_it_consistent():
    rig = Rig()
    e = rig.emulator
    projection = MapProjection(e.config.home_lat_deg, e.config.home_lon_deg)
    lat, lon = projection.reproject(10.0, 20.0)
    rig.send(rig.companion.command_int(C.MAV_CMD_DO_SET_HOME, C.MAV_FRAME_GLOBAL_INT, p1=0, x=round(lat * 1e7),
                                       y=round(lon * 1e7), z=12.5))                  # as MAVSDK's set_home
    assert rig.acks()[-1] == (C.MAV_CMD_DO_SET_HOME, C.MAV_RESULT_ACCEPTED)
    rig.send(rig.companion.command(C.MAV_CMD_GET_HOME_POSITION))
    home = rig.messages("HOME_POSITION")[-1]
    assert (home.latitude, home.longitude, home.altitude) == (round(lat * 1e7), round(lon * 1e7), 12500)
    assert (home.x, home.y, home.z) == pytest.approx((10.0, 20.0, -12.5), abs=0.02)   # 1e-7 deg ~ 1 cm
    rig.hover(1.0)
    assert rig.command(C.MAV_CMD_DO_SET_HOME, 1)[1] == C.MAV_RESULT_ACCEPTED       # here
    assert e.home_enu == pytest.approx(e.dynamics.position_enu_m)
    off = Rig(params={"COM_HOME_EN": 0})
    assert off.command(C.MAV_CMD_DO_SET_HOME, 1)[1] == C.MAV_RESULT_DENIED


def test_reboot_and_motor_test_get_px4s_answers():
    rig = Rig()
    rig.run(2.0, stream=False)
    assert rig.command(C.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 0)[1] == C.MAV_RESULT_ACCEPTED      # nothing to do
    assert rig.command(C.MAV_CMD_DO_MOTOR_TEST, 1, 0, 10, 1, 1)[1] == C.MAV_RESULT_ACCEPTED
    assert rig.command(C.MAV_CMD_DO_MOTOR_TEST, 1, 1, 1000, 1, 1)[1] == C.MAV_RESULT_UNSUPPORTED  # PWM
    assert rig.command(C.MAV_CMD_DO_MOTOR_TEST, 1, 0, 10, 1, 4)[1] == C.MAV_RESULT_UNSUPPORTED    # 4 motors
    assert rig.command(C.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 2)[1] == C.MAV_RESULT_DENIED          # shutdown
    assert rig.command(C.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 1)[1] == C.MAV_RESULT_ACCEPTED
    rig.run(0.5, stream=False)
    assert rig.messages("ATTITUDE")[-1].time_boot_ms < 600                                       # booted again
    rig.hover(1.0)
    assert rig.command(C.MAV_CMD_DO_MOTOR_TEST, 1, 0, 10, 1, 1)[1] == C.MAV_RESULT_DENIED         # armed
    assert rig.command(C.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 1)[1] == C.MAV_RESULT_DENIED
    assert Rig(params={"COM_MOT_TEST_EN": 0}).command(C.MAV_CMD_DO_MOTOR_TEST, 1, 0, 10, 1, 1)[1] == \
        C.MAV_RESULT_DENIED


def test_commands_for_another_system_or_component_are_refused_not_executed():
    rig = Rig()
    rig.run(0.2)
    rig.command(C.MAV_CMD_DO_SET_MODE, 1, 6)
    for target in ((1, 2), (2, 1), (0, 0), (0, 1)):
        assert rig.command(ARM, 1, target=target) == (ARM, C.MAV_RESULT_FAILED)
        assert not rig.emulator.armed
    assert rig.command(C.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, 1, target=(0, 0))[1] == C.MAV_RESULT_ACCEPTED
    itself = Companion(system=1, component=1)                      # PX4 ignores commands from its own ids
    before = len(rig.acks())
    rig.send(itself.command(ARM, 1))
    assert len(rig.acks()) == before and not rig.emulator.armed
    rig.send(rig.companion.decoded(C.MAVLink_param_set_message(1, 2, b"COM_OF_LOSS_T", 0.3, 9)))
    assert rig.emulator.params["COM_OF_LOSS_T"] == 1.0             # not ours: ignored


def test_attitude_setpoints_engage_offboard_and_tilt_the_vehicle():
    rig = Rig()
    c = rig.companion
    e = rig.emulator

    def attitude(pitch_rad, thrust):   # FRD pitch nose-down (negative) accelerates north at yaw 0 (north)
        q = (math.cos(pitch_rad / 2), 0.0, math.sin(pitch_rad / 2), 0.0)
        return c.decoded(C.MAVLink_set_attitude_target_message(0, 1, 1, 0b111, q, 0, 0, 0, thrust))

    rig.send(attitude(0.0, 0.5))
    assert rig.command(C.MAV_CMD_DO_SET_MODE, 1, 6)[1] == C.MAV_RESULT_ACCEPTED
    assert rig.command(ARM, 1)[1] == C.MAV_RESULT_ACCEPTED
    for _ in range(40):                                            # thrust 0.7 > hover: climb
        rig.send(attitude(0.0, 0.7))
        rig.run(0.05, stream=False)
    assert e.state().position_enu_m[2] > 0.5 and e.mode == "OFFBOARD"
    for _ in range(40):                                            # nose down: north (ENU +y)
        rig.send(attitude(-0.2, 0.55))
        rig.run(0.05, stream=False)
    assert e.state().velocity_enu_mps[1] > 0.5
    bad = c.decoded(C.MAVLink_set_attitude_target_message(0, 1, 1, 0b111, (NAN, 0, 0, 0), 0, 0, 0, 0.5))
    received = e.setpoints_received
    rig.send(bad)
    assert e.setpoints_received == received                        # not a quaternion: ignored


def test_global_setpoints_engage_offboard_and_fly_there():
    rig = Rig()
    e = rig.emulator
    projection = MapProjection(e.config.home_lat_deg, e.config.home_lon_deg)
    lat, lon = projection.reproject(2.0, 1.0)

    def target():
        return rig.companion.decoded(C.MAVLink_set_position_target_global_int_message(
            0, 1, 1, C.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, 0b100111111000, int(round(lat * 1e7)),
            int(round(lon * 1e7)), 1.5, 0, 0, 0, 0, 0, 0, NAN, 0))

    rig.send(target())
    assert rig.command(C.MAV_CMD_DO_SET_MODE, 1, 6)[1] == C.MAV_RESULT_ACCEPTED
    assert rig.command(ARM, 1)[1] == C.MAV_RESULT_ACCEPTED
    for _ in range(200):
        rig.send(target())
        rig.run(0.05, stream=False)
    assert e.state().position_enu_m == pytest.approx((1.0, 2.0, 1.5), abs=0.05)


def test_streams_run_at_px4_sitl_onboard_rates():
    rig = Rig()
    rig.run(10.0, stream=False, dt=0.002)
    counts = {}
    for message in rig.messages():
        counts[message.get_type()] = counts.get(message.get_type(), 0) + 1
    expected = {"HEARTBEAT": 1, "ATTITUDE": 100, "ATTITUDE_QUATERNION": 50, "LOCAL_POSITION_NED": 30,
                "ODOMETRY": 30, "GLOBAL_POSITION_INT": 50, "GPS_RAW_INT": 10, "ALTITUDE": 10, "VFR_HUD": 10,
                "EXTENDED_SYS_STATE": 5, "SYS_STATUS": 5, "BATTERY_STATUS": 0.5, "HOME_POSITION": 0.5,
                "ESTIMATOR_STATUS": 1, "POSITION_TARGET_LOCAL_NED": 10}
    for name, rate in expected.items():
        assert counts.get(name, 0) == pytest.approx(10 * rate, rel=0.05, abs=1), name


def test_global_position_gps_altitude_and_home_agree_with_the_local_position():
    rig = Rig(home_lat_deg=47.397742, home_lon_deg=8.545594, home_alt_m=488.0)
    e = rig.emulator
    rig.hover(2.0, seconds=6.0)
    rig.messages(clear=True)
    rig.run(1.0)
    x, y, z = e.state().position_enu_m
    lat, lon = MapProjection(47.397742, 8.545594).reproject(y, x)
    gpi = rig.messages("GLOBAL_POSITION_INT")[-1]
    gps = rig.messages("GPS_RAW_INT")[-1]
    alt = rig.messages("ALTITUDE")[-1]
    assert (gpi.lat, gpi.lon) == (pytest.approx(lat * 1e7, abs=2), pytest.approx(lon * 1e7, abs=2))
    assert gpi.alt == pytest.approx((488.0 + z) * 1000, abs=5) and gpi.relative_alt == pytest.approx(z * 1000, abs=5)
    assert (gps.lat, gps.lon, gps.fix_type) == (gpi.lat, gpi.lon, C.GPS_FIX_TYPE_3D_FIX)
    assert alt.altitude_amsl == pytest.approx(488.0 + z, abs=0.01)
    assert alt.altitude_relative == pytest.approx(z, abs=0.01)
    status = rig.messages("SYS_STATUS")[-1]
    gps_bit = C.MAV_SYS_STATUS_SENSOR_GPS
    assert status.onboard_control_sensors_present & gps_bit and status.onboard_control_sensors_health & gps_bit
    rig.send(rig.companion.command(C.MAV_CMD_GET_HOME_POSITION))
    home = rig.messages("HOME_POSITION")[-1]
    assert home.latitude == pytest.approx(47.397742e7, abs=1) and home.altitude == 488000   # armed on the spot


def test_statustext_keeps_px4s_length_in_chunks():
    rig = Rig()
    text = "Preflight Fail: " + "x" * 90                              # 106 characters
    rig.emulator.statustext(C.MAV_SEVERITY_CRITICAL, text)
    chunks = rig.messages("STATUSTEXT")
    assert [m.chunk_seq for m in chunks] == [0, 1, 2] and len({m.id for m in chunks}) == 1 and chunks[0].id != 0
    mav = C.MAVLink(None)
    decoded = [mav.decode(bytearray(m.pack(mav))) for m in chunks]
    assert "".join(m.text for m in decoded) == text
    rig.messages(clear=True)
    rig.emulator.statustext(C.MAV_SEVERITY_INFO, "y" * 300)
    assert sum(len(m.text) for m in rig.messages("STATUSTEXT")) == 126   # PX4's 127-byte log buffer
    rig.messages(clear=True)
    rig.emulator.statustext(C.MAV_SEVERITY_INFO, "short")
    assert [(m.id, m.chunk_seq) for m in rig.messages("STATUSTEXT")] == [(0, 0)]
