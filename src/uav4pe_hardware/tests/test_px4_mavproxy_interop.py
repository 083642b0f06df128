"""Interoperability with MAVProxy (in the development profile, requirements/development.in), driven headless through its command prompt on stdin:
it sees the PX4 heartbeat and names the modes, arms and disarms, fetches the parameters (its MAVLink FTP attempt is
NAKed at once, so it falls back to PARAM_REQUEST_LIST without waiting for a timeout) and sets an INT32 and a
REAL32 parameter. Every wait is on MAVProxy's output with a deadline."""
import os
import queue
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator


class MavProxy:
    """A MAVProxy process on a pipe: `send` types a command, `expect` waits for a line matching a pattern."""

    def __init__(self, port, workdir):
        env = dict(os.environ, HOME=str(workdir))
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "MAVProxy.mavproxy", "--master=udpin:127.0.0.1:%d" % port, "--no-state",
             "--default-modules=param,ftp,arm,mode,cmdlong", "--source-system=255"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1,
            cwd=str(workdir), env=env, start_new_session=True)
        self.lines = queue.Queue()
        self.seen = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.put(line.rstrip("\n"))

    def send(self, command):
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def expect(self, pattern, timeout_s=10.0, seen_too=False):
        """The first new line matching `pattern` (with `seen_too`, lines already read count as well)."""
        regex = re.compile(pattern)
        if seen_too:
            for line in self.seen:
                match = regex.search(line)
                if match:
                    return match
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=max(0.01, deadline - time.monotonic()))
            except queue.Empty:
                break
            self.seen.append(line)
            match = regex.search(line)
            if match:
                return match
        raise AssertionError("MAVProxy printed no %r within %.0f s; its last lines:\n%s"
                             % (pattern, timeout_s, "\n".join(self.seen[-15:])))

    def close(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()


@pytest.fixture
def mavproxy_and_emulator(tmp_path):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    emulator = Px4Emulator(EmulatorConfig(url="udp://127.0.0.1:0@127.0.0.1:%d" % port, speed=3.0))
    emulator.first_seen = {}
    for kind in ("FILE_TRANSFER_PROTOCOL", "PARAM_REQUEST_LIST"):       # when MAVProxy first asked for each
        def stamped(message, now, handler=emulator._dispatch[kind], kind=kind):
            emulator.first_seen.setdefault(kind, now)
            handler(message, now)
        emulator._dispatch[kind] = stamped
    emulator.start()
    mavproxy = MavProxy(port, tmp_path)
    try:
        yield mavproxy, emulator
    finally:
        mavproxy.close()
        emulator.stop()


def test_mavproxy_sees_px4_modes_arms_and_sets_parameters(mavproxy_and_emulator):
    mp, emulator = mavproxy_and_emulator
    mp.expect(r"Detected vehicle 1:1", 20.0)
    mp.expect(r"Mode LOITER")                               # PX4 AUTO.LOITER, named as MAVProxy names PX4 modes
    # MAVProxy 1.8.74's "mode NAME" hands pymavlink's PX4 mode tuple to set_mode(), which no pymavlink sends
    # ("required argument is not a float"), so modes are asked for with the command MAVProxy builds them from
    mp.send("long DO_SET_MODE 1 6 0")                       # OFFBOARD without setpoints: refused, and why
    mp.expect(r"Switching to Offboard is currently not available")
    mp.send("takeoff 2")                                    # MAV_CMD_NAV_TAKEOFF to 2 m AMSL (home is at 0 m)
    mp.expect(r"Mode TAKEOFF")
    mp.send("arm throttle")
    mp.expect(r"(?<!DIS)ARMED")
    mp.expect(r"Mode LOITER", 20.0)                         # take-off done: PX4 holds
    assert emulator.state().position_enu_m[2] > 1.1
    mp.send("long NAV_LAND")
    mp.expect(r"Mode LAND")
    mp.expect(r"AP: Disarmed by landing", 20.0, seen_too=True)   # landed, COM_DISARM_LAND
    assert not emulator.state().armed
    # on connecting MAVProxy asked for @PARAM/param.pck over FTP first; the NAK came at once, so its fallback to
    # PARAM_REQUEST_LIST followed on its next 1 s check (without an answer it waits about 4 s)
    first = emulator.first_seen
    assert first["PARAM_REQUEST_LIST"] - first["FILE_TRANSFER_PROTOCOL"] < 2.5
    mp.send("param fetch")
    count = int(mp.expect(r"Received (\d+) parameters", 10.0).group(1))
    assert count == len(emulator.params)
    assert _shown(mp, "COM_RC_IN_MODE", lambda value: value == "4") == "4"      # INT32 decoded byte-wise
    mp.send("param set COM_RC_IN_MODE 3")
    assert _shown(mp, "COM_RC_IN_MODE", lambda value: value == "3") == "3"      # MAVProxy saw PX4's answer
    assert emulator.params["COM_RC_IN_MODE"] == 3
    mp.send("param set COM_OF_LOSS_T 0.7")
    assert float(_shown(mp, "COM_OF_LOSS_T", lambda value: abs(float(value) - 0.7) < 1e-6)) == pytest.approx(0.7)
    assert emulator.params["COM_OF_LOSS_T"] == pytest.approx(0.7)


def _shown(mp, name, accept, timeout_s=5.0):
    """Ask MAVProxy for `name` until the value it shows is accepted (its cache follows PX4's PARAM_VALUE)."""
    deadline = time.monotonic() + timeout_s
    value = None
    while time.monotonic() < deadline:
        mp.send("param show %s" % name)
        # the value only: MAVProxy may print its prompt ("LAND>") right after it, with no space
        value = mp.expect(r"%s\s+([-+]?[0-9][0-9.eE+-]*)" % name).group(1)
        if accept(value):
            return value
    raise AssertionError("MAVProxy kept showing %s = %s" % (name, value))
