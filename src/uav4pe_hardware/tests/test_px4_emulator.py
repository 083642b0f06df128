"""The PX4 emulator's rules, driven directly (no sockets) with an injected clock, and its command line."""
import socket
import subprocess
import sys
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator, main
from uav4pe_hardware import px4_modes


class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


class Companion:
    """Builds the messages a companion computer sends."""

    def __init__(self):
        self.mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=191)

    def decoded(self, message):
        return self.mav.decode(bytearray(message.pack(self.mav)))

    def setpoint(self, z_up=1.0):
        return self.decoded(mavlink2.MAVLink_set_position_target_local_ned_message(
            0, 1, 1, mavlink2.MAV_FRAME_LOCAL_NED, 2552, 0.0, 0.0, -z_up, 0, 0, 0, 0, 0, 0, 0.0, 0))

    def command(self, command, *params):
        params = tuple(params) + (0.0,) * (7 - len(params))
        return self.decoded(mavlink2.MAVLink_command_long_message(1, 1, command, 0, *params))


def _acks(emulator):
    out = [m for m in emulator.outbox if m.get_type() == "COMMAND_ACK"]
    return [(m.command, m.result) for m in out]


def _texts(emulator):
    return [m.text for m in emulator.outbox if m.get_type() == "STATUSTEXT"]


def _run(emulator, clock, companion, seconds, stream=True, dt=0.05):
    for _ in range(int(round(seconds / dt))):
        clock.t += dt
        if stream:
            emulator.handle(companion.setpoint(), clock.t)
        emulator.advance(clock.t)


@pytest.fixture
def rig():
    clock = FakeClock()
    emulator = Px4Emulator(EmulatorConfig(url="udpin://127.0.0.1:0"), clock=clock)
    return emulator, clock, Companion()


def test_heartbeat_uses_px4_custom_mode_and_armed_flag(rig):
    emulator, clock, companion = rig
    emulator.advance(clock.t)
    beat = [m for m in emulator.outbox if m.get_type() == "HEARTBEAT"][0]
    assert (beat.type, beat.autopilot) == (mavlink2.MAV_TYPE_QUADROTOR, mavlink2.MAV_AUTOPILOT_PX4)
    assert beat.custom_mode == px4_modes.encode_custom_mode(4, 3) == (3 << 24) | (4 << 16)
    assert not beat.base_mode & 128 and beat.base_mode & 1


def test_offboard_needs_a_setpoint_within_com_of_loss_t_as_px4_v114(rig):
    """PX4 v1.14's offboardCheck: OFFBOARD is available while the last setpoint is younger than COM_OF_LOSS_T,
    so MAVSDK's examples (one setpoint, then offboard.start() at once) work; without a setpoint it is refused."""
    emulator, clock, companion = rig
    set_offboard = (mavlink2.MAV_CMD_DO_SET_MODE, 1, px4_modes.MAIN_OFFBOARD, 0)
    emulator.handle(companion.command(*set_offboard), clock.t)
    assert _acks(emulator)[-1] == (176, mavlink2.MAV_RESULT_TEMPORARILY_REJECTED)
    assert "Switching to Offboard is currently not available" in _texts(emulator)
    emulator.handle(companion.setpoint(), clock.t)                   # one setpoint, then the switch at once
    emulator.handle(companion.command(*set_offboard), clock.t)
    assert _acks(emulator)[-1] == (176, mavlink2.MAV_RESULT_ACCEPTED) and emulator.mode == "OFFBOARD"
    emulator.handle(companion.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, 4, 3), clock.t)   # back to Hold
    _run(emulator, clock, companion, 1.05, stream=False)             # COM_OF_LOSS_T (1 s) without setpoints
    emulator.handle(companion.command(*set_offboard), clock.t)
    assert _acks(emulator)[-1][1] == mavlink2.MAV_RESULT_TEMPORARILY_REJECTED and emulator.mode == "AUTO.LOITER"
    _run(emulator, clock, companion, 0.05)
    emulator.handle(companion.command(*set_offboard), clock.t)
    assert _acks(emulator)[-1][1] == mavlink2.MAV_RESULT_ACCEPTED


def test_arming_in_offboard_needs_a_recent_setpoint(rig):
    emulator, clock, companion = rig
    _run(emulator, clock, companion, 0.1)
    emulator.handle(companion.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, 6), clock.t)
    _run(emulator, clock, companion, 1.1, stream=False)
    emulator.handle(companion.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1), clock.t)
    assert _acks(emulator)[-1] == (400, mavlink2.MAV_RESULT_TEMPORARILY_REJECTED)
    assert "Arming denied: offboard signal lost" in _texts(emulator)
    emulator.handle(companion.setpoint(), clock.t)
    emulator.handle(companion.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1), clock.t)
    assert _acks(emulator)[-1] == (400, mavlink2.MAV_RESULT_ACCEPTED) and emulator.armed


def test_every_command_gets_an_ack_and_manual_modes_are_refused(rig):
    emulator, clock, companion = rig
    for command in (mavlink2.MAV_CMD_DO_SET_SERVO, mavlink2.MAV_CMD_NAV_TAKEOFF, mavlink2.MAV_CMD_NAV_LAND,
                    mavlink2.MAV_CMD_REQUEST_MESSAGE):
        emulator.handle(companion.command(command), clock.t)
    emulator.handle(companion.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, px4_modes.MAIN_POSCTL), clock.t)
    assert [a[0] for a in _acks(emulator)] == [183, 22, 21, 512, 176]
    assert _acks(emulator)[0][1] == mavlink2.MAV_RESULT_UNSUPPORTED
    assert _acks(emulator)[-1][1] == mavlink2.MAV_RESULT_TEMPORARILY_REJECTED
    assert "Switching to Position is currently not available" in _texts(emulator)   # no RC, no manual modes


def test_takeoff_mode_climbs_then_loiters_and_preflight_auto_disarm(rig):
    emulator, clock, companion = rig
    emulator.handle(companion.command(mavlink2.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, float("nan"), 0, 0, 2.0), clock.t)
    emulator.handle(companion.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1), clock.t)
    assert emulator.armed and emulator.mode == "AUTO.TAKEOFF"
    _run(emulator, clock, companion, 8.0, stream=False)
    assert emulator.mode == "AUTO.LOITER"
    assert emulator.state().position_enu_m[2] == pytest.approx(2.0, abs=0.1)
    emulator.handle(companion.command(mavlink2.MAV_CMD_NAV_LAND), clock.t)
    _run(emulator, clock, companion, 8.0, stream=False)
    assert not emulator.armed and "Disarmed by landing" in _texts(emulator)
    # arming without taking off: PX4 disarms after COM_DISARM_PRFLT (10 s)
    emulator.handle(companion.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, 4, 3), clock.t)
    emulator.handle(companion.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1), clock.t)
    assert emulator.armed
    _run(emulator, clock, companion, 10.5, stream=False)
    assert not emulator.armed and "Disarmed by auto preflight disarming" in _texts(emulator)


def test_px4_sitl_battery_drains_while_armed_to_its_floor_and_refills_on_disarm(rig):
    emulator, clock, companion = rig
    _run(emulator, clock, companion, 1.5)
    emulator.handle(companion.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, 6), clock.t)
    emulator.handle(companion.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1), clock.t)
    _run(emulator, clock, companion, 12.0)
    assert emulator.battery == pytest.approx(1.0 - 12.0 / 60.0, abs=0.01)    # SIM_BAT_DRAIN 60 s
    _run(emulator, clock, companion, 40.0)
    assert emulator.battery == pytest.approx(0.5)                            # SIM_BAT_MIN_PCT 50 %
    emulator.handle(companion.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 0, 21196), clock.t)
    assert emulator.battery == 1.0


def test_speed_factor_scales_physics_not_protocol(rig):
    clock = FakeClock()
    fast = Px4Emulator(EmulatorConfig(url="udpin://127.0.0.1:0", speed=5.0), clock=clock)
    companion = Companion()
    _run(fast, clock, companion, 1.2)
    fast.handle(companion.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, 6), clock.t)
    assert fast.mode == "OFFBOARD"               # the 1 s stream rule is wall time
    fast.handle(companion.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1), clock.t)
    _run(fast, clock, companion, 1.0)
    assert fast.sim_time_s == pytest.approx(5.0 * 2.2, abs=0.05)
    assert fast.state().position_enu_m[2] == pytest.approx(1.0, abs=0.1)     # 5 s of physics in 1 s


def test_noise_is_seeded(rig):
    def positions(seed):
        clock = FakeClock()
        emulator = Px4Emulator(EmulatorConfig(url="udpin://127.0.0.1:0", position_noise_std_m=0.05, seed=seed),
                               clock=clock)
        for _ in range(10):
            clock.t += 0.04
            emulator.advance(clock.t)
        return [(m.x, m.y, m.z) for m in emulator.outbox if m.get_type() == "LOCAL_POSITION_NED"]
    assert positions(3) == positions(3) and positions(3) != positions(4)


def test_bad_config_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown PX4 parameter 'COM_NOPE'"):
        EmulatorConfig(params={"COM_NOPE": 1})
    with pytest.raises(ValueError, match="speed must be > 0"):
        EmulatorConfig(speed=0)
    assert main(["--param", "COM_OF_LOSS_T"]) == 2


def test_command_line_process_speaks_mavlink(tmp_path):
    listener = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    listener.bind(("127.0.0.1", 0))
    listener.settimeout(5.0)
    port = listener.getsockname()[1]
    ready = tmp_path / "ready"
    proc = subprocess.Popen([sys.executable, "-m", "uav4pe_hardware.px4_emulator", "--url",
                             "udp://127.0.0.1:0@127.0.0.1:%d" % port, "--ready-file", str(ready)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        mav = mavlink2.MAVLink(None)
        mav.robust_parsing = True
        deadline = time.monotonic() + 10.0
        kinds = set()
        while time.monotonic() < deadline and not {"HEARTBEAT", "LOCAL_POSITION_NED"} <= kinds:
            data, _ = listener.recvfrom(65535)
            kinds |= {m.get_type() for m in (mav.parse_buffer(data) or [])}
        assert {"HEARTBEAT", "LOCAL_POSITION_NED"} <= kinds
        assert ready.read_text().startswith("127.0.0.1:")
    finally:
        proc.terminate()
        proc.wait(timeout=5)
        listener.close()
    assert proc.returncode == 0


def test_second_link_serves_a_ground_station_alongside_the_companion():
    def udp():
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sock.bind(("127.0.0.1", 0))
        sock.settimeout(3.0)
        return sock
    companion, gcs = udp(), udp()
    emulator = Px4Emulator(EmulatorConfig(url="udp://127.0.0.1:0@127.0.0.1:%d" % companion.getsockname()[1],
                                          gcs_url="udp://127.0.0.1:0@127.0.0.1:%d" % gcs.getsockname()[1])).start()
    try:
        parsers = {name: mavlink2.MAVLink(None) for name in ("companion", "gcs")}

        def receive(sock, name, wanted, deadline_s=3.0):
            end = time.monotonic() + deadline_s
            while time.monotonic() < end:
                data, sender = sock.recvfrom(65535)
                for m in parsers[name].parse_buffer(data) or []:
                    if m.get_type() == wanted:
                        return m, sender
            raise AssertionError("no %s on the %s link" % (wanted, name))
        receive(companion, "companion", "HEARTBEAT")
        _, emulator_gcs_address = receive(gcs, "gcs", "HEARTBEAT")
        station = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        gcs.sendto(station.command_long_encode(1, 1, mavlink2.MAV_CMD_REQUEST_MESSAGE, 0,
                                               mavlink2.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0, 0, 0, 0)
                   .pack(station), emulator_gcs_address)
        ack, _ = receive(gcs, "gcs", "COMMAND_ACK")
        assert (ack.command, ack.result) == (512, mavlink2.MAV_RESULT_ACCEPTED)
        assert ack.target_system == 255
    finally:
        emulator.stop()
        companion.close()
        gcs.close()


def _hover(emulator, clock, companion, seconds=3.0):
    _run(emulator, clock, companion, 1.2)
    emulator.handle(companion.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, 6), clock.t)
    emulator.handle(companion.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1), clock.t)
    _run(emulator, clock, companion, seconds)


def test_wind_gusts_push_the_vehicle_reproducibly():
    def trajectory(seed, gust):
        clock = FakeClock()
        emulator = Px4Emulator(EmulatorConfig(url="udpin://127.0.0.1:0", wind_gust_std_mps=gust, seed=seed),
                               clock=clock)
        companion = Companion()
        _hover(emulator, clock, companion, 6.0)
        xs = []
        for _ in range(60):
            _run(emulator, clock, companion, 0.1)
            xs.append(emulator.state().position_enu_m[:2])
        return xs
    calm = trajectory(1, 0.0)
    gusty = trajectory(1, 0.5)
    assert max(abs(x) + abs(y) for x, y in calm) < 1e-6
    assert max(abs(x) + abs(y) for x, y in gusty) > 0.01
    assert trajectory(1, 0.5) == gusty and trajectory(2, 0.5) != gusty


def test_critical_battery_lands_when_com_low_bat_act_says_so(rig):
    clock = FakeClock()
    emulator = Px4Emulator(EmulatorConfig(url="udpin://127.0.0.1:0", battery_model="persistent", initial_battery=0.2,
                                          params={"COM_LOW_BAT_ACT": 2, "SIM_BAT_DRAIN": 60.0}), clock=clock)
    companion = Companion()
    _hover(emulator, clock, companion, 3.0)
    assert emulator.state().in_air and emulator.mode == "OFFBOARD"
    assert emulator.battery == pytest.approx(0.15, abs=0.005)     # 3 s armed of SIM_BAT_DRAIN 60 s
    _run(emulator, clock, companion, 1.0)
    assert "Low battery level! Return advised" in _texts(emulator) and emulator.mode == "OFFBOARD"
    _run(emulator, clock, companion, 7.0)                             # below BAT_CRIT_THR 0.07
    assert "Critical battery level! Land now" in _texts(emulator)
    assert emulator.mode == "AUTO.LAND" and emulator.state().failsafe == "battery"
