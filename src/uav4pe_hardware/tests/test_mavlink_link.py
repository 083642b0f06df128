"""The autopilot link against the PX4 emulator over UDP loopback (ephemeral ports only)."""
import math
import os
import threading

import pytest

from uav4pe_hardware.loopback import linked_pair, take_off, wait_until
from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator
from uav4pe_hardware import px4_modes
from uav4pe_hardware.mavlink_link import (CommandRejectedError, HeartbeatTimeoutError, LinkConfig, MavlinkLink,
                                            OffboardError)
from uav4pe_hardware.mavlink_transport import ConnectionUrlError, SerialTransport, parse_url


def test_url_forms_and_loopback_default():
    assert parse_url("udpin://:14540").bind == ("127.0.0.1", 14540)
    assert parse_url("udpout://localhost:14580").remote == ("127.0.0.1", 14580)
    mavros = parse_url("udp://:14540@127.0.0.1:14580")
    assert (mavros.bind, mavros.remote) == (("127.0.0.1", 14540), ("127.0.0.1", 14580))
    assert parse_url("udp://:14540@").remote is None
    assert parse_url("tcp://127.0.0.1:5760").kind == "tcp"
    serial = parse_url("/dev/ttyAMA0:921600")
    assert (serial.kind, serial.device, serial.baud) == ("serial", "/dev/ttyAMA0", 921600)
    assert parse_url("serial:///dev/ttyUSB0:57600").device == "/dev/ttyUSB0"
    for bad, needle in (("http://x:1", "unknown scheme"), ("udpin://host", "HOST:PORT"),
                        ("udpin://:99999", "out of range"), ("/dev/ttyS0:12345", "unsupported baud"),
                        ("nonsense", "expected")):
        with pytest.raises(ConnectionUrlError, match=needle):
            parse_url(bad)
    with pytest.raises(ValueError, match="setpoint_rate_hz"):
        LinkConfig(setpoint_rate_hz=2.0)


def test_no_autopilot_gives_a_clear_heartbeat_timeout():
    silent = MavlinkLink(LinkConfig(url="udpin://127.0.0.1:0"))
    try:
        with pytest.raises(HeartbeatTimeoutError, match="no HEARTBEAT from an autopilot on udpin://127.0.0.1:0"):
            silent.connect(timeout_s=0.3)
    finally:
        silent.close()


def test_telemetry_shows_px4_mode_battery_and_landed_state():
    with linked_pair() as (link, emulator):
        assert link.wait_for(lambda t: t.position_enu_m is not None and not math.isnan(t.battery_remaining)
                             and t.landed_state == 1 and t.attitude_rpy_enu_rad is not None, 3.0)
        t = link.telemetry()
        assert (t.connected, t.armed, t.mode) == (True, False, "AUTO.LOITER")
        assert (t.autopilot_system, t.autopilot_component) == (1, 1)
        assert t.battery_remaining == pytest.approx(1.0)
        assert t.battery_voltage_v == pytest.approx(3 * 4.05, abs=0.01)
        assert t.landed_state_name == "ON_GROUND"
        assert t.estimator_flags & 8  # ESTIMATOR_POS_HORIZ_REL
        assert link.wait_for(lambda _t: link.position_rate_hz() > 20.0, 3.0)


def test_offboard_is_refused_without_a_setpoint_stream_with_clear_errors():
    with linked_pair(link_kwargs={"command_retries": 1, "temporarily_rejected_delay_s": 0.05}) as (link, emulator):
        with pytest.raises(OffboardError, match="no setpoint stream"):
            link.request_offboard()
        with pytest.raises(CommandRejectedError) as refused:
            link.set_mode("OFFBOARD")
        assert "MAV_CMD_DO_SET_MODE" in str(refused.value)
        assert "Switching to Offboard is currently not available" in str(refused.value)
        assert emulator.state().mode == "AUTO.LOITER"
        # PX4 v1.14's offboardCheck: one recent setpoint is enough for the autopilot ...
        link.set_position_setpoint_enu((0.0, 0.0, 1.0))
        wait_until(lambda: emulator.state().setpoints_received > 0, 2.0, "the first setpoint")
        link.set_mode("OFFBOARD")
        assert emulator.state().mode == "OFFBOARD"
        link.set_mode("AUTO.LOITER")
        link.request_offboard()  # ... the link still follows the docs' advice: more than 1 s of stream first
        assert emulator.state().mode == "OFFBOARD"
        assert link.stream_duration_s() > 1.0


def test_offboard_flight_goto_land_and_auto_disarm():
    with linked_pair(emulator_kwargs={"speed": 4.0}) as (link, emulator):
        take_off(link, emulator)
        assert link.wait_for(lambda t: t.armed and t.mode == "OFFBOARD" and t.landed_state == 2, 3.0)
        link.set_position_setpoint_enu((0.5, -0.25, 1.2), math.pi / 2)
        wait_until(lambda: math.dist(emulator.state().position_enu_m, (0.5, -0.25, 1.2)) < 0.05, 10.0, "goto")
        assert link.wait_for(lambda t: math.dist(t.position_enu_m, (0.5, -0.25, 1.2)) < 0.06, 1.0)
        assert link.wait_for(lambda t: abs(t.yaw_enu_rad - math.pi / 2) < 0.01, 1.0)
        with pytest.raises(CommandRejectedError, match="TEMPORARILY_REJECTED.*not landed"):
            link.disarm()
        link.land()
        assert (emulator.state().mode, emulator.state().landed_state) == ("AUTO.LAND", 4)  # LANDING
        assert link.wait_for(lambda t: t.mode == "AUTO.LAND", 2.0)
        assert link.wait_for(lambda t: not t.armed and t.landed_state == 1, 15.0)
        assert emulator.state().position_enu_m[2] == pytest.approx(0.0)
        assert any("Disarmed by landing" in s.text for s in link.statustexts())


def test_offboard_setpoint_loss_holds_then_lands():
    params = {"COM_OF_LOSS_T": 0.5, "COM_FAIL_ACT_T": 2.5}
    with linked_pair(emulator_kwargs={"speed": 1.0, "params": params}) as (link, emulator):
        take_off(link, emulator)
        link.stop_setpoint_stream()
        assert link.wait_for(lambda t: t.mode == "AUTO.LOITER", 2.0)
        assert any("offboard signal lost" in s.text for s in link.statustexts())
        assert link.wait_for(lambda t: t.mode == "AUTO.LAND", 4.0)
        assert any("Failsafe: landing" in s.text for s in link.statustexts())
        assert link.wait_for(lambda t: not t.armed, 15.0)


def test_link_loss_mid_flight_triggers_the_failsafe_landing():
    lost = threading.Event()
    reasons = []

    def on_lost(reason):
        reasons.append(reason)
        lost.set()

    with linked_pair(emulator_kwargs={"speed": 4.0}, link_callbacks={"on_link_lost": on_lost}) as (link, emulator):
        take_off(link, emulator)
        emulator.mute_tx = True           # the autopilot still hears us, we no longer hear it
        assert lost.wait(4.0)
        assert "no autopilot HEARTBEAT" in reasons[0]
        assert link.telemetry().link_lost and link.telemetry().failsafe_active
        wait_until(lambda: emulator.state().mode == "AUTO.LAND", 3.0, "failsafe NAV_LAND")
        emulator.mute_tx = False
        assert link.wait_for(lambda t: not t.link_lost, 3.0)
        assert link.wait_for(lambda t: not t.armed and not t.failsafe_active, 15.0)
        assert link.stats.link_losses == 1


def test_arming_is_denied_on_a_low_battery():
    with linked_pair(emulator_kwargs={"battery_model": "persistent", "initial_battery": 0.10}) as (link, emulator):
        assert link.wait_for(lambda t: t.battery_remaining == pytest.approx(0.10), 2.0)
        with pytest.raises(CommandRejectedError, match="TEMPORARILY_REJECTED.*low battery"):
            link.arm()
        assert not emulator.state().armed


def test_random_and_corrupted_bytes_are_ignored_both_ways():
    import numpy as np
    rng = np.random.default_rng(7)
    with linked_pair() as (link, emulator):
        heartbeat = link._codec.mav.heartbeat_encode(18, 8, 0, 0, 4, 3).pack(link._codec.mav)
        broken = bytearray(heartbeat)
        broken[-1] ^= 0xFF                            # bad CRC
        garbage = [bytes(rng.integers(0, 256, 300, dtype=np.uint8)) for _ in range(20)]
        garbage += [b"\xfd\xff" + bytes(10), bytes(broken), b"\xfe\x09" + bytes(5), bytes([0xFD]) * 50]
        for chunk in garbage:
            link.send_raw(chunk)                      # to the emulator
            emulator._codec.send_raw(chunk)           # to the link
        wait_until(lambda: emulator.state().bad_frames > 10, 2.0, "emulator counts bad frames")
        assert link.wait_for(lambda _t: link.stats.bad_frames > 10, 2.0)
        link.set_position_setpoint_enu((0.0, 0.0, 1.0))
        link.request_offboard()                       # both ends still work
        link.arm()
        assert link.wait_for(lambda t: t.armed, 2.0)


def test_serial_link_over_a_pty_pair():
    master, slave = os.openpty()
    emulator = Px4Emulator(EmulatorConfig(url="serial:///dev/null:921600", speed=4.0),
                           transport=SerialTransport.from_fd(master, 921600, "pty master")).start()
    link = MavlinkLink(LinkConfig(url="serial://%s:921600" % os.ttyname(slave)))
    try:
        link.connect(timeout_s=5.0)
        take_off(link, emulator, height_m=1.0)
        link.land()
        assert link.wait_for(lambda t: not t.armed, 15.0)
    finally:
        link.close()
        emulator.stop()
        os.close(slave)


def test_ground_station_protocol_params_mission_version():
    """What QGroundControl / MAVProxy / MAVSDK ask for right after connecting."""
    from pymavlink.dialects.v20 import common as mavlink2
    with linked_pair() as (link, emulator):
        seen = {}
        original = link._handle

        def spy(message, now):
            seen.setdefault(message.get_type(), []).append(message)
            original(message, now)
        link._handle = spy
        link._send(mavlink2.MAVLink_param_request_list_message(1, 1))
        link._send(mavlink2.MAVLink_mission_request_list_message(1, 1, 0))
        link.command_long(mavlink2.MAV_CMD_REQUEST_MESSAGE, (mavlink2.MAVLINK_MSG_ID_AUTOPILOT_VERSION,))
        link._send(mavlink2.MAVLink_param_set_message(1, 1, b"COM_OF_LOSS_T", 0.7, 9))
        link.command_long(mavlink2.MAV_CMD_SET_MESSAGE_INTERVAL, (mavlink2.MAVLINK_MSG_ID_BATTERY_STATUS, 1e5))
        with pytest.raises(CommandRejectedError, match="UNSUPPORTED"):
            link.command_long(mavlink2.MAV_CMD_DO_SET_SERVO, (1, 1500))
        wait_until(lambda: "MISSION_COUNT" in seen and "AUTOPILOT_VERSION" in seen
                   and len(seen.get("PARAM_VALUE", [])) > len(emulator.params), 3.0, "GCS replies")
        assert seen["MISSION_COUNT"][0].count == 0
        assert seen["AUTOPILOT_VERSION"][0].capabilities & mavlink2.MAV_PROTOCOL_CAPABILITY_MAVLINK2
        assert emulator.params["COM_OF_LOSS_T"] == pytest.approx(0.7)
        names = {m.param_id for m in seen["PARAM_VALUE"]}
        assert "COM_OF_LOSS_T" in names and "SIM_BAT_DRAIN" in names
        assert emulator.rates_hz["BATTERY_STATUS"] == pytest.approx(10.0)
        heartbeat_mode = px4_modes.decode_custom_mode(px4_modes.encode_custom_mode(6))
        assert heartbeat_mode == (6, 0)


def test_tcp_link_to_a_tcp_server_emulator():
    emulator = Px4Emulator(EmulatorConfig(url="tcpin://127.0.0.1:0")).start()
    host, port = emulator.local_address
    link = MavlinkLink(LinkConfig(url="tcp://%s:%d" % (host, port)))
    try:
        link.connect(timeout_s=5.0)
        assert link.wait_for(lambda t: t.position_enu_m is not None, 2.0)
        link.set_position_setpoint_enu((0.0, 0.0, 0.5))
        link.request_offboard()
        link.arm()
        assert link.wait_for(lambda t: t.armed, 2.0)
    finally:
        link.close()
        emulator.stop()


def test_total_link_loss_autopilot_holds_then_lands_and_the_link_sees_it():
    """Both directions cut: PX4's offboard-loss failsafe (hold, then land) on the autopilot side, link loss and
    the failsafe on the companion side."""
    lost = threading.Event()
    params = {"COM_OF_LOSS_T": 0.5, "COM_FAIL_ACT_T": 1.0}
    with linked_pair(emulator_kwargs={"speed": 2.0, "params": params},
                     link_callbacks={"on_link_lost": lambda reason: lost.set()}) as (link, emulator):
        take_off(link, emulator)
        emulator.mute_tx = emulator.mute_rx = True
        assert lost.wait(4.0)
        wait_until(lambda: emulator.state().failsafe.startswith("offboard_loss"), 3.0, "offboard-loss failsafe")
        wait_until(lambda: not emulator.state().armed, 20.0, "failsafe landing and disarm")
        emulator.mute_tx = emulator.mute_rx = False
        assert link.wait_for(lambda t: not t.link_lost and not t.armed and not t.failsafe_active, 4.0)


def test_acks_for_other_components_are_not_taken_as_ours():
    """A scripted autopilot answers the first two COMMAND_LONGs with ACKs addressed to a ground station, then to
    us: a command without retries times out; with one retry it succeeds on the retry (confirmation 1)."""
    import socket
    from pymavlink.dialects.v20 import common as mavlink2
    from uav4pe_hardware.mavlink_link import CommandTimeoutError
    link = MavlinkLink(LinkConfig(url="udpin://127.0.0.1:0"))
    link_address = link.local_address
    autopilot = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    autopilot.bind(("127.0.0.1", 0))
    autopilot.settimeout(0.05)
    mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)
    stop = threading.Event()
    answered = []

    def serve():
        parser = mavlink2.MAVLink(None)
        while not stop.is_set():
            autopilot.sendto(mav.heartbeat_encode(2, 12, 1, 0, 3, 3).pack(mav), link_address)
            try:
                data, _ = autopilot.recvfrom(65535)
            except socket.timeout:
                continue
            for m in parser.parse_buffer(data) or []:
                if m.get_type() == "COMMAND_LONG":
                    component = 190 if len(answered) < 2 else 191
                    answered.append((component, m.confirmation))
                    autopilot.sendto(mav.command_ack_encode(m.command, 0, 0, 0, 1, component).pack(mav),
                                     link_address)
    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        link.connect(timeout_s=3.0)
        with pytest.raises(CommandTimeoutError, match="no COMMAND_ACK"):
            link.command_long(400, (1.0,), timeout_s=0.3, retries=0)
        # the retry (confirmation 1) of the next command is answered to us
        assert link.command_long(400, (1.0,), timeout_s=0.3, retries=1) == 0
        assert answered == [(190, 0), (190, 0), (191, 1)]
    finally:
        stop.set()
        thread.join()
        link.close()
        autopilot.close()
