"""The emulator never dies on input: fuzzed message fields (hypothesis: NaN, infinities, extremes), an exception
inside one handler, and a second sender that must not take the link away (PX4 keeps its partner)."""
import math
import socket
import time

from hypothesis import given, strategies as st
from pymavlink.dialects.v20 import common as mavlink2

from px4_rig import Rig
from uav4pe_hardware.px4_emulator import PX4_PARAMETERS, EmulatorConfig, Px4Emulator

C = mavlink2
FUZZED = [C.MAVLink_command_long_message, C.MAVLink_command_int_message,
          C.MAVLink_set_position_target_local_ned_message, C.MAVLink_set_position_target_global_int_message,
          C.MAVLink_set_attitude_target_message, C.MAVLink_set_mode_message, C.MAVLink_param_set_message,
          C.MAVLink_param_request_read_message, C.MAVLink_mission_count_message, C.MAVLink_mission_item_int_message,
          C.MAVLink_mission_item_message, C.MAVLink_mission_request_int_message,
          C.MAVLink_mission_set_current_message, C.MAVLink_mission_clear_all_message,
          C.MAVLink_file_transfer_protocol_message, C.MAVLink_vision_position_estimate_message,
          C.MAVLink_timesync_message, C.MAVLink_ping_message]
COMMANDS = [C.MAV_CMD_COMPONENT_ARM_DISARM, C.MAV_CMD_DO_SET_MODE, C.MAV_CMD_NAV_TAKEOFF, C.MAV_CMD_NAV_LAND,
            C.MAV_CMD_NAV_RETURN_TO_LAUNCH, C.MAV_CMD_DO_REPOSITION, C.MAV_CMD_DO_CHANGE_SPEED,
            C.MAV_CMD_DO_CHANGE_ALTITUDE, C.MAV_CMD_DO_SET_HOME, C.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN,
            C.MAV_CMD_DO_MOTOR_TEST, C.MAV_CMD_DO_FLIGHTTERMINATION, C.MAV_CMD_MISSION_START,
            C.MAV_CMD_DO_SET_MISSION_CURRENT, C.MAV_CMD_SET_MESSAGE_INTERVAL, C.MAV_CMD_GET_MESSAGE_INTERVAL,
            C.MAV_CMD_REQUEST_MESSAGE, C.MAV_CMD_NAV_WAYPOINT, C.MAV_CMD_NAV_LOITER_UNLIM, C.MAV_CMD_NAV_DELAY]
_INT_RANGES = {"int8_t": (-128, 127), "uint8_t": (0, 255), "int16_t": (-2 ** 15, 2 ** 15 - 1),
               "uint16_t": (0, 2 ** 16 - 1), "int32_t": (-2 ** 31, 2 ** 31 - 1), "uint32_t": (0, 2 ** 32 - 1),
               "int64_t": (-2 ** 63, 2 ** 63 - 1), "uint64_t": (0, 2 ** 64 - 1)}


def _number(kind):
    if kind in ("float", "double"):
        width = 32 if kind == "float" else 64
        return st.one_of(st.floats(width=width), st.sampled_from([math.nan, math.inf, -math.inf, 3.4e38, -3.4e38,
                                                                   1e-45, 0.0, 1.0, 21196.0]))
    lo, hi = _INT_RANGES[kind]
    return st.one_of(st.integers(lo, hi), st.sampled_from([lo, hi, 0, 1]))


def _field(cls, name, kind, length):
    if name in ("target_system", "target_component"):
        return st.sampled_from([1, 1, 1, 0, 2, 255])
    if name == "command":
        return st.one_of(st.sampled_from(COMMANDS), st.integers(0, 2 ** 16 - 1))
    if name == "param_id":
        return st.one_of(st.sampled_from(sorted(PX4_PARAMETERS)).map(str.encode), st.binary(max_size=16))
    if name in ("param_type", "mission_type", "frame", "coordinate_frame"):
        return st.one_of(st.sampled_from([0, 1, 2, 3, 5, 6, 7, 8, 9, 11, 255]), st.integers(0, 255))
    if kind == "char":
        return st.binary(max_size=length)
    if length:
        return st.lists(_number(kind), min_size=length, max_size=length)
    return _number(kind)


def _message(cls):
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths))
    fields = [_field(cls, name, kind, lengths[name]) for name, kind in zip(cls.fieldnames, cls.fieldtypes)]
    return st.tuples(*fields).map(lambda values: cls(*values))


MESSAGES = st.one_of(*[_message(cls) for cls in FUZZED])


@given(st.lists(MESSAGES, min_size=1, max_size=6), st.booleans())
def test_fuzzed_message_fields_never_stop_the_heartbeat(messages, flying):
    rig = Rig()
    if flying:
        rig.hover(1.0, seconds=1.0)
    for message in messages:
        rig.send(rig.companion.decoded(message))     # an exception here fails the test: handlers must not raise
        rig.run(0.05, stream=flying)
    rig.messages(clear=True)
    rig.run(1.1, stream=False)
    mav = C.MAVLink(None)
    kinds = set()
    for message in rig.messages():
        message.pack(mav)                            # every answer and stream still packs
        kinds.add(message.get_type())
    assert "HEARTBEAT" in kinds
    state = rig.emulator.state()
    assert all(math.isfinite(v) for v in state.position_enu_m + state.velocity_enu_mps + (state.yaw_enu_rad,))


def _udp():
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.2)
    return sock


def _receive(sock, parser, until, deadline_s=5.0):
    """Collect messages from `sock` until `until(messages)` holds or the deadline passes."""
    got = []
    end = time.monotonic() + deadline_s
    while time.monotonic() < end and not until(got):
        try:
            data, _ = sock.recvfrom(65535)
        except socket.timeout:
            continue
        got.extend(parser.parse_buffer(data) or [])
    return got


def test_io_loop_survives_a_failing_handler_and_says_so_once():
    client = _udp()
    log = []
    emulator = Px4Emulator(EmulatorConfig(url="udp://127.0.0.1:0@127.0.0.1:%d" % client.getsockname()[1]),
                           log=log.append)

    def broken(message, now):
        raise RuntimeError("injected")
    emulator._dispatch["PING"] = broken
    emulator.start()
    try:
        station = C.MAVLink(None, srcSystem=255, srcComponent=190)
        address = emulator.local_address
        for seq in range(3):
            client.sendto(C.MAVLink_ping_message(0, seq, 0, 0).pack(station), address)
        client.sendto(C.MAVLink_command_long_message(1, 1, 400, 0, math.nan, 0, 0, 0, 0, 0, 0).pack(station), address)
        client.sendto(C.MAVLink_command_long_message(1, 1, 400, 0, 0.0, *[math.nan] * 6).pack(station), address)
        parser = C.MAVLink(None)
        got = _receive(client, parser, lambda ms: sum(m.get_type() == "COMMAND_ACK" for m in ms) >= 2
                       and sum(m.get_type() == "HEARTBEAT" for m in ms) >= 2)
        acks = [m.result for m in got if m.get_type() == "COMMAND_ACK"]
        assert acks[:2] == [C.MAV_RESULT_DENIED, C.MAV_RESULT_ACCEPTED]
        assert sum(m.get_type() == "HEARTBEAT" for m in got) >= 2
        faults = [line for line in log if "handling PING failed" in line]
        assert len(faults) == 1 and "RuntimeError: injected" in faults[0]
        assert emulator.state().handler_faults == 3
    finally:
        emulator.stop()
        client.close()


def test_the_first_partner_keeps_the_link_as_with_px4():
    partner, intruder = _udp(), _udp()
    emulator = Px4Emulator(EmulatorConfig(url="udpin://127.0.0.1:0")).start()
    try:
        address = emulator.local_address
        mav_partner = C.MAVLink(None, srcSystem=255, srcComponent=190)
        mav_intruder = C.MAVLink(None, srcSystem=254, srcComponent=190)
        partner.sendto(C.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(mav_partner), address)
        parser = C.MAVLink(None)
        assert _receive(partner, parser, lambda ms: any(m.get_type() == "HEARTBEAT" for m in ms))
        intruder.sendto(C.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(mav_intruder), address)
        intruder.sendto(C.MAVLink_param_request_list_message(1, 1).pack(mav_intruder), address)
        got = _receive(partner, parser, lambda ms: sum(m.get_type() == "HEARTBEAT" for m in ms) >= 2)
        assert sum(m.get_type() == "HEARTBEAT" for m in got) >= 2      # the partner still gets the telemetry
        intruder.setblocking(False)
        try:
            stolen = intruder.recv(65535)
        except BlockingIOError:
            stolen = b""
        assert stolen == b""                                            # and the intruder none of it
    finally:
        emulator.stop()
        partner.close()
        intruder.close()


@given(st.lists(_message(C.MAVLink_mission_item_int_message), min_size=1, max_size=4))
def test_fuzzed_missions_upload_or_are_refused_and_fly_without_breaking(items):
    rig = Rig(speed=4.0)
    rig.send(rig.companion.decoded(C.MAVLink_mission_count_message(1, 1, len(items), 0)))
    for seq, item in enumerate(items):
        item.seq, item.target_system, item.target_component, item.mission_type = seq, 1, 1, 0
        rig.send(rig.companion.decoded(item))
    acks = rig.messages("MISSION_ACK")
    assert len(acks) <= 1 and (not acks or acks[0].target_component == 191)
    rig.command(C.MAV_CMD_MISSION_START, 0)
    rig.messages(clear=True)
    rig.run(2.0, stream=False)
    mav = C.MAVLink(None)
    assert "HEARTBEAT" in {m.get_type() for m in rig.messages() if m.pack(mav)}
    state = rig.emulator.state()
    assert all(math.isfinite(v) for v in state.position_enu_m + state.velocity_enu_mps)
