"""uav4pe-preflight against the PX4 emulator: cleared only when every check passes."""
import contextlib
import threading

import pytest

from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator
from uav4pe_hardware.manifest import PreflightThresholds
from uav4pe_hardware.preflight import MocapMonitor, PreflightConfig, main, run_preflight
from uav4pe_hardware.mavlink_link import LinkConfig, MavlinkLink

FAST = PreflightConfig(PreflightThresholds(sample_s=0.6), heartbeat_timeout_s=3.0)


@contextlib.contextmanager
def rig(**emulator_kwargs):
    link = MavlinkLink(LinkConfig(url="udpin://127.0.0.1:0"))
    emulator = Px4Emulator(EmulatorConfig(url="udp://127.0.0.1:0@127.0.0.1:%d" % link.local_address[1],
                                          **emulator_kwargs)).start()
    try:
        yield link, emulator
    finally:
        link.close()
        emulator.stop()


@contextlib.contextmanager
def mocap_publisher(link, emulator, rate_hz, monitor):
    """Feeds the monitor with the emulator's true pose and forwards it as VISION_POSITION_ESTIMATE."""
    stop = threading.Event()

    def run():
        while not stop.wait(1.0 / rate_hz):
            position = emulator.state().position_enu_m
            monitor.observe(position)
            link.send_vision_position_estimate(position, (0.0, 0.0, 0.0))
    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()


def _failed(report):
    return [c.name for c in report.checks if not c.passed]


def test_cleared_when_everything_is_right():
    with rig() as (link, emulator):
        monitor = MocapMonitor()
        with mocap_publisher(link, emulator, 50.0, monitor):
            report = run_preflight(link, monitor, FAST)
        assert report.cleared, report.text()
        assert "CLEARED FOR FLIGHT" in report.text()
        assert emulator.state().vision_poses_received > 20
        assert [c.name for c in report.checks] == ["heartbeat", "mode", "battery", "mocap", "start_cell",
                                                   "estimator"]


@pytest.mark.parametrize("emulator_kwargs,mocap_rate_hz,failing", [
    ({"battery_model": "persistent", "initial_battery": 0.4}, 50.0, ["battery"]),
    ({"start_position_enu_m": (0.5, 0.0, 0.0)}, 50.0, ["start_cell"]),
    ({}, 10.0, ["mocap"]),
])
def test_refused_when_a_check_fails(emulator_kwargs, mocap_rate_hz, failing):
    with rig(**emulator_kwargs) as (link, emulator):
        monitor = MocapMonitor()
        with mocap_publisher(link, emulator, mocap_rate_hz, monitor):
            report = run_preflight(link, monitor, FAST)
        assert _failed(report) == failing, report.text()
        assert "NOT CLEARED: " + failing[0] in report.text()


def test_refused_when_armed_or_without_an_autopilot():
    with rig() as (link, emulator):
        link.connect(3.0)
        link.set_position_setpoint_enu((0.0, 0.0, 0.0))
        link.request_offboard()
        link.arm()
        assert link.wait_for(lambda t: t.armed, 2.0)
        report = run_preflight(link, None, FAST)
        assert "mode" in _failed(report) and "mocap" in _failed(report)
    silent = MavlinkLink(LinkConfig(url="udpin://127.0.0.1:0"))
    try:
        report = run_preflight(silent, None, PreflightConfig(heartbeat_timeout_s=0.3))
        assert _failed(report) == ["heartbeat"] and "no HEARTBEAT" in report.checks[0].detail
    finally:
        silent.close()


def test_command_line_exit_codes(tmp_path, capsys):
    with rig() as (link, emulator):
        port = link.local_address[1]
        link.close()  # free the port: the command opens its own link there
        emulator._transport.remote = ("127.0.0.1", port)
        args = ["--fcu-url", "udpin://127.0.0.1:%d" % port, "--no-mocap", "--sample-s", "0.5",
                "--heartbeat-timeout", "3"]
        assert main(args) == 1                                    # no motion capture: refused
        assert main(args + ["--allow-no-mocap", "--out", str(tmp_path / "r.json")]) == 0
        assert '"cleared": true' in (tmp_path / "r.json").read_text()
    assert main(["--no-mocap", "--min-battery", "2"]) == 2
    assert "min-battery must be in 0..1" in capsys.readouterr().err
