"""The companion computer's MAVLink 2 link to a PX4 autopilot (pymavlink; no MAVROS), ROS-free.

It follows PX4's offboard protocol: heartbeat as an onboard controller at 1 Hz, `SET_POSITION_TARGET_LOCAL_NED`
streamed at `setpoint_rate_hz` (20 Hz by default), OFFBOARD requested only after more than
`offboard_min_stream_s` of streaming, arm/disarm/land as `COMMAND_LONG` with `COMMAND_ACK` handling (retries on
timeout or TEMPORARILY_REJECTED; a `CommandRejectedError` naming the command, the result and the autopilot's
STATUSTEXT on DENIED/FAILED/UNSUPPORTED). Telemetry (HEARTBEAT, LOCAL_POSITION_NED, ATTITUDE, EXTENDED_SYS_STATE,
SYS_STATUS, BATTERY_STATUS, ESTIMATOR_STATUS, STATUSTEXT) is kept as an immutable `Telemetry` snapshot in ROS
frames (ENU/FLU; conversion in `frames`). No autopilot heartbeat for `link_loss_timeout_s` (2 s) is link loss: the
`on_link_lost` callback runs and, with `failsafe_land_on_link_loss`, the link keeps sending MAV_CMD_NAV_LAND
until the autopilot reports AUTO.LAND or a disarmed vehicle.

Threads: one I/O thread (receive, heartbeat, setpoint stream, link watchdog); the caller's thread runs blocking
commands, which wait for their ACK on a condition variable. Callbacks run on short-lived threads of their own, so
a slow callback never stalls the stream. The clock is injected (monotonic seconds).
"""
import collections
import math
import threading
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Deque, Dict, List, Optional, Tuple

from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_environments import frames
from uav4pe_hardware import px4_modes
from uav4pe_hardware.mavlink_transport import MavlinkCodec, open_transport, parse_url

MAV_RESULT_NAMES = {0: "ACCEPTED", 1: "TEMPORARILY_REJECTED", 2: "DENIED", 3: "UNSUPPORTED", 4: "FAILED",
                    5: "IN_PROGRESS", 6: "CANCELLED"}
LANDED_STATE_NAMES = {0: "UNDEFINED", 1: "ON_GROUND", 2: "IN_AIR", 3: "TAKEOFF", 4: "LANDING"}
COMMAND_NAMES = {21: "MAV_CMD_NAV_LAND", 22: "MAV_CMD_NAV_TAKEOFF", 176: "MAV_CMD_DO_SET_MODE",
                 400: "MAV_CMD_COMPONENT_ARM_DISARM", 511: "MAV_CMD_SET_MESSAGE_INTERVAL",
                 512: "MAV_CMD_REQUEST_MESSAGE"}

LANDED_ON_GROUND = 1
LANDED_IN_AIR = 2
LANDED_TAKEOFF = 3
LANDED_LANDING = 4

FORCE_DISARM_MAGIC = 21196
# SET_POSITION_TARGET_LOCAL_NED type_mask: bits set = fields ignored
TYPE_MASK_POSITION_YAW = 8 | 16 | 32 | 64 | 128 | 256 | 2048           # 2552
TYPE_MASK_VELOCITY_YAW = 1 | 2 | 4 | 64 | 128 | 256 | 2048             # 2503
_NON_VEHICLE_TYPES = (mavlink2.MAV_TYPE_GCS, mavlink2.MAV_TYPE_ONBOARD_CONTROLLER, mavlink2.MAV_TYPE_GIMBAL,
                      mavlink2.MAV_TYPE_CAMERA, mavlink2.MAV_TYPE_ADSB)


class LinkError(RuntimeError):
    """Base class of the link's errors."""


class HeartbeatTimeoutError(LinkError):
    """No autopilot heartbeat arrived in time."""


class CommandTimeoutError(LinkError):
    """A command got no COMMAND_ACK after all retries."""


class CommandRejectedError(LinkError):
    """The autopilot answered a command with DENIED, FAILED, UNSUPPORTED or (after all retries)
    TEMPORARILY_REJECTED."""

    def __init__(self, message: str, command: int, result: int):
        super().__init__(message)
        self.command = command
        self.result = result


class OffboardError(LinkError):
    """OFFBOARD was requested without a setpoint stream."""


@dataclass
class LinkConfig:
    """Settings of the autopilot link; the URL forms are in `mavlink_transport`."""
    url: str = "udpin://127.0.0.1:14540"
    system_id: int = 1                  # the companion shares the vehicle's system id ...
    component_id: int = 191             # ... as MAV_COMP_ID_ONBOARD_COMPUTER
    target_system: int = 0              # 0: take it from the first autopilot heartbeat
    target_component: int = 0
    heartbeat_rate_hz: float = 1.0
    setpoint_rate_hz: float = 20.0
    connect_timeout_s: float = 10.0
    link_loss_timeout_s: float = 2.0
    offboard_min_stream_s: float = 1.0  # PX4 (v1.14+) wants more than 1 s of stream before OFFBOARD
    command_timeout_s: float = 0.5      # per attempt
    command_retries: int = 3
    temporarily_rejected_delay_s: float = 0.3
    failsafe_land_on_link_loss: bool = True
    failsafe_resend_period_s: float = 1.0

    def __post_init__(self):
        parse_url(self.url)
        for name in ("heartbeat_rate_hz", "setpoint_rate_hz", "connect_timeout_s", "link_loss_timeout_s",
                     "command_timeout_s", "failsafe_resend_period_s"):
            if not getattr(self, name) > 0:
                raise ValueError("LinkConfig.%s must be > 0, got %r" % (name, getattr(self, name)))
        if self.setpoint_rate_hz <= 2.0:
            raise ValueError("LinkConfig.setpoint_rate_hz must be > 2 Hz (PX4's offboard minimum), got %r"
                             % self.setpoint_rate_hz)
        if self.offboard_min_stream_s < 0 or self.command_retries < 0 or self.temporarily_rejected_delay_s < 0:
            raise ValueError("LinkConfig: offboard_min_stream_s, command_retries and temporarily_rejected_delay_s "
                             "must be >= 0")
        for name in ("system_id", "component_id", "target_system", "target_component"):
            if not 0 <= getattr(self, name) <= 255:
                raise ValueError("LinkConfig.%s must be in 0..255, got %r" % (name, getattr(self, name)))


@dataclass(frozen=True)
class StatusText:
    time_s: float
    severity: int
    text: str


@dataclass(frozen=True)
class Telemetry:
    """What the autopilot last reported, in ROS frames. NaN / None mean "not received yet"."""
    connected: bool = False
    link_lost: bool = False
    armed: bool = False
    mode: str = "UNKNOWN"
    main_mode: int = 0
    sub_mode: int = 0
    system_status: int = 0
    landed_state: int = 0
    position_enu_m: Optional[Tuple[float, float, float]] = None
    velocity_enu_mps: Optional[Tuple[float, float, float]] = None
    attitude_rpy_enu_rad: Optional[Tuple[float, float, float]] = None  # FLU body in ENU
    battery_remaining: float = math.nan     # 0..1
    battery_voltage_v: float = math.nan
    battery_current_a: float = math.nan
    estimator_flags: int = 0
    sensors_present: int = 0
    sensors_health: int = 0
    heartbeat_time_s: float = math.nan
    position_time_s: float = math.nan
    autopilot_system: int = 0
    autopilot_component: int = 0
    failsafe_active: bool = False

    @property
    def yaw_enu_rad(self) -> float:
        return self.attitude_rpy_enu_rad[2] if self.attitude_rpy_enu_rad else math.nan

    @property
    def landed_state_name(self) -> str:
        return LANDED_STATE_NAMES.get(self.landed_state, str(self.landed_state))


@dataclass
class LinkStats:
    """Counters for the benchmark and the preflight check."""
    heartbeats_in: int = 0
    positions_in: int = 0
    setpoints_out: int = 0
    messages_in: int = 0
    sequence_gaps: int = 0   # frames lost, from the MAVLink sequence numbers of the autopilot
    bad_frames: int = 0
    link_losses: int = 0
    position_times_s: Deque[float] = field(default_factory=lambda: collections.deque(maxlen=200))


@dataclass(frozen=True)
class Setpoint:
    """A PX4 local setpoint in NED: a position (with yaw) or a velocity (with yaw)."""
    kind: str                                 # 'position' or 'velocity'
    ned: Tuple[float, float, float]
    yaw_ned_rad: float


class MavlinkLink:
    """See the module docstring. Typical use:

        link = MavlinkLink(LinkConfig(url="udpin://127.0.0.1:14540"))
        link.connect()
        link.set_position_setpoint_enu((0, 0, 1.2), 0.0)   # starts the stream
        link.request_offboard(); link.arm()
        ...
        link.land(); link.close()
    """

    def __init__(self, config: LinkConfig, clock: Callable[[], float] = time.monotonic,
                 on_link_lost: Optional[Callable[[str], None]] = None,
                 on_link_restored: Optional[Callable[[], None]] = None,
                 on_statustext: Optional[Callable[[StatusText], None]] = None,
                 logger: Optional[Callable[[str], None]] = None, transport=None):
        self.config = config
        self._clock = clock
        self._link_lost_listeners: List[Callable[[str], None]] = [on_link_lost] if on_link_lost else []
        self._on_link_restored = on_link_restored
        self._on_statustext = on_statustext
        self._log = logger or (lambda message: None)
        self._transport = transport
        self._codec: Optional[MavlinkCodec] = None
        self._lock = threading.RLock()
        self._ack_cond = threading.Condition(self._lock)
        self._command_lock = threading.Lock()
        self._acks: Dict[int, Tuple[int, float]] = {}
        self._telemetry = Telemetry()
        self._statustexts: Deque[StatusText] = collections.deque(maxlen=64)
        self._setpoint: Optional[Setpoint] = None
        self._stream_started_s = math.nan
        self._last_seq: Dict[Tuple[int, int], int] = {}
        self.stats = LinkStats()
        self._stop = threading.Event()
        self._thread: Optional[threading.Thread] = None
        self._start_s = clock()
        self._failsafe_next_s = math.inf
        self.io_error: Optional[str] = None

    # ---------------------------------------------------------------- connection
    def add_link_lost_listener(self, callback: Callable[[str], None]) -> None:
        """Also call `callback(reason)` (on its own thread) when the link is lost."""
        self._link_lost_listeners.append(callback)

    def open(self) -> None:
        """Open the transport and start the I/O thread (heartbeats start at once)."""
        if self._thread is not None:
            return
        self._ensure_transport()
        self._codec = MavlinkCodec(self._transport, self.config.system_id, self.config.component_id)
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="mavlink-link", daemon=True)
        self._thread.start()

    def connect(self, timeout_s: Optional[float] = None) -> Telemetry:
        """Open the link and wait for the autopilot's heartbeat; HeartbeatTimeoutError otherwise."""
        self.open()
        timeout_s = self.config.connect_timeout_s if timeout_s is None else timeout_s
        if not self.wait_for(lambda t: t.connected, timeout_s):
            raise HeartbeatTimeoutError(
                "no HEARTBEAT from an autopilot on %s (%s) within %.1f s: is PX4 (or uav4pe-px4-emulator) running "
                "and is the connection URL right?" % (self.config.url, self._transport.description, timeout_s))
        return self.telemetry()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        if self._transport is not None:
            self._transport.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def local_address(self):
        """The bound UDP/TCP address (for tests that bind port 0)."""
        self._ensure_transport()
        return getattr(self._transport, "local_address", None)

    def _ensure_transport(self) -> None:
        with self._lock:
            if self._transport is None:
                self._transport = open_transport(self.config.url)

    # ---------------------------------------------------------------- telemetry
    def telemetry(self) -> Telemetry:
        with self._lock:
            return self._telemetry

    def statustexts(self) -> List[StatusText]:
        with self._lock:
            return list(self._statustexts)

    def wait_for(self, predicate: Callable[[Telemetry], bool], timeout_s: float, period_s: float = 0.01) -> bool:
        """Poll the telemetry until `predicate` holds (True) or `timeout_s` passes (False)."""
        deadline = self._clock() + timeout_s
        while True:
            if predicate(self.telemetry()):
                return True
            if self._clock() >= deadline:
                return False
            time.sleep(period_s)

    def position_rate_hz(self) -> float:
        """LOCAL_POSITION_NED rate over the last (up to 200) reports."""
        with self._lock:
            times = list(self.stats.position_times_s)
        if len(times) < 2 or times[-1] <= times[0]:
            return 0.0
        return (len(times) - 1) / (times[-1] - times[0])

    # ---------------------------------------------------------------- setpoints
    def set_position_setpoint_enu(self, position_enu_m, yaw_enu_rad: float = 0.0) -> None:
        """Hold this position (ENU, m) and yaw (ENU, rad); starts the setpoint stream if it is not running."""
        self._set_setpoint(Setpoint("position", frames.enu_to_ned(*position_enu_m),
                                    frames.yaw_enu_to_ned(yaw_enu_rad)))

    def set_velocity_setpoint_enu(self, velocity_enu_mps, yaw_enu_rad: float = 0.0) -> None:
        self._set_setpoint(Setpoint("velocity", frames.enu_to_ned(*velocity_enu_mps),
                                    frames.yaw_enu_to_ned(yaw_enu_rad)))

    def _set_setpoint(self, setpoint: Setpoint) -> None:
        for value in setpoint.ned + (setpoint.yaw_ned_rad,):
            if not math.isfinite(value):
                raise ValueError("setpoint must be finite, got %r" % (setpoint,))
        send_now = False
        with self._lock:
            if self._setpoint is None:
                self._stream_started_s = self._clock()
                send_now = True
            self._setpoint = setpoint
        if send_now and self._codec is not None:
            self._send_setpoint(setpoint)

    def stop_setpoint_stream(self) -> None:
        with self._lock:
            self._setpoint = None
            self._stream_started_s = math.nan

    def stream_duration_s(self) -> float:
        with self._lock:
            if self._setpoint is None:
                return 0.0
            return self._clock() - self._stream_started_s

    def current_setpoint(self) -> Optional[Setpoint]:
        with self._lock:
            return self._setpoint

    # ---------------------------------------------------------------- commands
    def command_long(self, command: int, params=(0.0,) * 7, timeout_s: Optional[float] = None,
                     retries: Optional[int] = None) -> int:
        """Send COMMAND_LONG and wait for its COMMAND_ACK; returns MAV_RESULT_ACCEPTED or raises."""
        timeout_s = self.config.command_timeout_s if timeout_s is None else timeout_s
        retries = self.config.command_retries if retries is None else retries
        name = COMMAND_NAMES.get(command, "MAV_CMD %d" % command)
        params = tuple(float(p) for p in params) + (0.0,) * (7 - len(params))
        with self._command_lock:
            sent_s = self._clock()
            last_result = None
            for attempt in range(retries + 1):
                with self._lock:
                    self._acks.pop(command, None)
                    target = self._targets()
                self._send(mavlink2.MAVLink_command_long_message(target[0], target[1], command,
                                                                 min(attempt, 255), *params))
                result = self._wait_ack(command, timeout_s)
                while result == mavlink2.MAV_RESULT_IN_PROGRESS:
                    result = self._wait_ack(command, 10 * timeout_s)
                if result is None:
                    self._log("%s: no COMMAND_ACK within %.2f s (attempt %d/%d)"
                              % (name, timeout_s, attempt + 1, retries + 1))
                    continue
                last_result = result
                if result == mavlink2.MAV_RESULT_ACCEPTED:
                    return result
                if result == mavlink2.MAV_RESULT_TEMPORARILY_REJECTED and attempt < retries:
                    time.sleep(self.config.temporarily_rejected_delay_s)
                    continue
                break
            if last_result is None:
                raise CommandTimeoutError("%s: no COMMAND_ACK from the autopilot after %d attempts of %.2f s on %s"
                                          % (name, retries + 1, timeout_s, self.config.url))
            time.sleep(0.02)  # PX4 sends the STATUSTEXT explaining a refusal next to the ACK
            texts = [s.text for s in self.statustexts() if s.time_s >= sent_s - 0.05]
            reason = ("; autopilot says: " + " | ".join(texts[-3:])) if texts else ""
            raise CommandRejectedError("%s rejected by the autopilot: %s%s"
                                       % (name, MAV_RESULT_NAMES.get(last_result, str(last_result)), reason),
                                       command, last_result)

    def _wait_ack(self, command: int, timeout_s: float) -> Optional[int]:
        deadline = self._clock() + timeout_s
        with self._ack_cond:
            while command not in self._acks:
                remaining = deadline - self._clock()
                if remaining <= 0:
                    return None
                self._ack_cond.wait(remaining)
            return self._acks.pop(command)[0]

    def set_mode(self, name: str) -> None:
        """MAV_CMD_DO_SET_MODE to a PX4 mode such as 'OFFBOARD', 'AUTO.LOITER' or 'AUTO.LAND'."""
        main_mode, sub_mode = px4_modes.mode_from_name(name)
        self.command_long(mavlink2.MAV_CMD_DO_SET_MODE,
                          (px4_modes.FLAG_CUSTOM_MODE_ENABLED, main_mode, sub_mode))

    def request_offboard(self, timeout_s: float = 5.0) -> None:
        """Switch to OFFBOARD once the setpoint stream has run for more than `offboard_min_stream_s`."""
        if self.current_setpoint() is None:
            raise OffboardError("OFFBOARD refused by the link: no setpoint stream; call set_position_setpoint_enu "
                                "(or set_velocity_setpoint_enu) first, PX4 needs setpoints streamed above 2 Hz "
                                "before the switch")
        margin_s = 2.0 / self.config.setpoint_rate_hz
        wait_s = self.config.offboard_min_stream_s + margin_s - self.stream_duration_s()
        if wait_s > timeout_s:
            raise OffboardError("OFFBOARD: the setpoint stream needs %.2f s more, longer than the timeout %.2f s"
                                % (wait_s, timeout_s))
        if wait_s > 0:
            time.sleep(wait_s)
        self.set_mode("OFFBOARD")

    def arm(self) -> None:
        self.command_long(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, (1.0,))

    def disarm(self, force: bool = False) -> None:
        self.command_long(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, (0.0, FORCE_DISARM_MAGIC if force else 0.0))

    def land(self) -> None:
        """MAV_CMD_NAV_LAND here (PX4 switches to AUTO.LAND)."""
        nan = math.nan
        self.command_long(mavlink2.MAV_CMD_NAV_LAND, (0.0, 0.0, 0.0, nan, nan, nan, nan))

    def takeoff(self, altitude_m: float = math.nan) -> None:
        nan = math.nan
        self.command_long(mavlink2.MAV_CMD_NAV_TAKEOFF, (-1.0, 0.0, 0.0, nan, nan, nan, altitude_m))

    def send_vision_position_estimate(self, position_enu_m, rpy_enu_rad, time_usec: Optional[int] = None) -> None:
        """Forward an external (motion-capture) pose as VISION_POSITION_ESTIMATE, converted to NED/FRD."""
        x, y, z = frames.enu_to_ned(*position_enu_m)
        roll, pitch, yaw = frames.euler_flu_enu_to_frd_ned(*rpy_enu_rad)
        usec = int(time_usec if time_usec is not None else (self._clock() - self._start_s) * 1e6)
        covariance = [math.nan] + [0.0] * 20  # NaN first element: covariance unknown
        self._send(mavlink2.MAVLink_vision_position_estimate_message(usec, x, y, z, roll, pitch, yaw,
                                                                     covariance, 0))

    def send_raw(self, data: bytes) -> None:
        """Put bytes on the wire unchanged (tests of the peer's robustness)."""
        self._codec.send_raw(data)

    def clear_failsafe(self) -> None:
        with self._lock:
            self._failsafe_next_s = math.inf
            self._telemetry = replace(self._telemetry, failsafe_active=False)

    def trigger_failsafe(self, reason: str) -> None:
        """Start the failsafe landing (also used by the navigation's safety monitor)."""
        with self._lock:
            already = self._telemetry.failsafe_active
            self._telemetry = replace(self._telemetry, failsafe_active=True)
            self._failsafe_next_s = self._clock()
        if not already:
            self._log("failsafe: %s; landing" % reason)

    # ---------------------------------------------------------------- I/O thread
    def _targets(self) -> Tuple[int, int]:
        t = self._telemetry
        return (self.config.target_system or t.autopilot_system or 1,
                self.config.target_component or t.autopilot_component or 1)

    def _send(self, message) -> None:
        self._codec.send(message)

    def _send_setpoint(self, setpoint: Setpoint) -> None:
        with self._lock:
            target = self._targets()
        boot_ms = int((self._clock() - self._start_s) * 1000) & 0xFFFFFFFF
        if setpoint.kind == "position":
            x, y, z = setpoint.ned
            vx = vy = vz = 0.0
            mask = TYPE_MASK_POSITION_YAW
        else:
            x = y = z = 0.0
            vx, vy, vz = setpoint.ned
            mask = TYPE_MASK_VELOCITY_YAW
        self._send(mavlink2.MAVLink_set_position_target_local_ned_message(
            boot_ms, target[0], target[1], mavlink2.MAV_FRAME_LOCAL_NED, mask, x, y, z, vx, vy, vz,
            0.0, 0.0, 0.0, setpoint.yaw_ned_rad, 0.0))
        self.stats.setpoints_out += 1

    def _send_heartbeat(self) -> None:
        self._send(mavlink2.MAVLink_heartbeat_message(mavlink2.MAV_TYPE_ONBOARD_CONTROLLER,
                                                      mavlink2.MAV_AUTOPILOT_INVALID, 0, 0,
                                                      mavlink2.MAV_STATE_ACTIVE, 3))

    def _run(self) -> None:
        heartbeat_period = 1.0 / self.config.heartbeat_rate_hz
        setpoint_period = 1.0 / self.config.setpoint_rate_hz
        now = self._clock()
        next_heartbeat = now
        next_setpoint = now
        while not self._stop.is_set():
            try:
                now = self._clock()
                if now >= next_heartbeat:
                    self._send_heartbeat()
                    next_heartbeat = max(next_heartbeat + heartbeat_period, now + 0.5 * heartbeat_period)
                setpoint = self.current_setpoint()
                if setpoint is not None and now >= next_setpoint:
                    self._send_setpoint(setpoint)
                    next_setpoint = max(next_setpoint + setpoint_period, now + 0.5 * setpoint_period)
                elif setpoint is None:
                    next_setpoint = now
                self._watchdog(now)
                wake = min(next_heartbeat, next_setpoint if setpoint is not None else now + 0.05, now + 0.05)
                if self._transport.wait_readable(wake - self._clock()):
                    for message in self._codec.receive():
                        self._handle(message, self._clock())
                    self.stats.bad_frames = self._codec.bad_frames
            except (ConnectionError, OSError) as exc:
                if self._stop.is_set():
                    break
                self.io_error = str(exc)
                self._log("mavlink link I/O error: %s" % exc)
                time.sleep(0.1)

    def _watchdog(self, now: float) -> None:
        callback = None
        with self._lock:
            t = self._telemetry
            if t.connected and not t.link_lost and now - t.heartbeat_time_s > self.config.link_loss_timeout_s:
                self._telemetry = replace(t, link_lost=True)
                self.stats.link_losses += 1
                reason = ("no autopilot HEARTBEAT for %.1f s on %s" % (now - t.heartbeat_time_s, self.config.url))
                callback = (list(self._link_lost_listeners), reason)
            failsafe_due = self._telemetry.failsafe_active and now >= self._failsafe_next_s
        if callback is not None:
            self._log("link lost: %s" % callback[1])
            if self.config.failsafe_land_on_link_loss:
                self.trigger_failsafe(callback[1])
                failsafe_due = True
            for listener in callback[0]:
                threading.Thread(target=listener, args=(callback[1],), daemon=True).start()
        if failsafe_due:
            self._failsafe_step(now)

    def _failsafe_step(self, now: float) -> None:
        with self._lock:
            t = self._telemetry
            landed = t.connected and not t.link_lost and not t.armed
            landing = t.connected and not t.link_lost and t.mode == "AUTO.LAND"
            self._failsafe_next_s = now + self.config.failsafe_resend_period_s
            if landed:
                self._telemetry = replace(t, failsafe_active=False)
                self._failsafe_next_s = math.inf
                return
            target = self._targets()
        if not landing:  # fire and forget: the link may be one-way; the watchdog repeats it
            nan = math.nan
            self._send(mavlink2.MAVLink_command_long_message(target[0], target[1], mavlink2.MAV_CMD_NAV_LAND, 0,
                                                             0.0, 0.0, 0.0, nan, nan, nan, nan))

    def _handle(self, message, now: float) -> None:
        kind = message.get_type()
        src = (message.get_srcSystem(), message.get_srcComponent())
        with self._lock:
            t = self._telemetry
            if kind == "HEARTBEAT":
                if message.autopilot == mavlink2.MAV_AUTOPILOT_INVALID or message.type in _NON_VEHICLE_TYPES:
                    return  # a GCS, a companion or a camera, not the autopilot
                if t.autopilot_system and src != (t.autopilot_system, t.autopilot_component):
                    return
            elif t.autopilot_system and src[0] != t.autopilot_system:
                return
            self.stats.messages_in += 1
            self._count_sequence(src, message.get_seq())
            if kind == "HEARTBEAT":
                self._on_heartbeat(message, src, now)
            elif kind == "LOCAL_POSITION_NED":
                self.stats.positions_in += 1
                self.stats.position_times_s.append(now)
                self._telemetry = replace(t, position_enu_m=frames.ned_to_enu(message.x, message.y, message.z),
                                          velocity_enu_mps=frames.ned_to_enu(message.vx, message.vy, message.vz),
                                          position_time_s=now)
            elif kind == "ATTITUDE":
                self._telemetry = replace(t, attitude_rpy_enu_rad=frames.euler_frd_ned_to_flu_enu(
                    message.roll, message.pitch, message.yaw))
            elif kind == "EXTENDED_SYS_STATE":
                self._telemetry = replace(t, landed_state=message.landed_state)
            elif kind == "SYS_STATUS":
                self._telemetry = replace(
                    t, sensors_present=message.onboard_control_sensors_present,
                    sensors_health=message.onboard_control_sensors_health,
                    battery_voltage_v=(message.voltage_battery / 1000.0 if message.voltage_battery != 0xFFFF
                                       else math.nan),
                    battery_current_a=(message.current_battery / 100.0 if message.current_battery >= 0
                                       else math.nan),
                    battery_remaining=(message.battery_remaining / 100.0 if message.battery_remaining >= 0
                                       else math.nan))
            elif kind == "BATTERY_STATUS":
                cells = [v for v in message.voltages if v != 0xFFFF]
                voltage = sum(cells) / 1000.0 if cells else t.battery_voltage_v
                self._telemetry = replace(
                    t, battery_voltage_v=voltage,
                    battery_remaining=(message.battery_remaining / 100.0 if message.battery_remaining >= 0
                                       else t.battery_remaining))
            elif kind == "ESTIMATOR_STATUS":
                self._telemetry = replace(t, estimator_flags=message.flags)
            elif kind == "COMMAND_ACK":
                target = (getattr(message, "target_system", 0), getattr(message, "target_component", 0))
                if target[0] not in (0, self.config.system_id) or target[1] not in (0, self.config.component_id):
                    return  # an answer to another component (e.g. a ground station on the same link)
                self._acks[message.command] = (message.result, now)
                self._ack_cond.notify_all()
            elif kind == "STATUSTEXT":
                text = message.text
                if isinstance(text, bytes):
                    text = text.decode("utf-8", "replace")
                status = StatusText(now, message.severity, text.rstrip("\x00"))
                self._statustexts.append(status)
                if self._on_statustext is not None:
                    threading.Thread(target=self._on_statustext, args=(status,), daemon=True).start()

    def _on_heartbeat(self, message, src, now: float) -> None:
        t = self._telemetry
        main_mode, sub_mode = px4_modes.decode_custom_mode(message.custom_mode)
        restored = t.link_lost
        self.stats.heartbeats_in += 1
        self._telemetry = replace(
            t, connected=True, link_lost=False, heartbeat_time_s=now,
            armed=bool(message.base_mode & px4_modes.FLAG_SAFETY_ARMED),
            main_mode=main_mode, sub_mode=sub_mode, mode=px4_modes.mode_name(main_mode, sub_mode),
            system_status=message.system_status, autopilot_system=src[0], autopilot_component=src[1])
        if not t.connected:
            self._log("autopilot heartbeat: system %d component %d, mode %s"
                      % (src[0], src[1], self._telemetry.mode))
        if restored:
            self._log("link restored")
            if self._on_link_restored is not None:
                threading.Thread(target=self._on_link_restored, daemon=True).start()

    def _count_sequence(self, src, seq: int) -> None:
        last = self._last_seq.get(src)
        if last is not None:
            gap = (seq - last - 1) % 256
            if gap < 128:
                self.stats.sequence_gaps += gap
        self._last_seq[src] = seq
