"""Shared by the PX4 emulator tests: an injected clock, a companion that builds the messages a MAVLink client sends
(packed and decoded again, as the emulator receives them), and a rig that drives the emulator core without
sockets."""
import math

from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator

NAN = math.nan


class FakeClock:
    def __init__(self, t: float = 100.0):
        self.t = t

    def __call__(self):
        return self.t


class Companion:
    """Builds the messages a companion computer or ground station sends."""

    def __init__(self, system: int = 1, component: int = 191):
        self.mav = mavlink2.MAVLink(None, srcSystem=system, srcComponent=component)

    def decoded(self, message):
        return self.mav.decode(bytearray(message.pack(self.mav)))

    def setpoint(self, z_up=1.0, x_north=0.0, y_east=0.0, yaw=0.0, mask=2552, frame=mavlink2.MAV_FRAME_LOCAL_NED):
        return self.decoded(mavlink2.MAVLink_set_position_target_local_ned_message(
            0, 1, 1, frame, mask, x_north, y_east, -z_up, 0, 0, 0, 0, 0, 0, yaw, 0))

    def command(self, command, *params, target=(1, 1)):
        params = tuple(params) + (0.0,) * (7 - len(params))
        return self.decoded(mavlink2.MAVLink_command_long_message(target[0], target[1], command, 0, *params))

    def command_int(self, command, frame, p1=NAN, p2=NAN, p3=NAN, p4=NAN, x=0, y=0, z=NAN, target=(1, 1)):
        return self.decoded(mavlink2.MAVLink_command_int_message(target[0], target[1], frame, command, 0, 0,
                                                                 p1, p2, p3, p4, x, y, z))


class Rig:
    """An emulator on a fake clock with a companion; `run` streams hover setpoints by default."""

    def __init__(self, **config):
        config.setdefault("url", "udpin://127.0.0.1:0")
        self.clock = FakeClock()
        self.emulator = Px4Emulator(EmulatorConfig(**config), clock=self.clock)
        self.companion = Companion()

    def send(self, message):
        self.emulator.handle(message, self.clock.t)

    def command(self, command, *params, **kwargs):
        self.send(self.companion.command(command, *params, **kwargs))
        return self.acks()[-1]

    def run(self, seconds, stream=True, dt=0.05, **setpoint):
        for _ in range(int(round(seconds / dt))):
            self.clock.t += dt
            if stream:
                self.send(self.companion.setpoint(**setpoint))
            self.emulator.advance(self.clock.t)

    def run_until(self, condition, timeout_s, stream=False, dt=0.05, what="condition"):
        """Step fake time until `condition()` holds; fails after `timeout_s` of emulated wall time."""
        elapsed = 0.0
        while not condition():
            if elapsed > timeout_s:
                raise AssertionError("not reached within %.1f s of emulated time: %s" % (timeout_s, what))
            self.run(dt, stream=stream, dt=dt)
            elapsed += dt

    def messages(self, kind=None, clear=False):
        out = [m for m in self.emulator.outbox if kind is None or m.get_type() == kind]
        if clear:
            self.emulator.outbox.clear()
        return out

    def acks(self):
        return [(m.command, m.result) for m in self.messages("COMMAND_ACK")]

    def texts(self):
        return [m.text for m in self.messages("STATUSTEXT")]

    def hover(self, height_m=1.0, seconds=3.0):
        """Stream a setpoint, switch to OFFBOARD, arm, fly to `height_m`."""
        self.run(0.2, z_up=height_m)
        assert self.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, 6)[1] == mavlink2.MAV_RESULT_ACCEPTED
        assert self.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1)[1] == mavlink2.MAV_RESULT_ACCEPTED
        self.run(seconds, z_up=height_m)
