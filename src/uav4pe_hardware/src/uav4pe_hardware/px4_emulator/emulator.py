"""The emulated vehicle: its state, the message dispatch and the clock; the PX4 parts live in the sibling modules
(commander, modes, missions, parameters, telemetry, ftp) and the I/O in `link`."""
import math
import sys
import threading
import time
import traceback
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np
from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_environments import frames
from uav4pe_environments import vocabulary as V
from uav4pe_hardware import px4_modes
from .commander import Commander
from .config import EmulatorConfig, EmulatorState
from .ftp import FtpServer
from .geodesy import MapProjection
from .link import EmulatorLink
from .missions import Missions
from .modes import Navigator
from .parameters import ParameterProtocol, ParameterStore
from .telemetry import Telemetry
from .vehicle import SitlBattery, make_dynamics


def _stderr_line(text: str) -> None:
    print("[px4-emulator] " + text, file=sys.stderr, flush=True)


class Px4Emulator:
    """The emulated vehicle: `handle(message, now)` and `advance(now)` are the I/O-free core; `start()` runs it on a
    transport in a thread, `run()` in the calling thread.

    Time: physics (dynamics, battery, disarm delays, failsafe hold) runs `speed` times faster than the wall clock;
    protocol timing (stream rates, the offboard proof of life, COM_OF_LOSS_T, mission transfer timeouts) stays on
    the wall clock, because the companion streams in wall time. The clock and the random generator are injected;
    same seed, same noise. `log` receives events (mode changes, STATUSTEXTs, faults); faults also go to stderr when
    no log is given."""

    def __init__(self, config: EmulatorConfig = None, clock: Callable[[], float] = time.monotonic,
                 dynamics=None, transport=None, log: Callable[[str], None] = None):
        self.config = config or EmulatorConfig()
        cfg = self.config
        self.clock = clock
        self._log = log or (lambda message: None)
        self._fault_log = log or _stderr_line
        self._rng = np.random.default_rng(cfg.seed)
        self.params = ParameterStore(cfg.params)
        self.params.force("MAV_SYS_ID", cfg.system_id)
        self.dynamics = dynamics if dynamics is not None else make_dynamics(cfg.start_position_enu_m)
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._thread: Optional[threading.Thread] = None
        self.outbox: List = []              # messages produced by the core, flushed by the I/O loop
        self.mute_tx = False                # fault injection: stop sending (one-way link loss)
        self.mute_rx = False                # fault injection: ignore everything received
        self.faults: Dict[str, int] = {}
        now = clock()
        self._boot_wall_s = now
        self.last_advance_s = now
        self.sim_time_s = 0.0
        # vehicle state
        self.armed = False
        self.main_mode, self.sub_mode = px4_modes.MODES[V.MODE_AUTO_LOITER]
        self.in_air = False
        self.failsafe = ""
        self.battery_model = SitlBattery(cfg.battery_model, cfg.initial_battery, self.params)
        self.vision_poses_received = 0
        self.last_vision_enu: Optional[Tuple[float, float, float]] = None
        self._last_vision_s: Optional[float] = None
        self._gust = np.zeros(3)
        # the globe: the local frame's origin (PX4's EKF origin) and home, which starts where the vehicle stands
        self.projection = MapProjection(cfg.home_lat_deg, cfg.home_lon_deg)
        self.origin_alt_m = cfg.home_alt_m
        self.set_home_here()
        self.estimate_enu = tuple(self.dynamics.position_enu_m)
        self.attitude_frd_ned = frames.euler_flu_enu_to_frd_ned(*self._attitude_rpy_enu())
        self.body_rates_frd = (0.0, 0.0, 0.0)
        # the PX4 parts
        self.navigator = Navigator(self)
        self.commander = Commander(self)
        self.missions = Missions(self, cfg.system_id, cfg.component_id)
        self.telemetry = Telemetry(self, cfg.rates_hz, now)
        self.param_protocol = ParameterProtocol(self.params, self, cfg.system_id, cfg.component_id)
        self.ftp = FtpServer(self, cfg.system_id, cfg.component_id)
        self.link = EmulatorLink(cfg, transport)
        c, p, m, n = self.commander, self.param_protocol, self.missions, self.navigator
        self._dispatch = {
            "COMMAND_LONG": lambda msg, t: c.on_command(msg, t, is_int=False),
            "COMMAND_INT": lambda msg, t: c.on_command(msg, t, is_int=True),
            "SET_MODE": c.on_set_mode,
            "SET_POSITION_TARGET_LOCAL_NED": self._setpoint(n.on_local_setpoint),
            "SET_POSITION_TARGET_GLOBAL_INT": self._setpoint(n.on_global_setpoint),
            "SET_ATTITUDE_TARGET": self._setpoint(n.on_attitude_setpoint),
            "VISION_POSITION_ESTIMATE": self._on_vision_position_estimate,
            "PARAM_REQUEST_LIST": lambda msg, t: p.on_request_list(msg),
            "PARAM_REQUEST_READ": lambda msg, t: p.on_request_read(msg),
            "PARAM_SET": lambda msg, t: p.on_set(msg),
            "MISSION_COUNT": m.on_count,
            "MISSION_ITEM_INT": lambda msg, t: m.on_item(msg, t, is_int=True),
            "MISSION_ITEM": lambda msg, t: m.on_item(msg, t, is_int=False),
            "MISSION_REQUEST_LIST": m.on_request_list,
            "MISSION_REQUEST_INT": lambda msg, t: m.on_request(msg, t, is_int=True),
            "MISSION_REQUEST": lambda msg, t: m.on_request(msg, t, is_int=False),
            "MISSION_ACK": m.on_ack,
            "MISSION_CLEAR_ALL": m.on_clear_all,
            "MISSION_SET_CURRENT": m.on_set_current,
            "FILE_TRANSFER_PROTOCOL": self.ftp.on_message,
            "TIMESYNC": self._on_timesync,
            "PING": self._on_ping,
        }

    # ------------------------------------------------------------------ public
    def state(self) -> EmulatorState:
        with self._lock:
            return EmulatorState(
                time_s=self.sim_time_s, armed=self.armed, mode=self.mode, landed_state=self.landed_state(),
                in_air=self.in_air, position_enu_m=tuple(self.dynamics.position_enu_m),
                velocity_enu_mps=tuple(self.dynamics.velocity_enu_mps), yaw_enu_rad=self.dynamics.yaw_enu_rad,
                battery_remaining=self.battery, setpoints_received=self.setpoints_received,
                offboard_stream_ok=self.commander.offboard_available(self.clock()),
                vision_poses_received=self.vision_poses_received,
                bad_frames=sum(c.bad_frames for c in self.link.codecs()), failsafe=self.failsafe,
                handler_faults=sum(self.faults.values()), mission_items=len(self.missions.items),
                mission_current=self.missions.current_seq, mission_complete=self.missions.complete)

    @property
    def mode(self) -> str:
        return px4_modes.mode_name(self.main_mode, self.sub_mode)

    @property
    def battery(self) -> float:
        return self.battery_model.remaining

    @battery.setter
    def battery(self, remaining: float) -> None:
        self.battery_model.remaining = float(remaining)

    @property
    def rates_hz(self) -> Dict[str, float]:
        return self.telemetry.rates_hz

    @property
    def setpoints_received(self) -> int:
        return self.navigator.setpoints_received

    @property
    def local_address(self):
        return self.link.local_address

    @property
    def _transport(self):
        return self.link.transport

    @property
    def _codec(self):
        return self.link.codec

    def set_battery(self, remaining: float) -> None:
        with self._lock:
            self.battery = min(1.0, max(0.0, remaining))

    def landed_state(self) -> int:
        return self.commander.landed_state()

    def start(self) -> "Px4Emulator":
        """Run the I/O loop on a daemon thread."""
        self.link.open()
        self._stop.clear()
        self._thread = threading.Thread(target=self.run, name="px4-emulator", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        self.link.close()

    def run(self) -> None:
        """The I/O loop (see `link.EmulatorLink.serve`) until stop()."""
        self.link.serve(self, self._stop)

    # ------------------------------------------------------------------ services for the PX4 parts
    def log(self, text: str) -> None:
        self._log(text)

    def report_fault(self, what: str, exc: BaseException) -> None:
        """Count a failure of one message or step; log the first of each kind with where it happened."""
        count = self.faults.get(what, 0) + 1
        self.faults[what] = count
        if count == 1:
            frame = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
            where = " at %s:%d" % (frame.filename.rsplit("/", 1)[-1], frame.lineno) if frame else ""
            self._fault_log("%s failed (%s: %s%s); dropped it and carried on (later failures of this kind are "
                            "counted in state().handler_faults, not logged)" % (what, type(exc).__name__, exc, where))

    def emit(self, message) -> None:
        self.outbox.append(message)

    def take_outbox(self) -> List:
        with self._lock:
            out, self.outbox = self.outbox, []
        return out

    def statustext(self, severity: int, text: str) -> None:
        self._log("STATUSTEXT: %s" % text)
        self.outbox.extend(self.telemetry.statustext(severity, text))

    def mission_replaced(self) -> None:
        self.navigator.mission.restart_item()

    def boot_ms(self, now: float) -> int:
        return int((now - self._boot_wall_s) * 1000) & 0xFFFFFFFF

    def boot_us(self, now: float) -> int:
        return max(0, int((now - self._boot_wall_s) * 1e6))

    def next_stream_s(self) -> float:
        return self.telemetry.next_due_s()

    def vision_recent(self, now: float, window_s: float) -> bool:
        return self._last_vision_s is not None and now - self._last_vision_s <= window_s

    # the globe
    @property
    def home_alt_m(self) -> float:
        return self.origin_alt_m + self.home_enu[2]

    def enu_z_of(self, altitude_m: float, relative: bool) -> float:
        """ENU z of an altitude AMSL, or above home when `relative`."""
        return self.home_enu[2] + altitude_m if relative else altitude_m - self.origin_alt_m

    def global_estimate(self) -> Tuple[float, float, float]:
        x, y, z = self.estimate_enu
        lat, lon = self.projection.reproject(y, x)
        return lat, lon, self.origin_alt_m + z

    def set_home_here(self) -> None:
        x, y, z = self.dynamics.position_enu_m
        self.home_enu = (x, y, z)
        self.home_lat_deg, self.home_lon_deg = self.projection.reproject(y, x)
        self.home_yaw_ned = frames.yaw_enu_to_ned(self.dynamics.yaw_enu_rad)

    def set_home(self, lat_deg: float, lon_deg: float, alt_m: float, yaw_ned: Optional[float]) -> None:
        north, east = self.projection.project(lat_deg, lon_deg)
        self.home_enu = (east, north, alt_m - self.origin_alt_m)
        self.home_lat_deg, self.home_lon_deg = lat_deg, lon_deg
        if yaw_ned is not None:
            self.home_yaw_ned = frames.wrap_angle_rad(yaw_ned)

    def reboot(self, now: float) -> None:
        """MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN 1: the autopilot starts again where it stands; parameters and the
        stored mission survive (PX4 keeps them in flash)."""
        self._boot_wall_s = now
        self.main_mode, self.sub_mode = px4_modes.MODES[V.MODE_AUTO_LOITER]
        self.failsafe = ""
        nav = self.navigator
        nav.offboard, nav.last_setpoint_s, nav.cruise_override_mps = None, None, None
        nav.hold_here()
        self.commander.home_set_manually = False
        self.set_home_here()
        self.telemetry.reset(now)
        self._log("rebooted")

    # ------------------------------------------------------------------ incoming
    def handle(self, message, now: float) -> None:
        """React to one received MAVLink message."""
        if self.mute_rx:
            return
        handler = self._dispatch.get(message.get_type())
        if handler is None:
            return
        with self._lock:
            handler(message, now)

    def _setpoint(self, intake):
        system_id, component_id = self.config.system_id, self.config.component_id

        def handler(message, now):
            # PX4 takes setpoints addressed to it or to everyone
            if message.target_system in (0, system_id) and message.target_component in (0, component_id):
                intake(message, now)
        return handler

    def _on_vision_position_estimate(self, m, now: float) -> None:
        values = (m.x, m.y, m.z)
        if all(math.isfinite(v) for v in values):
            self.vision_poses_received += 1
            self.last_vision_enu = frames.ned_to_enu(*values)
            self._last_vision_s = now

    def _on_timesync(self, m, now: float) -> None:
        if m.tc1 == 0:   # a request: answer with our clock (PX4's timesync)
            self.emit(mavlink2.MAVLink_timesync_message(int((now - self._boot_wall_s) * 1e9), m.ts1))

    def _on_ping(self, m, now: float) -> None:
        if m.target_system == 0 and m.target_component == 0:
            self.emit(mavlink2.MAVLink_ping_message(m.time_usec, m.seq, m.get_srcSystem(), m.get_srcComponent()))

    # ------------------------------------------------------------------ time
    def advance(self, now: float) -> None:
        """Advance physics to wall time `now` (times `speed`), run the PX4 rules, queue the due streams."""
        with self._lock:
            wall_dt = max(0.0, now - self.last_advance_s)
            self.last_advance_s = now
            sim_dt = wall_dt * self.config.speed
            steps = max(1, int(math.ceil(sim_dt / 0.02))) if sim_dt > 0 else 0
            before = self.attitude_frd_ned
            for _ in range(steps):
                self._physics_step(sim_dt / steps)
            self.commander.wall_clock_rules(now)
            self.missions.tick(now)
            self._update_estimate(before, sim_dt)
            self.outbox.extend(self.telemetry.due(now))

    def _physics_step(self, dt: float) -> None:
        self.sim_time_s += dt
        self.navigator.control(dt)
        if self.config.wind_gust_std_mps > 0 and self.armed and self.in_air:
            # Ornstein-Uhlenbeck gust velocity, applied as a position disturbance
            tau = self.config.wind_gust_tau_s
            sigma = self.config.wind_gust_std_mps
            self._gust += (-self._gust / tau) * dt + sigma * math.sqrt(2 * dt / tau) * self._rng.standard_normal(3)
            self._gust[2] *= 0.3
            self.dynamics.disturb_position(self._gust * dt)
        self.dynamics.step(dt)
        self.battery_model.step(dt, self.armed)
        self.commander.physics_rules()

    def _attitude_rpy_enu(self) -> Tuple[float, float, float]:
        """Small-angle tilt from the horizontal acceleration (a multicopter leans into it)."""
        getter = getattr(self.dynamics, "attitude_rpy_enu_rad", None)
        if getter is not None:
            return tuple(getter)
        return (0.0, 0.0, self.dynamics.yaw_enu_rad)

    def _update_estimate(self, attitude_before, sim_dt: float) -> None:
        position = np.array(self.dynamics.position_enu_m, dtype=float)
        if self.config.position_noise_std_m > 0:
            position = position + self._rng.normal(0.0, self.config.position_noise_std_m, 3)
        self.estimate_enu = tuple(float(v) for v in position)
        self.attitude_frd_ned = frames.euler_flu_enu_to_frd_ned(*self._attitude_rpy_enu())
        if sim_dt > 0:
            self.body_rates_frd = tuple(frames.wrap_angle_rad(a - b) / sim_dt
                                        for a, b in zip(self.attitude_frd_ned, attitude_before))
