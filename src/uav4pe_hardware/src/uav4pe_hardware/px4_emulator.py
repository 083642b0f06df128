"""A PX4-behaving vehicle on MAVLink 2, for emulation mode and for testing the autopilot link without PX4 SITL.

It talks like PX4 SITL's offboard/API link: binds UDP 127.0.0.1:14580 and sends to 127.0.0.1:14540 (then to
whoever talks to it), system 1 component 1, MAV_AUTOPILOT_PX4, PX4 `custom_mode` encoding. Any transport URL of
`uav4pe_hardware.mavlink_transport` works (a serial device or pty for the real-mode path, TCP). An optional
second link (`gcs_url`, e.g. PX4 SITL's GCS link udp://127.0.0.1:18570@127.0.0.1:14550) serves a ground station
such as QGroundControl at the same time; every message goes out on both links.

Behaviour modelled on PX4 (v1.14 era; parameter names are PX4's and can be read/set over MAVLink):

* streams HEARTBEAT 1 Hz, LOCAL_POSITION_NED 30 Hz, ATTITUDE 50 Hz (PX4: 100), EXTENDED_SYS_STATE 5 Hz,
  SYS_STATUS 5 Hz, BATTERY_STATUS 0.5 Hz, POSITION_TARGET_LOCAL_NED 10 Hz, HOME_POSITION 0.5 Hz,
  ESTIMATOR_STATUS 1 Hz, GLOBAL_POSITION_INT 5 Hz (rates changeable with MAV_CMD_SET_MESSAGE_INTERVAL);
* answers every COMMAND_LONG/COMMAND_INT with COMMAND_ACK, and explains refusals with STATUSTEXT first;
* OFFBOARD only with a setpoint stream faster than 2 Hz that has run for more than 1 s; in OFFBOARD a stream gap
  longer than COM_OF_LOSS_T switches to AUTO.LOITER (hold) and, after COM_FAIL_ACT_T more, to AUTO.LAND;
* arming is DENIED below BAT_LOW_THR or in OFFBOARD without a stream; disarming in the air is DENIED unless forced
  (21196); automatic disarm COM_DISARM_LAND after touchdown and COM_DISARM_PRFLT after an arm without take-off;
* MAV_CMD_NAV_LAND / AUTO.LAND (descend at MPC_LAND_SPEED), MAV_CMD_NAV_TAKEOFF / AUTO.TAKEOFF, AUTO.LOITER,
  AUTO.RTL; manual modes are refused (no RC);
* the battery of PX4 SITL's battery simulator (`battery_model='px4_sitl'`: full while disarmed, linear drain over
  SIM_BAT_DRAIN s while armed, floor SIM_BAT_MIN_PCT) or a battery that keeps its charge between flights
  (`'persistent'`), voltage BAT1_N_CELLS x (BAT1_V_EMPTY..BAT1_V_CHARGED);
* PARAM_REQUEST_LIST/READ/SET, MISSION_REQUEST_LIST (an empty mission), AUTOPILOT_VERSION, TIMESYNC and PING,
  which is what QGroundControl, MAVProxy and MAVSDK need to connect.

Time: physics (dynamics, battery, disarm delays, failsafe hold) runs `speed` times faster than the wall clock;
protocol timing (stream rates, the setpoint-stream rules, COM_OF_LOSS_T) stays on the wall clock, because the
companion streams in wall time. The clock and the random generator are injected; same seed, same noise.

Command line: `uav4pe-px4-emulator --help`.
"""
import argparse
import math
import select
import signal
import sys
import threading
import time
from dataclasses import dataclass, field, fields
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np
from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_environments import frames
from uav4pe_hardware import px4_modes
from uav4pe_hardware.mavlink_transport import MavlinkCodec, open_transport, parse_url

DEFAULT_URL = "udp://127.0.0.1:14580@127.0.0.1:14540"

# PX4 parameters the emulator uses: name -> (default, MAV_PARAM_TYPE); REAL32 = 9, INT32 = 6
PX4_PARAMETERS: Dict[str, Tuple[float, int]] = {
    "COM_OF_LOSS_T": (1.0, 9),      # s, offboard setpoint loss timeout
    "COM_FAIL_ACT_T": (5.0, 9),     # s, hold before the failsafe action
    "COM_DISARM_LAND": (2.0, 9),    # s, auto-disarm after landing (< 0 disables)
    "COM_DISARM_PRFLT": (10.0, 9),  # s, auto-disarm after arming without take-off (< 0 disables)
    "COM_LOW_BAT_ACT": (0, 6),      # 0 warning, 2 land at critical, 3 land at critical (RTL if low)
    "COM_RC_IN_MODE": (4, 6),       # 4: no RC (offboard with a companion)
    "BAT_LOW_THR": (0.15, 9),
    "BAT_CRIT_THR": (0.07, 9),
    "BAT_EMERGEN_THR": (0.05, 9),
    "BAT1_N_CELLS": (3, 6),
    "BAT1_V_EMPTY": (3.5, 9),
    "BAT1_V_CHARGED": (4.05, 9),
    "BAT1_CAPACITY": (4000.0, 9),
    "SIM_BAT_DRAIN": (60.0, 9),     # s to drain from full while armed (PX4 SITL)
    "SIM_BAT_MIN_PCT": (50.0, 9),   # % floor of the simulated battery (PX4 SITL)
    "MPC_LAND_SPEED": (0.7, 9),
    "MPC_TKO_SPEED": (1.5, 9),
    "MPC_XY_VEL_MAX": (2.5, 9),
    "MIS_TAKEOFF_ALT": (2.5, 9),
    "RTL_RETURN_ALT": (1.2, 9),
    "NAV_DLL_ACT": (0, 6),
    "EKF2_EV_CTRL": (15, 6),
    "SYS_AUTOSTART": (4001, 6),
    "MAV_SYS_ID": (1, 6),
}

DEFAULT_RATES_HZ: Dict[str, float] = {
    "HEARTBEAT": 1.0, "LOCAL_POSITION_NED": 30.0, "ATTITUDE": 50.0, "EXTENDED_SYS_STATE": 5.0,
    "SYS_STATUS": 5.0, "BATTERY_STATUS": 0.5, "POSITION_TARGET_LOCAL_NED": 10.0, "HOME_POSITION": 0.5,
    "ESTIMATOR_STATUS": 1.0, "GLOBAL_POSITION_INT": 5.0,
}
_MESSAGE_IDS = {name: getattr(mavlink2, "MAVLINK_MSG_ID_" + name) for name in DEFAULT_RATES_HZ}
_MESSAGE_NAMES = {msg_id: name for name, msg_id in _MESSAGE_IDS.items()}

LANDED_UNDEFINED, LANDED_ON_GROUND, LANDED_IN_AIR, LANDED_TAKEOFF, LANDED_LANDING = range(5)
_TAKEOFF_HEIGHT_M = 0.2     # above this the vehicle counts as flying (the uavasr emulator's threshold)
_GROUND_HEIGHT_M = 0.05
_STREAM_MIN_RATE_HZ = 2.0
_STREAM_MIN_DURATION_S = 1.0
_SENSORS = (mavlink2.MAV_SYS_STATUS_SENSOR_3D_GYRO | mavlink2.MAV_SYS_STATUS_SENSOR_3D_ACCEL
            | mavlink2.MAV_SYS_STATUS_SENSOR_3D_MAG | mavlink2.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
            | mavlink2.MAV_SYS_STATUS_SENSOR_BATTERY | mavlink2.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS)
_ESTIMATOR_GOOD = (mavlink2.ESTIMATOR_ATTITUDE | mavlink2.ESTIMATOR_VELOCITY_HORIZ
                   | mavlink2.ESTIMATOR_VELOCITY_VERT | mavlink2.ESTIMATOR_POS_HORIZ_REL
                   | mavlink2.ESTIMATOR_POS_VERT_ABS | mavlink2.ESTIMATOR_PRED_POS_HORIZ_REL)


@dataclass
class EmulatorConfig:
    """Settings of the emulator (the command-line flags map one to one)."""
    url: str = DEFAULT_URL
    gcs_url: str = ""                       # optional second link for a ground station (PX4 SITL: 18570 -> 14550)
    system_id: int = 1
    component_id: int = 1
    speed: float = 1.0                      # physics time per wall time
    physics_rate_hz: float = 100.0          # wall-clock ticks; physics substeps are at most 0.02 s
    battery_model: str = "px4_sitl"         # 'px4_sitl' or 'persistent'
    initial_battery: float = 1.0            # 0..1
    position_noise_std_m: float = 0.0
    wind_gust_std_mps: float = 0.0
    wind_gust_tau_s: float = 2.0
    seed: int = 0
    start_position_enu_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    home_lat_deg: float = -27.47768         # QUT O134 arena (the original's default world)
    home_lon_deg: float = 153.02849
    home_alt_m: float = 0.0
    params: Dict[str, float] = field(default_factory=dict)
    rates_hz: Dict[str, float] = field(default_factory=dict)

    def __post_init__(self):
        parse_url(self.url)
        if self.gcs_url:
            parse_url(self.gcs_url)
        if not self.speed > 0:
            raise ValueError("EmulatorConfig.speed must be > 0, got %r" % self.speed)
        if not self.physics_rate_hz > 0:
            raise ValueError("EmulatorConfig.physics_rate_hz must be > 0, got %r" % self.physics_rate_hz)
        if self.battery_model not in ("px4_sitl", "persistent"):
            raise ValueError("EmulatorConfig.battery_model must be 'px4_sitl' or 'persistent', got %r"
                             % self.battery_model)
        if not 0.0 <= self.initial_battery <= 1.0:
            raise ValueError("EmulatorConfig.initial_battery must be in 0..1, got %r" % self.initial_battery)
        if self.position_noise_std_m < 0 or self.wind_gust_std_mps < 0 or not self.wind_gust_tau_s > 0:
            raise ValueError("EmulatorConfig: noise and gust deviations must be >= 0 and wind_gust_tau_s > 0")
        for name in self.params:
            if name not in PX4_PARAMETERS:
                raise ValueError("EmulatorConfig.params: unknown PX4 parameter %r (known: %s)"
                                 % (name, ", ".join(sorted(PX4_PARAMETERS))))
        for name, rate in self.rates_hz.items():
            if name not in DEFAULT_RATES_HZ or rate < 0:
                raise ValueError("EmulatorConfig.rates_hz: %r=%r (streams: %s; rate >= 0)"
                                 % (name, rate, ", ".join(sorted(DEFAULT_RATES_HZ))))


@dataclass(frozen=True)
class EmulatorState:
    """A snapshot of the emulated vehicle (truth, not the noisy telemetry), for tests and the benchmark."""
    time_s: float
    armed: bool
    mode: str
    landed_state: int
    in_air: bool
    position_enu_m: Tuple[float, float, float]
    velocity_enu_mps: Tuple[float, float, float]
    yaw_enu_rad: float
    battery_remaining: float
    setpoints_received: int
    offboard_stream_ok: bool
    vision_poses_received: int
    bad_frames: int
    failsafe: str


class Px4Emulator:
    """The emulated vehicle: `handle(message, now)` and `advance(now)` are the I/O-free core; `start()` runs it on a
    transport in a thread, `run()` in the calling thread."""

    def __init__(self, config: EmulatorConfig = None, clock: Callable[[], float] = time.monotonic,
                 dynamics=None, transport=None, log: Callable[[str], None] = None):
        self.config = config or EmulatorConfig()
        self._clock = clock
        self._log = log or (lambda message: None)
        self._rng = np.random.default_rng(self.config.seed)
        self.params: Dict[str, float] = {name: value for name, (value, _) in PX4_PARAMETERS.items()}
        self.params.update(self.config.params)
        self.params["MAV_SYS_ID"] = self.config.system_id
        self.dynamics = dynamics if dynamics is not None else make_dynamics(self.config.start_position_enu_m)
        self.rates_hz = dict(DEFAULT_RATES_HZ)
        self.rates_hz.update(self.config.rates_hz)
        self._transport = transport
        self._codec: Optional[MavlinkCodec] = None
        self._gcs_codec: Optional[MavlinkCodec] = None
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._thread: Optional[threading.Thread] = None
        self.outbox: List = []              # messages produced by the core, flushed by the I/O loop
        self.mute_tx = False                # fault injection: stop sending (one-way link loss)
        self.mute_rx = False                # fault injection: ignore everything received
        now = clock()
        self._boot_wall_s = now
        self._last_advance_wall_s = now
        self.sim_time_s = 0.0
        self._next_stream_s: Dict[str, float] = {name: now for name in self.rates_hz}
        # vehicle state
        self.armed = False
        self.main_mode, self.sub_mode = px4_modes.MODES["AUTO.LOITER"]
        self.in_air = False
        self._armed_sim_s = 0.0
        self._touchdown_sim_s: Optional[float] = None
        self._hold_enu = tuple(self.dynamics.position_enu_m)
        self._hold_yaw = 0.0
        self._takeoff_alt_m = self.params["MIS_TAKEOFF_ALT"]
        self._rtl_phase = ""
        self._failsafe = ""
        self._failsafe_sim_s = 0.0
        self.battery = float(self.config.initial_battery)
        self._battery_warned = 0
        # offboard stream
        self._setpoint: Optional[Tuple[str, Tuple[float, float, float], Optional[float]]] = None
        self._stream_start_s: Optional[float] = None
        self._last_setpoint_s: Optional[float] = None
        self.setpoints_received = 0
        self.vision_poses_received = 0
        self.last_vision_enu: Optional[Tuple[float, float, float]] = None
        self._gust = np.zeros(3)
        self._params_sent_index = None

    # ------------------------------------------------------------------ public
    def state(self) -> EmulatorState:
        with self._lock:
            return EmulatorState(
                time_s=self.sim_time_s, armed=self.armed, mode=self.mode, landed_state=self.landed_state(),
                in_air=self.in_air, position_enu_m=tuple(self.dynamics.position_enu_m),
                velocity_enu_mps=tuple(self.dynamics.velocity_enu_mps), yaw_enu_rad=self.dynamics.yaw_enu_rad,
                battery_remaining=self.battery, setpoints_received=self.setpoints_received,
                offboard_stream_ok=self._stream_ok(self._clock()),
                vision_poses_received=self.vision_poses_received,
                bad_frames=sum(c.bad_frames for c in self._codecs()), failsafe=self._failsafe)

    @property
    def mode(self) -> str:
        return px4_modes.mode_name(self.main_mode, self.sub_mode)

    @property
    def local_address(self):
        self._ensure_transport()
        return getattr(self._transport, "local_address", None)

    def set_battery(self, remaining: float) -> None:
        with self._lock:
            self.battery = float(min(1.0, max(0.0, remaining)))

    def start(self) -> "Px4Emulator":
        """Run the I/O loop on a daemon thread."""
        self._ensure_transport()
        self._stop.clear()
        self._thread = threading.Thread(target=self.run, name="px4-emulator", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        if self._transport is not None:
            self._transport.close()
            self._transport = None
        if self._gcs_codec is not None:
            self._gcs_codec.transport.close()
            self._gcs_codec = None

    def run(self) -> None:
        """The I/O loop: receive and handle, advance the physics and the streams, send; until stop()."""
        self._ensure_transport()
        period = 1.0 / self.config.physics_rate_hz
        while not self._stop.is_set():
            now = self._clock()
            self.advance(now)
            self._flush()
            wake = min(self._last_advance_wall_s + period, min(self._next_stream_s.values()))
            try:
                codecs = self._codecs()
                readable, _, _ = select.select([c.transport.fileno() for c in codecs], [], [],
                                               max(0.0, wake - self._clock()))
                for codec in codecs:
                    if codec.transport.fileno() in readable:
                        messages = codec.receive()
                        now = self._clock()
                        for message in messages:
                            self.handle(message, now)
                if readable:
                    self._flush()
            except (ConnectionError, OSError) as exc:
                if self._stop.is_set():
                    break
                self._log("px4 emulator I/O error: %s" % exc)
                time.sleep(0.05)

    def _ensure_transport(self) -> None:
        if self._transport is None:
            self._transport = open_transport(self.config.url)
        if self._codec is None or self._codec.transport is not self._transport:
            self._codec = MavlinkCodec(self._transport, self.config.system_id, self.config.component_id)
        if self.config.gcs_url and self._gcs_codec is None:
            self._gcs_codec = MavlinkCodec(open_transport(self.config.gcs_url), self.config.system_id,
                                           self.config.component_id)

    def _codecs(self) -> List[MavlinkCodec]:
        return [c for c in (self._codec, self._gcs_codec) if c is not None]

    def _flush(self) -> None:
        with self._lock:
            out, self.outbox = self.outbox, []
        if self.mute_tx:
            return
        for codec in self._codecs():
            for message in out:
                codec.send(message)

    def _emit(self, message) -> None:
        self.outbox.append(message)

    def _statustext(self, severity: int, text: str) -> None:
        self._log("STATUSTEXT: %s" % text)
        self._emit(mavlink2.MAVLink_statustext_message(severity, text.encode()[:50]))  # the field holds 50 bytes

    # ------------------------------------------------------------------ incoming
    def handle(self, message, now: float) -> None:
        """React to one received MAVLink message."""
        if self.mute_rx:
            return
        kind = message.get_type()
        handler = getattr(self, "_on_" + kind.lower(), None)
        if handler is None:
            return
        target = getattr(message, "target_system", None)
        if target not in (None, 0, self.config.system_id):
            return
        with self._lock:
            handler(message, now)

    def _on_set_position_target_local_ned(self, m, now: float) -> None:
        mask = m.type_mask
        yaw = None if mask & 1024 else frames.yaw_ned_to_enu(m.yaw)
        if m.coordinate_frame not in (mavlink2.MAV_FRAME_LOCAL_NED, mavlink2.MAV_FRAME_BODY_NED):
            return  # PX4 ignores the frames it does not support
        if not mask & 7:
            setpoint = ("position", frames.ned_to_enu(m.x, m.y, m.z), yaw)
        elif not mask & 56:
            vx, vy, vz = m.vx, m.vy, m.vz
            if m.coordinate_frame == mavlink2.MAV_FRAME_BODY_NED:
                yaw_ned = frames.yaw_enu_to_ned(self.dynamics.yaw_enu_rad)
                vx, vy = (vx * math.cos(yaw_ned) - vy * math.sin(yaw_ned),
                          vx * math.sin(yaw_ned) + vy * math.cos(yaw_ned))
            setpoint = ("velocity", frames.ned_to_enu(vx, vy, vz), yaw)
        else:
            return
        if any(not math.isfinite(v) for v in setpoint[1]):
            return
        if self._last_setpoint_s is None or now - self._last_setpoint_s > 1.0 / _STREAM_MIN_RATE_HZ:
            self._stream_start_s = now
        self._last_setpoint_s = now
        self._setpoint = setpoint
        self.setpoints_received += 1

    def _on_vision_position_estimate(self, m, now: float) -> None:
        self.vision_poses_received += 1
        self.last_vision_enu = frames.ned_to_enu(m.x, m.y, m.z)

    def _on_command_long(self, m, now: float) -> None:
        params = (m.param1, m.param2, m.param3, m.param4, m.param5, m.param6, m.param7)
        self._command(m.command, params, m.get_srcSystem(), m.get_srcComponent(), now)

    def _on_command_int(self, m, now: float) -> None:
        params = (m.param1, m.param2, m.param3, m.param4, m.x / 1e7, m.y / 1e7, m.z)
        self._command(m.command, params, m.get_srcSystem(), m.get_srcComponent(), now)

    def _on_set_mode(self, m, now: float) -> None:
        main_mode, sub_mode = px4_modes.decode_custom_mode(m.custom_mode)
        result = self._set_mode(main_mode, sub_mode, now)
        self._ack(mavlink2.MAV_CMD_DO_SET_MODE, result, m.get_srcSystem(), m.get_srcComponent())

    def _on_param_request_list(self, m, now: float) -> None:
        for index, name in enumerate(sorted(self.params)):
            self._emit(self._param_value(name, index))

    def _on_param_request_read(self, m, now: float) -> None:
        names = sorted(self.params)
        name = _text(m.param_id)
        if m.param_index >= 0:
            if m.param_index < len(names):
                self._emit(self._param_value(names[m.param_index], m.param_index))
        elif name in self.params:
            self._emit(self._param_value(name, names.index(name)))

    def _on_param_set(self, m, now: float) -> None:
        name = _text(m.param_id)
        if name not in self.params:
            self._statustext(mavlink2.MAV_SEVERITY_WARNING, "Parameter %s not found" % name)
            return
        value = float(m.param_value)
        if PX4_PARAMETERS[name][1] == 6:
            value = int(round(value))
        self.params[name] = value
        self._emit(self._param_value(name, sorted(self.params).index(name)))

    def _on_mission_request_list(self, m, now: float) -> None:
        self._emit(mavlink2.MAVLink_mission_count_message(m.get_srcSystem(), m.get_srcComponent(), 0,
                                                          getattr(m, "mission_type", 0)))

    def _on_mission_clear_all(self, m, now: float) -> None:
        self._emit(mavlink2.MAVLink_mission_ack_message(m.get_srcSystem(), m.get_srcComponent(),
                                                        mavlink2.MAV_MISSION_ACCEPTED,
                                                        getattr(m, "mission_type", 0)))

    def _on_mission_count(self, m, now: float) -> None:
        result = mavlink2.MAV_MISSION_ACCEPTED if m.count == 0 else mavlink2.MAV_MISSION_UNSUPPORTED
        self._emit(mavlink2.MAVLink_mission_ack_message(m.get_srcSystem(), m.get_srcComponent(), result,
                                                        getattr(m, "mission_type", 0)))

    def _on_timesync(self, m, now: float) -> None:
        if m.tc1 == 0:
            self._emit(mavlink2.MAVLink_timesync_message(int((now - self._boot_wall_s) * 1e9), m.ts1))

    def _on_ping(self, m, now: float) -> None:
        if m.target_system == 0:
            self._emit(mavlink2.MAVLink_ping_message(m.time_usec, m.seq, m.get_srcSystem(), m.get_srcComponent()))

    # ------------------------------------------------------------------ commands
    def _ack(self, command: int, result: int, system: int, component: int) -> None:
        self._emit(mavlink2.MAVLink_command_ack_message(command, result, 0, 0, system, component))

    def _command(self, command: int, p, system: int, component: int, now: float) -> None:
        c = mavlink2
        if command == c.MAV_CMD_COMPONENT_ARM_DISARM:
            result = self._arm(now) if p[0] >= 0.5 else self._disarm(force=int(p[1]) == 21196,
                                                                      reason="Disarmed by external command")
        elif command == c.MAV_CMD_DO_SET_MODE:
            if not int(p[0]) & px4_modes.FLAG_CUSTOM_MODE_ENABLED:
                result = c.MAV_RESULT_UNSUPPORTED
            else:
                result = self._set_mode(int(p[1]), int(p[2]), now)
        elif command == c.MAV_CMD_NAV_LAND:
            result = self._set_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LAND, now)
        elif command == c.MAV_CMD_NAV_TAKEOFF:
            if math.isfinite(p[6]) and p[6] > _TAKEOFF_HEIGHT_M:
                self._takeoff_alt_m = p[6] - self.config.home_alt_m
            else:
                self._takeoff_alt_m = self.params["MIS_TAKEOFF_ALT"]
            result = self._set_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_TAKEOFF, now)
        elif command == c.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            result = self._set_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_RTL, now)
        elif command == c.MAV_CMD_SET_MESSAGE_INTERVAL:
            name = _MESSAGE_NAMES.get(int(p[0]))
            if name is None:
                result = c.MAV_RESULT_UNSUPPORTED
            else:
                interval_us = p[1]
                self.rates_hz[name] = (DEFAULT_RATES_HZ[name] if interval_us == 0 else
                                       0.0 if interval_us < 0 else 1e6 / interval_us)
                self._next_stream_s[name] = now
                result = c.MAV_RESULT_ACCEPTED
        elif command == c.MAV_CMD_REQUEST_MESSAGE:
            result = self._send_requested(int(p[0]), now)
        elif command == c.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            result = self._send_requested(c.MAVLINK_MSG_ID_AUTOPILOT_VERSION, now)
        elif command == c.MAV_CMD_GET_HOME_POSITION:
            result = self._send_requested(c.MAVLINK_MSG_ID_HOME_POSITION, now)
        else:
            result = c.MAV_RESULT_UNSUPPORTED
        self._ack(command, result, system, component)

    def _send_requested(self, msg_id: int, now: float) -> int:
        if msg_id == mavlink2.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            self._emit(self._autopilot_version())
        elif msg_id in _MESSAGE_NAMES:
            self._emit(self._stream_message(_MESSAGE_NAMES[msg_id], now))
        else:
            return mavlink2.MAV_RESULT_UNSUPPORTED
        return mavlink2.MAV_RESULT_ACCEPTED

    def _stream_ok(self, now: float) -> bool:
        """PX4's offboard proof of life: setpoints above 2 Hz for more than 1 s, the last one recent."""
        if self._last_setpoint_s is None:
            return False
        return (now - self._last_setpoint_s <= 1.0 / _STREAM_MIN_RATE_HZ
                and self._last_setpoint_s - self._stream_start_s > _STREAM_MIN_DURATION_S)

    def _arm(self, now: float) -> int:
        if self.armed:
            return mavlink2.MAV_RESULT_ACCEPTED
        if self.battery < self.params["BAT_LOW_THR"]:
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL, "Arming denied: low battery (%d%%)"
                             % round(100 * self.battery))
            return mavlink2.MAV_RESULT_DENIED
        if self.main_mode == px4_modes.MAIN_OFFBOARD and not self._stream_ok(now):
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL, "Arming denied: offboard signal lost")
            return mavlink2.MAV_RESULT_DENIED
        if self.mode in ("AUTO.LAND", "AUTO.RTL"):
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL, "Arming denied: not in a takeoff-capable mode")
            return mavlink2.MAV_RESULT_DENIED
        self.armed = True
        self._armed_sim_s = self.sim_time_s
        self._touchdown_sim_s = None
        self._failsafe = ""
        self._set_hold_here()
        self._statustext(mavlink2.MAV_SEVERITY_INFO, "Armed by external command")
        return mavlink2.MAV_RESULT_ACCEPTED

    def _disarm(self, force: bool, reason: str) -> int:
        if not self.armed:
            return mavlink2.MAV_RESULT_ACCEPTED
        if self.in_air and not force:
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL, "Disarming denied: not landed")
            return mavlink2.MAV_RESULT_DENIED
        self.armed = False
        self._failsafe = ""
        if self.config.battery_model == "px4_sitl":
            self.battery = 1.0  # PX4 SITL's battery simulator refills while disarmed
        self._statustext(mavlink2.MAV_SEVERITY_INFO, reason)
        return mavlink2.MAV_RESULT_ACCEPTED

    def _set_mode(self, main_mode: int, sub_mode: int, now: float) -> int:
        name = px4_modes.mode_name(main_mode, sub_mode)
        if name.startswith("UNKNOWN") or name in ("AUTO.MISSION", "AUTO.READY"):
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL, "Switching to %s is currently not available" % name)
            return mavlink2.MAV_RESULT_TEMPORARILY_REJECTED
        if main_mode in (px4_modes.MAIN_MANUAL, px4_modes.MAIN_ALTCTL, px4_modes.MAIN_POSCTL,
                         px4_modes.MAIN_ACRO, px4_modes.MAIN_STABILIZED, px4_modes.MAIN_RATTITUDE):
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL,
                             "Mode %s not available: no manual control" % name)
            return mavlink2.MAV_RESULT_TEMPORARILY_REJECTED
        if main_mode == px4_modes.MAIN_OFFBOARD and not self._stream_ok(now):
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL, "Switching to Offboard is currently not available")
            return mavlink2.MAV_RESULT_TEMPORARILY_REJECTED
        if name == self.mode:
            return mavlink2.MAV_RESULT_ACCEPTED
        self.main_mode, self.sub_mode = main_mode, sub_mode
        self._failsafe = "" if name not in ("AUTO.LOITER", "AUTO.LAND") else self._failsafe
        self._set_hold_here()
        if name == "AUTO.RTL":
            self._rtl_phase = "return"
        self._log("mode %s" % name)
        return mavlink2.MAV_RESULT_ACCEPTED

    def _set_hold_here(self) -> None:
        x, y, z = self.dynamics.position_enu_m
        self._hold_enu = (x, y, z)
        self._hold_yaw = self.dynamics.yaw_enu_rad

    # ------------------------------------------------------------------ time
    def advance(self, now: float) -> None:
        """Advance physics to wall time `now` (times `speed`), run the PX4 rules, queue the due streams."""
        with self._lock:
            wall_dt = max(0.0, now - self._last_advance_wall_s)
            self._last_advance_wall_s = now
            sim_dt = wall_dt * self.config.speed
            steps = max(1, int(math.ceil(sim_dt / 0.02))) if sim_dt > 0 else 0
            for _ in range(steps):
                self._physics_step(sim_dt / steps, now)
            self._offboard_rules(now)
            for name, rate in self.rates_hz.items():
                if rate <= 0 or now < self._next_stream_s[name]:
                    continue
                self._emit(self._stream_message(name, now))
                period = 1.0 / rate
                self._next_stream_s[name] = max(self._next_stream_s[name] + period, now - period)
            for name, rate in self.rates_hz.items():
                if rate <= 0:
                    self._next_stream_s[name] = now + 1.0

    def _offboard_rules(self, now: float) -> None:
        if not self.armed or self.main_mode != px4_modes.MAIN_OFFBOARD:
            return
        if self._last_setpoint_s is None or now - self._last_setpoint_s > self.params["COM_OF_LOSS_T"]:
            self.main_mode, self.sub_mode = px4_modes.MODES["AUTO.LOITER"]
            self._set_hold_here()
            self._failsafe = "offboard_loss"
            self._failsafe_sim_s = self.sim_time_s
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL, "Failsafe: offboard signal lost, holding")

    def _physics_step(self, dt: float, now: float) -> None:
        self.sim_time_s += dt
        self._control()
        if self.config.wind_gust_std_mps > 0 and self.armed and self.in_air:
            # Ornstein-Uhlenbeck gust velocity, applied as a position disturbance
            tau = self.config.wind_gust_tau_s
            sigma = self.config.wind_gust_std_mps
            self._gust += (-self._gust / tau) * dt + sigma * math.sqrt(2 * dt / tau) * self._rng.standard_normal(3)
            self._gust[2] *= 0.3
            self.dynamics.disturb_position(self._gust * dt)
        self.dynamics.step(dt)
        self._battery_step(dt)
        self._landing_rules()

    def _control(self) -> None:
        d = self.dynamics
        if not self.armed:
            d.set_armed(False)
            return
        d.set_armed(True)
        mode = self.mode
        x, y, z = d.position_enu_m
        if mode == "OFFBOARD" and self._setpoint is not None:
            kind, vector, yaw = self._setpoint
            yaw = d.yaw_enu_rad if yaw is None else yaw
            if kind == "position":
                d.set_position_setpoint(vector, yaw)
            else:
                d.set_velocity_setpoint(vector, yaw)
        elif mode == "AUTO.TAKEOFF":
            target = (self._hold_enu[0], self._hold_enu[1], self._takeoff_alt_m)
            d.set_position_setpoint(target, self._hold_yaw)
            if abs(z - self._takeoff_alt_m) < 0.1:
                self.main_mode, self.sub_mode = px4_modes.MODES["AUTO.LOITER"]
                self._set_hold_here()
        elif mode == "AUTO.LAND" or (mode == "AUTO.RTL" and self._rtl_phase == "land"):
            k = 1.0
            d.set_velocity_setpoint((k * (self._hold_enu[0] - x), k * (self._hold_enu[1] - y),
                                     -self.params["MPC_LAND_SPEED"]), self._hold_yaw)
        elif mode == "AUTO.RTL":
            alt = max(z, self.params["RTL_RETURN_ALT"])
            d.set_position_setpoint((0.0, 0.0, alt), self._hold_yaw)
            if math.hypot(x, y) < 0.1:
                self._rtl_phase = "land"
                self._hold_enu = (0.0, 0.0, z)
        else:  # AUTO.LOITER, or OFFBOARD without a setpoint yet
            d.set_position_setpoint(self._hold_enu, self._hold_yaw)
        if self._failsafe == "offboard_loss" and self.sim_time_s - self._failsafe_sim_s >= self.params[
                "COM_FAIL_ACT_T"] and mode == "AUTO.LOITER":
            self.main_mode, self.sub_mode = px4_modes.MODES["AUTO.LAND"]
            self._set_hold_here()
            self._failsafe = "offboard_loss_land"
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL, "Failsafe: landing")

    def _battery_step(self, dt: float) -> None:
        if self.armed:
            drain_s = max(1e-3, self.params["SIM_BAT_DRAIN"])
            floor = self.params["SIM_BAT_MIN_PCT"] / 100.0 if self.config.battery_model == "px4_sitl" else 0.0
            if self.battery > floor:
                self.battery = max(floor, self.battery - dt / drain_s)
        level = (3 if self.battery < self.params["BAT_EMERGEN_THR"] else
                 2 if self.battery < self.params["BAT_CRIT_THR"] else
                 1 if self.battery < self.params["BAT_LOW_THR"] else 0)
        if level > self._battery_warned:
            texts = {1: "Low battery level! Return advised", 2: "Critical battery level! Land now",
                     3: "Dangerous battery level! Landing"}
            self._statustext(mavlink2.MAV_SEVERITY_CRITICAL if level > 1 else mavlink2.MAV_SEVERITY_WARNING,
                             texts[level])
            action = int(self.params["COM_LOW_BAT_ACT"])
            if self.armed and self.in_air and level >= 2 and action in (2, 3) and self.mode != "AUTO.LAND":
                self.main_mode, self.sub_mode = px4_modes.MODES["AUTO.LAND"]
                self._set_hold_here()
                self._failsafe = "battery"
        self._battery_warned = level if level > self._battery_warned or level == 0 else self._battery_warned

    def _landing_rules(self) -> None:
        z = self.dynamics.position_enu_m[2]
        vz = self.dynamics.velocity_enu_mps[2]
        if not self.in_air:
            if self.armed and z > _TAKEOFF_HEIGHT_M:
                self.in_air = True
                self._touchdown_sim_s = None
            elif self.armed:
                prflt = self.params["COM_DISARM_PRFLT"]
                since_arm = self.sim_time_s - self._armed_sim_s
                landed_for = (self.sim_time_s - self._touchdown_sim_s) if self._touchdown_sim_s is not None else None
                land_delay = self.params["COM_DISARM_LAND"]
                if landed_for is not None and land_delay >= 0 and landed_for >= land_delay:
                    self._disarm(force=True, reason="Disarmed by landing")
                elif landed_for is None and prflt >= 0 and since_arm >= prflt:
                    self._disarm(force=True, reason="Disarmed by auto preflight disarming")
        elif z <= _GROUND_HEIGHT_M and abs(vz) < 0.3:
            self.in_air = False
            self._touchdown_sim_s = self.sim_time_s
            self._statustext(mavlink2.MAV_SEVERITY_INFO, "Landing detected")

    def landed_state(self) -> int:
        if not self.in_air:
            if self.armed and self.mode in ("AUTO.TAKEOFF",) or (self.armed and self.dynamics.position_enu_m[2]
                                                                 > _GROUND_HEIGHT_M):
                return LANDED_TAKEOFF
            return LANDED_ON_GROUND
        if self.mode == "AUTO.LAND" or (self.mode == "AUTO.RTL" and self._rtl_phase == "land"):
            return LANDED_LANDING
        return LANDED_IN_AIR

    # ------------------------------------------------------------------ outgoing
    def _boot_ms(self, now: float) -> int:
        return int((now - self._boot_wall_s) * 1000) & 0xFFFFFFFF

    def _voltage_v(self) -> float:
        empty, full = self.params["BAT1_V_EMPTY"], self.params["BAT1_V_CHARGED"]
        return self.params["BAT1_N_CELLS"] * (empty + (full - empty) * self.battery)

    def _stream_message(self, name: str, now: float):
        c = mavlink2
        d = self.dynamics
        if name == "HEARTBEAT":
            base = px4_modes.FLAG_CUSTOM_MODE_ENABLED | px4_modes.FLAG_AUTO_ENABLED | px4_modes.FLAG_GUIDED_ENABLED \
                | px4_modes.FLAG_STABILIZE_ENABLED
            if self.armed:
                base |= px4_modes.FLAG_SAFETY_ARMED
            status = (c.MAV_STATE_CRITICAL if self._failsafe else
                      c.MAV_STATE_ACTIVE if self.armed else c.MAV_STATE_STANDBY)
            return c.MAVLink_heartbeat_message(c.MAV_TYPE_QUADROTOR, c.MAV_AUTOPILOT_PX4, base,
                                               px4_modes.encode_custom_mode(self.main_mode, self.sub_mode),
                                               status, 3)
        if name == "LOCAL_POSITION_NED":
            position = np.array(d.position_enu_m, dtype=float)
            if self.config.position_noise_std_m > 0:
                position = position + self._rng.normal(0.0, self.config.position_noise_std_m, 3)
            x, y, z = frames.enu_to_ned(*position)
            vx, vy, vz = frames.enu_to_ned(*d.velocity_enu_mps)
            return c.MAVLink_local_position_ned_message(self._boot_ms(now), x, y, z, vx, vy, vz)
        if name == "ATTITUDE":
            roll, pitch, yaw = frames.euler_flu_enu_to_frd_ned(*self._attitude_rpy_enu())
            return c.MAVLink_attitude_message(self._boot_ms(now), roll, pitch, yaw, 0.0, 0.0, 0.0)
        if name == "EXTENDED_SYS_STATE":
            return c.MAVLink_extended_sys_state_message(c.MAV_VTOL_STATE_MC, self.landed_state())
        if name == "SYS_STATUS":
            present = _SENSORS | c.MAV_SYS_STATUS_PREARM_CHECK
            # the pre-arm bit is what ground stations (MAVSDK's is_armable, QGC's "Ready To Fly") read
            health = present if self.battery >= self.params["BAT_LOW_THR"] else \
                present & ~(c.MAV_SYS_STATUS_SENSOR_BATTERY | c.MAV_SYS_STATUS_PREARM_CHECK)
            current_ca = 1000 if self.armed else 50
            return c.MAVLink_sys_status_message(present, present, health, 200, int(self._voltage_v() * 1000),
                                                current_ca, int(round(100 * self.battery)), 0, 0, 0, 0, 0, 0)
        if name == "BATTERY_STATUS":
            cells = int(self.params["BAT1_N_CELLS"])
            cell_mv = int(self._voltage_v() / cells * 1000)
            voltages = [cell_mv] * min(cells, 10) + [0xFFFF] * (10 - min(cells, 10))
            capacity = self.params["BAT1_CAPACITY"]
            return c.MAVLink_battery_status_message(
                0, c.MAV_BATTERY_FUNCTION_ALL, c.MAV_BATTERY_TYPE_LIPO, 2500, voltages,
                1000 if self.armed else 50, int(capacity * (1.0 - self.battery)), -1,
                int(round(100 * self.battery)), 0, self._charge_state(), [0, 0, 0, 0], 0, 0)
        if name == "POSITION_TARGET_LOCAL_NED":
            target = self._setpoint if (self.mode == "OFFBOARD" and self._setpoint) else ("position",
                                                                                        self._hold_enu, None)
            kind, vector, yaw = target
            x, y, z = frames.enu_to_ned(*vector)
            yaw_ned = frames.yaw_enu_to_ned(self._hold_yaw if yaw is None else yaw)
            if kind == "position":
                return c.MAVLink_position_target_local_ned_message(self._boot_ms(now), c.MAV_FRAME_LOCAL_NED, 2552,
                                                                   x, y, z, 0, 0, 0, 0, 0, 0, yaw_ned, 0)
            return c.MAVLink_position_target_local_ned_message(self._boot_ms(now), c.MAV_FRAME_LOCAL_NED, 2503,
                                                               0, 0, 0, x, y, z, 0, 0, 0, yaw_ned, 0)
        if name == "HOME_POSITION":
            return c.MAVLink_home_position_message(
                int(self.config.home_lat_deg * 1e7), int(self.config.home_lon_deg * 1e7),
                int(self.config.home_alt_m * 1000), 0.0, 0.0, 0.0, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0,
                int((now - self._boot_wall_s) * 1e6))
        if name == "ESTIMATOR_STATUS":
            return c.MAVLink_estimator_status_message(int((now - self._boot_wall_s) * 1e6), _ESTIMATOR_GOOD,
                                                      0.1, 0.1, 0.1, 0.1, 0.0, 0.0, 0.02, 0.02)
        if name == "GLOBAL_POSITION_INT":
            x, y, z = d.position_enu_m
            lat = self.config.home_lat_deg + math.degrees(y / 6378137.0)
            lon = self.config.home_lon_deg + math.degrees(x / (6378137.0 * math.cos(math.radians(
                self.config.home_lat_deg))))
            vx, vy, vz = d.velocity_enu_mps
            heading = math.degrees(frames.yaw_enu_to_ned(d.yaw_enu_rad)) % 360.0
            return c.MAVLink_global_position_int_message(
                self._boot_ms(now), int(lat * 1e7), int(lon * 1e7), int((self.config.home_alt_m + z) * 1000),
                int(z * 1000), int(vy * 100), int(vx * 100), int(-vz * 100), int(heading * 100) % 36000)
        raise KeyError(name)

    def _attitude_rpy_enu(self) -> Tuple[float, float, float]:
        """Small-angle tilt from the horizontal velocity error (a multicopter leans into its acceleration)."""
        getter = getattr(self.dynamics, "attitude_rpy_enu_rad", None)
        if getter is not None:
            return tuple(getter)
        return (0.0, 0.0, self.dynamics.yaw_enu_rad)

    def _charge_state(self) -> int:
        c = mavlink2
        if self.battery < self.params["BAT_EMERGEN_THR"]:
            return c.MAV_BATTERY_CHARGE_STATE_EMERGENCY
        if self.battery < self.params["BAT_CRIT_THR"]:
            return c.MAV_BATTERY_CHARGE_STATE_CRITICAL
        if self.battery < self.params["BAT_LOW_THR"]:
            return c.MAV_BATTERY_CHARGE_STATE_LOW
        return c.MAV_BATTERY_CHARGE_STATE_OK

    def _param_value(self, name: str, index: int):
        return mavlink2.MAVLink_param_value_message(name.encode(), float(self.params[name]), PX4_PARAMETERS[name][1],
                                                    len(self.params), index)

    def _autopilot_version(self):
        c = mavlink2
        capabilities = (c.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | c.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                        | c.MAV_PROTOCOL_CAPABILITY_COMMAND_INT | c.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                        | c.MAV_PROTOCOL_CAPABILITY_MISSION_INT)
        version = (1 << 24) | (14 << 16) | (0 << 8) | 255  # reports as PX4 v1.14.0 (release)
        return c.MAVLink_autopilot_version_message(capabilities, version, version, 0, 0, [0] * 8, [0] * 8, [0] * 8,
                                                   0, 0, self.config.system_id, [0] * 18)


def _text(value) -> str:
    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    return value.rstrip("\x00")


# ---------------------------------------------------------------------- dynamics
def make_dynamics(position_enu_m=(0.0, 0.0, 0.0)):
    """The core vehicle dynamics of `uav4pe_environments.dynamics` behind the small interface the emulator uses."""
    return DynamicsAdapter(position_enu_m)


class DynamicsAdapter:
    """`UavasrDynamics` (the uavasr point-mass model, ENU) as the emulator drives it: the emulator owns arming and
    the PX4 landing rules, so the core's own touchdown auto-disarm is switched off; gusts shift the position; roll
    and pitch are the small-angle lean a multicopter needs for its horizontal acceleration."""

    GRAVITY_M_S2 = 9.80665

    def __init__(self, position_enu_m=(0.0, 0.0, 0.0)):
        from uav4pe_environments.dynamics import DynamicsParams, UavasrDynamics
        self._core = UavasrDynamics(DynamicsParams(auto_disarm_height_m=0.0), position_enu_m=position_enu_m,
                                    start_armed=False, start_mode="OFFBOARD")
        self._accel_enu = (0.0, 0.0, 0.0)

    @property
    def position_enu_m(self):
        return self._core.position_enu_m

    @property
    def velocity_enu_mps(self):
        return self._core.velocity_enu_m_s

    @property
    def yaw_enu_rad(self) -> float:
        return self._core.yaw_rad

    @property
    def attitude_rpy_enu_rad(self):
        ax, ay, _ = self._accel_enu
        yaw = self._core.yaw_rad
        forward = ax * math.cos(yaw) + ay * math.sin(yaw)
        left = -ax * math.sin(yaw) + ay * math.cos(yaw)
        g = self.GRAVITY_M_S2
        # FLU body: positive pitch (about y-left) noses down, which accelerates forward
        return (-math.atan2(left, g), math.atan2(forward, g), yaw)

    def set_armed(self, armed: bool) -> None:
        if self._core.armed != armed:
            self._core.arm(armed)

    def set_position_setpoint(self, position_enu_m, yaw_enu_rad: float) -> None:
        self._core.set_position_setpoint(position_enu_m[0], position_enu_m[1], position_enu_m[2], yaw_enu_rad)

    def set_velocity_setpoint(self, velocity_enu_mps, yaw_enu_rad: float) -> None:
        self._core.set_velocity_setpoint(velocity_enu_mps[0], velocity_enu_mps[1], velocity_enu_mps[2], yaw_enu_rad)

    def disturb_position(self, offset_enu_m) -> None:
        core = self._core
        core.x += float(offset_enu_m[0])
        core.y += float(offset_enu_m[1])
        core.z = max(0.0, core.z + float(offset_enu_m[2]))

    def step(self, dt_s: float) -> None:
        before = self._core.velocity_enu_m_s
        self._core.step(dt_s)
        after = self._core.velocity_enu_m_s
        if dt_s > 0:
            self._accel_enu = tuple((a - b) / dt_s for a, b in zip(after, before))


# ---------------------------------------------------------------------- command line
def build_arg_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="uav4pe-px4-emulator",
        description="A PX4-behaving vehicle on MAVLink 2 (offboard link of PX4 SITL: binds 14580, sends to 14540).")
    parser.add_argument("--url", default=DEFAULT_URL,
                        help="transport URL (default %(default)s; udp://BIND@REMOTE, udpin://, tcpin://, "
                             "serial:///dev/DEVICE:BAUD)")
    parser.add_argument("--gcs-url", default="",
                        help="optional second link for a ground station, e.g. udp://127.0.0.1:18570@127.0.0.1:14550 "
                             "(QGroundControl listens on 14550)")
    parser.add_argument("--speed", type=float, default=1.0, help="physics speed factor (default 1)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--battery-model", choices=("px4_sitl", "persistent"), default="px4_sitl")
    parser.add_argument("--initial-battery", type=float, default=1.0, help="0..1 (default 1)")
    parser.add_argument("--position-noise", type=float, default=0.0, help="position noise std, m")
    parser.add_argument("--wind-gust", type=float, default=0.0, help="gust velocity std, m/s")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="set a PX4 parameter, e.g. --param COM_OF_LOSS_T=0.5 (repeatable)")
    parser.add_argument("--ready-file", default="",
                        help="write the bound address here (HOST:PORT) once listening (for scripts and tests)")
    parser.add_argument("--verbose", action="store_true", help="print mode changes and STATUSTEXTs")
    return parser


def config_from_args(args) -> EmulatorConfig:
    params = {}
    for item in args.param:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError("--param %r: expected NAME=VALUE" % item)
        try:
            params[name.strip()] = float(value)
        except ValueError:
            raise ValueError("--param %r: value is not a number" % item) from None
    return EmulatorConfig(url=args.url, gcs_url=args.gcs_url, speed=args.speed, seed=args.seed, battery_model=args.battery_model,
                          initial_battery=args.initial_battery, position_noise_std_m=args.position_noise,
                          wind_gust_std_mps=args.wind_gust, params=params)


def main(argv=None) -> int:
    parser = build_arg_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args([a for a in argv if not (a.startswith("__") and ":=" in a)])  # roslaunch's own
    try:
        config = config_from_args(args)
        log = (lambda message: print("[px4-emulator] " + message, flush=True)) if args.verbose else None
        emulator = Px4Emulator(config, log=log)
        address = emulator.local_address
    except (ValueError, ConnectionError, OSError) as exc:
        print("uav4pe-px4-emulator: error: %s" % exc, file=sys.stderr)
        return 2
    where = "%s:%d" % address if address else config.url
    print("uav4pe-px4-emulator: listening on %s (%s), speed %.2f" % (where, config.url, config.speed), flush=True)
    if args.ready_file:
        import os
        tmp = args.ready_file + ".tmp"
        with open(tmp, "w") as handle:
            handle.write(where + "\n")
        os.replace(tmp, args.ready_file)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    emulator.start()
    try:
        while not stop.wait(0.5):
            pass
    finally:
        emulator.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
