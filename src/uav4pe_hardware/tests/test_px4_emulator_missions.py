"""The mission protocol (PX4 v1.14 mavlink_mission.cpp) and AUTO.MISSION flights, on the emulator core."""
import math

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from px4_rig import NAN, Rig
from uav4pe_hardware.px4_emulator.geodesy import MapProjection

C = mavlink2
REL = C.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT


def _item(rig, seq, command, north=0.0, east=0.0, alt=2.0, frame=REL, p1=0.0, p2=0.5, current=0):
    e = rig.emulator
    lat, lon = MapProjection(e.config.home_lat_deg, e.config.home_lon_deg).reproject(north, east)
    return rig.companion.decoded(C.MAVLink_mission_item_int_message(
        1, 1, seq, frame, command, current, 1, p1, p2, 0.0, NAN, int(round(lat * 1e7)), int(round(lon * 1e7)), alt, 0))


def _plan(rig):
    return [_item(rig, 0, C.MAV_CMD_NAV_TAKEOFF, alt=2.0, current=1),
            _item(rig, 1, C.MAV_CMD_NAV_WAYPOINT, north=3.0, alt=2.0),
            rig.companion.decoded(C.MAVLink_mission_item_int_message(1, 1, 2, C.MAV_FRAME_MISSION,
                                                                     C.MAV_CMD_DO_CHANGE_SPEED, 0, 1, 1, 1.5, -1,
                                                                     0, 0, 0, NAN, 0)),
            _item(rig, 3, C.MAV_CMD_NAV_WAYPOINT, north=3.0, east=2.0, alt=3.0, p1=1.0),
            _item(rig, 4, C.MAV_CMD_NAV_LAND, north=3.0, east=2.0, alt=0.0)]


def _upload(rig, items):
    rig.send(rig.companion.decoded(C.MAVLink_mission_count_message(1, 1, len(items), 0)))
    for item in items:
        request = rig.messages("MISSION_REQUEST_INT")[-1]
        assert (request.seq, request.target_system, request.target_component) == (item.seq, 1, 191)
        rig.send(item)
    return rig.messages("MISSION_ACK")[-1]


def test_upload_download_and_clear():
    rig = Rig()
    ack = _upload(rig, _plan(rig))
    assert (ack.type, ack.target_component) == (C.MAV_MISSION_ACCEPTED, 191)
    rig.send(rig.companion.decoded(C.MAVLink_mission_request_list_message(1, 1, 0)))
    assert rig.messages("MISSION_COUNT")[-1].count == 5
    sent = _plan(rig)
    for seq in range(5):
        rig.send(rig.companion.decoded(C.MAVLink_mission_request_int_message(1, 1, seq, 0)))
        got = rig.messages("MISSION_ITEM_INT")[-1]
        assert (got.seq, got.command, got.frame, got.x, got.y, got.z) == pytest.approx(
            (seq, sent[seq].command, sent[seq].frame, sent[seq].x, sent[seq].y, sent[seq].z), nan_ok=True)
    assert rig.messages("MISSION_CURRENT")[-1].total == 5
    rig.send(rig.companion.decoded(C.MAVLink_mission_clear_all_message(1, 1, 0)))
    assert rig.messages("MISSION_ACK")[-1].type == C.MAV_MISSION_ACCEPTED and not rig.emulator.missions.items


@pytest.mark.parametrize("broken, result", [
    (dict(command=C.MAV_CMD_DO_SET_SERVO + 10000), C.MAV_MISSION_UNSUPPORTED),
    (dict(frame=C.MAV_FRAME_LOCAL_NED), C.MAV_MISSION_UNSUPPORTED_FRAME),
    (dict(x=91 * 10 ** 7), C.MAV_MISSION_INVALID_PARAM5_X),
    (dict(z=NAN), C.MAV_MISSION_INVALID_PARAM7),
])
def test_items_px4_cannot_fly_end_the_upload_with_the_reason(broken, result):
    rig = Rig()
    rig.send(rig.companion.decoded(C.MAVLink_mission_count_message(1, 1, 2, 0)))
    fields = dict(target_system=1, target_component=1, seq=0, frame=REL, command=C.MAV_CMD_NAV_WAYPOINT, current=0,
                  autocontinue=1, param1=0, param2=0, param3=0, param4=0, x=-274776800, y=1530284900, z=2.0,
                  mission_type=0)
    fields.update(broken)
    rig.send(rig.companion.decoded(C.MAVLink_mission_item_int_message(**fields)))
    assert rig.messages("MISSION_ACK")[-1].type == result and not rig.emulator.missions.items
    assert rig.command(C.MAV_CMD_DO_SET_MODE, 1, 4, 4)[1] == C.MAV_RESULT_TEMPORARILY_REJECTED
    assert "Switching to Mission is currently not available" in rig.texts()


def test_transfer_retries_gives_up_refuses_a_second_count_and_capacity():
    rig = Rig()
    rig.send(rig.companion.decoded(C.MAVLink_mission_count_message(1, 1, 3, 0)))
    rig.run(0.3, stream=False)
    assert [m.seq for m in rig.messages("MISSION_REQUEST_INT")] == [0, 0]           # asked again after 250 ms
    rig.send(rig.companion.decoded(C.MAVLink_mission_item_int_message(1, 1, 2, REL, 16, 0, 1, 0, 0, 0, 0,
                                                                      -274776800, 1530284900, 2.0, 0)))
    assert rig.emulator.missions._transfer["next"] == 0                              # wrong seq: ignored
    other = rig.companion.decoded(C.MAVLink_mission_count_message(1, 1, 3, 1))
    rig.send(other)
    assert rig.messages("MISSION_ACK")[-1].type == C.MAV_MISSION_ERROR
    rig.run(5.1, stream=False)
    assert "Operation timeout" in rig.texts() and rig.emulator.missions._transfer is None
    rig.send(rig.companion.decoded(C.MAVLink_mission_count_message(1, 1, 501, 0)))
    assert rig.messages("MISSION_ACK")[-1].type == C.MAV_MISSION_NO_SPACE


def test_mission_flight_takeoff_waypoints_speed_and_land():
    rig = Rig(speed=4.0)
    e = rig.emulator
    assert _upload(rig, _plan(rig)).type == C.MAV_MISSION_ACCEPTED
    assert rig.command(C.MAV_CMD_DO_SET_MODE, 1, 4, 4)[1] == C.MAV_RESULT_ACCEPTED
    assert rig.command(C.MAV_CMD_COMPONENT_ARM_DISARM, 1)[1] == C.MAV_RESULT_ACCEPTED
    visited, complete = [], []

    def track():
        state = e.state()
        visited.append(state.position_enu_m)
        complete.append(state.mission_complete)
        return not state.armed
    rig.run_until(track, 60.0, what="mission flown, landed and disarmed")
    assert any(complete) and e.mode == "AUTO.MISSION"
    reached = [m.seq for m in rig.messages("MISSION_ITEM_REACHED")]
    assert sorted(set(reached)) == [0, 1, 2, 3, 4] and reached.index(1) < reached.index(3) < reached.index(4)
    assert max(p[2] for p in visited) == pytest.approx(3.0, abs=0.2)
    assert min(math.dist(p, (0.0, 3.0, 2.0)) for p in visited) < 0.6                 # waypoint 1 (0.5 m radius)
    assert min(math.dist(p, (2.0, 3.0, 3.0)) for p in visited) < 0.6                 # waypoint 2
    assert e.state().position_enu_m == pytest.approx((2.0, 3.0, 0.0), abs=0.1)
    assert "Disarmed by landing" in rig.texts()
    states = [m.mission_state for m in rig.messages("MISSION_CURRENT")]
    assert C.MISSION_STATE_ACTIVE in states and C.MISSION_STATE_COMPLETE in states
    assert e.missions.current_seq == 0                                               # rewound after landing


def test_mission_without_takeoff_item_takes_off_first_and_mission_start_arms():
    rig = Rig(speed=4.0)
    e = rig.emulator
    assert rig.command(C.MAV_CMD_MISSION_START, 0)[1] == C.MAV_RESULT_DENIED        # no mission yet
    assert "Mission start denied! No valid mission" in rig.texts()
    _upload(rig, [_item(rig, 0, C.MAV_CMD_NAV_WAYPOINT, north=1.0, alt=1.0),
                  _item(rig, 1, C.MAV_CMD_NAV_LOITER_UNLIM, north=2.0, alt=1.0)])
    assert rig.command(C.MAV_CMD_MISSION_START, 0)[1] == C.MAV_RESULT_ACCEPTED
    assert e.armed and e.mode == "AUTO.MISSION"
    climb = []

    def climbed():
        climb.append(e.state().position_enu_m)
        return climb[-1][1] > 0.05
    rig.run_until(climbed, 20.0, what="heading for the first waypoint")
    # a vertical take-off towards MIS_TAKEOFF_ALT (2.5 m) first, left within NAV_MC_ALT_RAD (0.8 m) of it
    assert climb[-1][2] >= 2.5 - 0.8 - 0.05 and all(abs(p[1]) < 0.01 for p in climb if p[2] < 1.65)
    rig.run_until(lambda: math.dist(e.state().position_enu_m, (0.0, 2.0, 1.0)) < 0.1, 30.0, what="loiter point")
    rig.run(3.0, stream=False)
    assert e.missions.current_seq == 1 and not e.missions.complete                   # LOITER_UNLIM holds
