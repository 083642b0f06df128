"""PX4's commander as the emulator models it (v1.14 `Commander.cpp`, `HealthAndArmingChecks`, the navigator's
command handling): commands and their COMMAND_ACK, arming, mode changes, failsafes, land detection.

Results follow PX4 v1.14: a refused arm, disarm or mode change is TEMPORARILY_REJECTED with the reason in a
STATUSTEXT first; an unknown command is UNSUPPORTED. Parameters that are NaN or infinite where a value is
needed are refused (DENIED, FAILED for message requests), where PX4 would convert them with undefined C
behaviour; where PX4 reads NaN as "not given" (take-off altitude, reposition coordinates, yaw), so does the
emulator. Commands addressed to another system or component are answered FAILED and not executed, and
commands from this vehicle's own system and component id are ignored (PX4's mavlink_receiver rules).
"""
import math
from typing import Callable, Dict, Optional, Tuple

from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_environments import frames
from uav4pe_environments import vocabulary as V
from uav4pe_hardware import px4_modes
from .geodesy import valid_lat_lon
from .modes import GLOBAL_RELATIVE_FRAMES, finite, mode_name_px4

R = mavlink2
FORCE_MAGIC = 21196
INT32_MAX = 2 ** 31 - 1
TAKEOFF_HEIGHT_M = 0.2     # above this the vehicle counts as flying (the uavasr emulator's threshold)
GROUND_HEIGHT_M = 0.05
MANUAL_MODES = (px4_modes.MAIN_MANUAL, px4_modes.MAIN_ALTCTL, px4_modes.MAIN_POSCTL, px4_modes.MAIN_ACRO,
                px4_modes.MAIN_STABILIZED, px4_modes.MAIN_RATTITUDE)
CAN_NOT_ARM_IN = (V.MODE_AUTO_LAND, V.MODE_AUTO_RTL)


def c_int(value: float) -> int:
    """A float converted to int the way PX4's C++ does on x86: truncation, and INT32_MIN when out of range."""
    if not finite(value) or not -2.0 ** 31 <= value < 2.0 ** 31:
        return -2 ** 31
    return int(value)


def c_lround(value: float) -> int:
    """C's lroundf for a finite value: halves round away from zero (Python's round() goes to even)."""
    return int(math.copysign(math.floor(abs(value) + 0.5), value))


class Commander:
    """Commands, arming, modes and failsafes of the emulated vehicle `v` (a Px4Emulator)."""

    def __init__(self, vehicle):
        self.v = vehicle
        self.armed_sim_s = 0.0
        self.touchdown_sim_s: Optional[float] = None
        self.failsafe_sim_s = 0.0
        self.battery_warned = 0
        self.home_set_manually = False
        self._after_ack: Optional[Callable[[], None]] = None
        self._handlers: Dict[int, Callable] = {
            R.MAV_CMD_COMPONENT_ARM_DISARM: self._cmd_arm_disarm,
            R.MAV_CMD_DO_SET_MODE: self._cmd_set_mode,
            R.MAV_CMD_NAV_TAKEOFF: self._cmd_takeoff,
            R.MAV_CMD_NAV_LAND: self._cmd_land,
            R.MAV_CMD_NAV_RETURN_TO_LAUNCH: self._cmd_rtl,
            R.MAV_CMD_DO_REPOSITION: self._cmd_reposition,
            R.MAV_CMD_DO_CHANGE_ALTITUDE: self._cmd_change_altitude,
            R.MAV_CMD_DO_CHANGE_SPEED: self._cmd_change_speed,
            R.MAV_CMD_DO_SET_HOME: self._cmd_set_home,
            R.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN: self._cmd_reboot,
            R.MAV_CMD_DO_MOTOR_TEST: self._cmd_motor_test,
            R.MAV_CMD_DO_FLIGHTTERMINATION: self._cmd_flight_termination,
            R.MAV_CMD_MISSION_START: self._cmd_mission_start,
            R.MAV_CMD_DO_SET_MISSION_CURRENT: self._cmd_set_mission_current,
        }

    # ------------------------------------------------------------------ command dispatch
    def on_command(self, m, now: float, is_int: bool) -> None:
        v = self.v
        system, component = m.get_srcSystem(), m.get_srcComponent()
        if (system, component) == (v.config.system_id, v.config.component_id):
            return  # PX4: "ignoring CMD with same SYS/COMP ID"
        own_component = m.target_component in (v.config.component_id, 0)
        target_ok = m.target_system == v.config.system_id and own_component
        if m.command in (R.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, R.MAV_CMD_REQUEST_PROTOCOL_VERSION):
            target_ok = m.target_system in (0, v.config.system_id)
        if not target_ok:
            self.ack(m.command, R.MAV_RESULT_FAILED, system, component)
            return
        if is_int:
            lat = math.nan if m.x == INT32_MAX else m.x / 1e7
            lon = math.nan if m.y == INT32_MAX else m.y / 1e7
            params = (m.param1, m.param2, m.param3, m.param4, lat, lon, m.z)
            frame = m.frame
        else:
            params = (m.param1, m.param2, m.param3, m.param4, m.param5, m.param6, m.param7)
            frame = R.MAV_FRAME_GLOBAL
        handler = self._handlers.get(m.command)
        if handler is not None:
            result = handler(params, now, frame)
        else:
            result = v.telemetry.command(m.command, params, now)
        self.ack(m.command, result, system, component)
        if self._after_ack is not None:
            action, self._after_ack = self._after_ack, None
            action()

    def ack(self, command: int, result: int, system: int, component: int) -> None:
        self.v.emit(R.MAVLink_command_ack_message(command, result, 0, 0, system, component))

    def on_set_mode(self, m, now: float) -> None:
        """The legacy SET_MODE message: PX4 turns it into DO_SET_MODE (and answers it with a COMMAND_ACK)."""
        v = self.v
        if m.target_system not in (0, v.config.system_id):
            return
        base_mode = m.base_mode
        main_mode, sub_mode = px4_modes.decode_custom_mode(m.custom_mode)
        result = self._set_mode_from_fields(base_mode, main_mode, sub_mode, now)
        self.ack(R.MAV_CMD_DO_SET_MODE, result, m.get_srcSystem(), m.get_srcComponent())

    # ------------------------------------------------------------------ commands
    def _cmd_arm_disarm(self, p, now, frame) -> int:
        if not finite(p[0]) or c_lround(p[0]) not in (0, 1):
            self.v.statustext(R.MAV_SEVERITY_CRITICAL, "Unsupported ARM_DISARM param: %.3f" % p[0])
            return R.MAV_RESULT_DENIED
        forced = finite(p[1]) and c_lround(p[1]) == FORCE_MAGIC
        if c_lround(p[0]) == 1:
            # PX4 runs the arming checks for every external arm command, forced or not
            return self.arm(now)
        return self.disarm(forced=forced, reason="Disarmed by external command")

    def _cmd_set_mode(self, p, now, frame) -> int:
        if not finite(p[0]) or not finite(p[1]):
            return R.MAV_RESULT_DENIED
        sub = c_int(p[2]) & 0xFF if finite(p[2]) else 0
        return self._set_mode_from_fields(c_int(p[0]) & 0xFF, c_int(p[1]) & 0xFF, sub, now)

    def _set_mode_from_fields(self, base_mode: int, main_mode: int, sub_mode: int, now: float) -> int:
        if base_mode & px4_modes.FLAG_CUSTOM_MODE_ENABLED:
            if main_mode == px4_modes.MAIN_AUTO and sub_mode == 0:
                sub_mode = px4_modes.SUB_AUTO_MISSION          # PX4: AUTO without a sub-mode is MISSION
            return self.request_mode(main_mode, sub_mode, now)
        if base_mode & px4_modes.FLAG_AUTO_ENABLED:
            return self.request_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_MISSION, now)
        if base_mode & px4_modes.FLAG_MANUAL_INPUT_ENABLED:
            main = px4_modes.MAIN_POSCTL if base_mode & px4_modes.FLAG_GUIDED_ENABLED else (
                px4_modes.MAIN_STABILIZED if base_mode & px4_modes.FLAG_STABILIZE_ENABLED else px4_modes.MAIN_MANUAL)
            return self.request_mode(main, 0, now)
        return R.MAV_RESULT_ACCEPTED      # PX4: no mode named, nothing to change

    def _cmd_takeoff(self, p, now, frame) -> int:
        v = self.v
        current_z = v.dynamics.position_enu_m[2]
        if finite(p[6]):
            altitude = v.enu_z_of(p[6], relative=frame in GLOBAL_RELATIVE_FRAMES)
            if altitude < current_z:
                v.statustext(R.MAV_SEVERITY_CRITICAL, "Already higher than takeoff altitude")
                altitude = current_z
        else:
            altitude = v.home_enu[2] + v.params["MIS_TAKEOFF_ALT"]
        result = self.request_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_TAKEOFF, now)
        if result == R.MAV_RESULT_ACCEPTED:
            v.navigator.start_takeoff(altitude)
        return result

    def _cmd_land(self, p, now, frame) -> int:
        result = self.request_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LAND, now)
        if result == R.MAV_RESULT_ACCEPTED:
            self.v.statustext(R.MAV_SEVERITY_INFO, "Landing at current position")
        return result

    def _cmd_rtl(self, p, now, frame) -> int:
        result = self.request_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_RTL, now)
        if result == R.MAV_RESULT_ACCEPTED:
            self.v.statustext(R.MAV_SEVERITY_INFO, "Returning to launch")
        return result

    def _goal(self, p, frame) -> Tuple[Optional[Tuple[float, float, float]], Optional[str]]:
        """The ENU point of a reposition (NaN coordinates keep the current ones), or why it is refused."""
        v = self.v
        x, y, z = v.dynamics.position_enu_m
        lat, lon, alt = p[4], p[5], p[6]
        if finite(lat) and finite(lon):
            if not valid_lat_lon(lat, lon):
                return None, "Reposition refused: %.7f, %.7f is not a position" % (lat, lon)
            north, east = v.projection.project(lat, lon)
            x, y = east, north
        if finite(alt):
            z = v.enu_z_of(alt, relative=frame in GLOBAL_RELATIVE_FRAMES)
        return (x, y, z), None

    def _cmd_reposition(self, p, now, frame) -> int:
        flags = c_int(p[1]) & 0xFFFFFFFF
        if not flags & 1 or flags & ~1:
            return R.MAV_RESULT_UNSUPPORTED      # PX4 only repositions together with the switch to Hold
        goal, problem = self._goal(p, frame)
        if problem:
            self.v.statustext(R.MAV_SEVERITY_CRITICAL, problem)
            return R.MAV_RESULT_DENIED
        result = self.request_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER, now)
        if result == R.MAV_RESULT_ACCEPTED and self.v.armed:   # PX4's navigator: only while armed
            yaw = frames.yaw_ned_to_enu(p[3]) if finite(p[3]) else None
            speed = p[0] if finite(p[0]) and p[0] > 0 else None
            self.v.navigator.reposition(goal, yaw, speed)
        return result

    def _cmd_change_altitude(self, p, now, frame) -> int:
        result = self.request_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER, now)
        if result == R.MAV_RESULT_ACCEPTED and self.v.armed and finite(p[0]):
            x, y, _ = self.v.navigator.hold_enu
            self.v.navigator.reposition((x, y, self.v.enu_z_of(p[0], relative=False)), None, None)
        return result

    def _cmd_change_speed(self, p, now, frame) -> int:
        nav = self.v.navigator
        nav.cruise_override_mps = p[1] if finite(p[1]) and p[1] > 0 else None
        return R.MAV_RESULT_ACCEPTED

    def _cmd_set_home(self, p, now, frame) -> int:
        v = self.v
        if v.params["COM_HOME_EN"] != 1:
            return R.MAV_RESULT_DENIED
        if finite(p[0]) and p[0] > 0.5:
            v.set_home_here()
            self.home_set_manually = True
            return R.MAV_RESULT_ACCEPTED
        lat, lon, alt = p[4], p[5], p[6]
        if not (finite(lat) and finite(lon) and finite(alt)) or not valid_lat_lon(lat, lon):
            return R.MAV_RESULT_DENIED
        yaw = math.radians(p[3]) if finite(p[3]) else None
        v.set_home(lat, lon, alt, yaw)
        self.home_set_manually = True
        return R.MAV_RESULT_ACCEPTED

    def _cmd_reboot(self, p, now, frame) -> int:
        action = c_int(p[0])
        if action == 0:
            return R.MAV_RESULT_ACCEPTED
        if action == 1 and not self.v.armed:
            self._after_ack = lambda: self.v.reboot(now)    # PX4 answers first, then reboots
            return R.MAV_RESULT_ACCEPTED
        return R.MAV_RESULT_DENIED

    def _cmd_motor_test(self, p, now, frame) -> int:
        v = self.v
        if v.armed or v.params["COM_MOT_TEST_EN"] != 1:
            return R.MAV_RESULT_DENIED
        if c_int(p[1] + 0.5 if finite(p[1]) else p[1]) != 0:      # only MOTOR_TEST_THROTTLE_PERCENT
            return R.MAV_RESULT_UNSUPPORTED
        if c_int(p[4] + 0.5 if finite(p[4]) else p[4]) > 1:      # one motor at a time
            return R.MAV_RESULT_UNSUPPORTED
        return R.MAV_RESULT_ACCEPTED        # the emulated motors do not spin: nothing else happens

    def _cmd_flight_termination(self, p, now, frame) -> int:
        if not (finite(p[0]) and p[0] > 0.5) or not self.v.armed:
            return R.MAV_RESULT_DENIED
        self.disarm(forced=True, reason="Flight termination active")
        return R.MAV_RESULT_ACCEPTED

    def _cmd_mission_start(self, p, now, frame) -> int:
        missions = self.v.missions
        if not missions.items:
            self.v.statustext(R.MAV_SEVERITY_CRITICAL, "Mission start denied! No valid mission")
            return R.MAV_RESULT_DENIED
        if not (finite(p[0]) and -1 <= p[0] < len(missions.items)):
            return R.MAV_RESULT_DENIED
        if p[0] >= 0:
            missions.set_current(int(p[0]))
        if (self.request_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_MISSION, now) == R.MAV_RESULT_ACCEPTED
                and self.arm(now, reason="Armed by mission start") == R.MAV_RESULT_ACCEPTED):
            return R.MAV_RESULT_ACCEPTED
        return R.MAV_RESULT_TEMPORARILY_REJECTED

    def _cmd_set_mission_current(self, p, now, frame) -> int:
        if finite(p[0]) and self.v.missions.set_current(int(p[0])):
            return R.MAV_RESULT_ACCEPTED
        return R.MAV_RESULT_FAILED

    # ------------------------------------------------------------------ arming
    def offboard_available(self, now: float) -> bool:
        """PX4 v1.14 offboardCheck: a setpoint that controls something arrived within COM_OF_LOSS_T."""
        last = self.v.navigator.last_setpoint_s
        return last is not None and now - last < self.v.params["COM_OF_LOSS_T"]

    def arm(self, now: float, reason: str = "Armed by external command") -> int:
        v = self.v
        if v.armed:
            return R.MAV_RESULT_ACCEPTED
        if v.battery < v.params["BAT_LOW_THR"]:
            v.statustext(R.MAV_SEVERITY_CRITICAL, "Arming denied: low battery (%d%%)" % round(100 * v.battery))
            return R.MAV_RESULT_TEMPORARILY_REJECTED
        if v.main_mode == px4_modes.MAIN_OFFBOARD and not self.offboard_available(now):
            v.statustext(R.MAV_SEVERITY_CRITICAL, "Arming denied: offboard signal lost")
            return R.MAV_RESULT_TEMPORARILY_REJECTED
        if v.mode in CAN_NOT_ARM_IN:
            v.statustext(R.MAV_SEVERITY_CRITICAL, "Arming denied: not in a takeoff-capable mode")
            return R.MAV_RESULT_TEMPORARILY_REJECTED
        v.armed = True
        self.armed_sim_s = v.sim_time_s
        self.touchdown_sim_s = None
        v.failsafe = ""
        v.navigator.hold_here()
        v.navigator.mission.restart_item()
        if v.params["COM_HOME_EN"] == 1 and not self.home_set_manually:
            v.set_home_here()     # PX4 sets home where the vehicle arms
        v.statustext(R.MAV_SEVERITY_INFO, reason)
        return R.MAV_RESULT_ACCEPTED

    def disarm(self, forced: bool, reason: str) -> int:
        v = self.v
        if not v.armed:
            return R.MAV_RESULT_ACCEPTED
        if v.in_air and not forced:
            v.statustext(R.MAV_SEVERITY_CRITICAL, "Disarming denied: not landed")
            return R.MAV_RESULT_TEMPORARILY_REJECTED
        v.armed = False
        v.failsafe = ""
        v.battery_model.on_disarm()
        v.navigator.hold_here()
        v.missions.on_disarmed()
        v.statustext(R.MAV_SEVERITY_INFO, reason)
        return R.MAV_RESULT_ACCEPTED

    # ------------------------------------------------------------------ modes
    def request_mode(self, main_mode: int, sub_mode: int, now: float) -> int:
        """A mode change asked for over MAVLink, with PX4's availability checks."""
        v = self.v
        name = px4_modes.mode_name(main_mode, sub_mode)
        if main_mode == px4_modes.MAIN_AUTO and sub_mode not in (
                px4_modes.SUB_AUTO_TAKEOFF, px4_modes.SUB_AUTO_LOITER, px4_modes.SUB_AUTO_MISSION,
                px4_modes.SUB_AUTO_RTL, px4_modes.SUB_AUTO_LAND):
            v.statustext(R.MAV_SEVERITY_CRITICAL, "Unsupported auto mode")
            return R.MAV_RESULT_TEMPORARILY_REJECTED
        available = not name.startswith("UNKNOWN") and main_mode not in MANUAL_MODES   # no RC: no manual modes
        if main_mode == px4_modes.MAIN_OFFBOARD:
            available = self.offboard_available(now)
        if name == V.MODE_AUTO_MISSION:
            available = bool(v.missions.items)
        if not available:
            v.statustext(R.MAV_SEVERITY_CRITICAL, "Switching to %s is currently not available"
                         % mode_name_px4(main_mode, sub_mode))
            return R.MAV_RESULT_TEMPORARILY_REJECTED
        if name != v.mode:
            self.switch_mode(name)
            if v.failsafe and name not in (V.MODE_AUTO_LOITER, V.MODE_AUTO_LAND):
                v.failsafe = ""        # the user took over
        return R.MAV_RESULT_ACCEPTED

    def switch_mode(self, name: str, hold: bool = True) -> None:
        """Change mode without checks (the emulator's own transitions and accepted requests)."""
        v = self.v
        v.main_mode, v.sub_mode = px4_modes.MODES[name]
        nav = v.navigator
        if hold:
            nav.hold_here()
        if name == V.MODE_AUTO_TAKEOFF:
            nav.start_takeoff(v.home_enu[2] + v.params["MIS_TAKEOFF_ALT"])
        elif name == V.MODE_AUTO_RTL:
            nav.start_rtl()
        elif name == V.MODE_AUTO_MISSION:
            nav.mission.restart_item()
        v.log("mode %s" % name)

    # ------------------------------------------------------------------ rules run by advance()
    def wall_clock_rules(self, now: float) -> None:
        """Offboard loss (PX4 measures COM_OF_LOSS_T on the companion's clock)."""
        v = self.v
        if v.armed and v.main_mode == px4_modes.MAIN_OFFBOARD and not self.offboard_available(now):
            self.switch_mode(V.MODE_AUTO_LOITER)
            v.failsafe = "offboard_loss"
            self.failsafe_sim_s = v.sim_time_s
            v.statustext(R.MAV_SEVERITY_CRITICAL, "Failsafe: offboard signal lost, holding")

    def physics_rules(self) -> None:
        """Failsafe follow-up, battery warnings and actions, land detection and auto-disarm (physics time)."""
        v = self.v
        if (v.failsafe == "offboard_loss" and v.mode == V.MODE_AUTO_LOITER
                and v.sim_time_s - self.failsafe_sim_s >= v.params["COM_FAIL_ACT_T"]):
            self.switch_mode(V.MODE_AUTO_LAND)
            v.failsafe = "offboard_loss_land"
            v.statustext(R.MAV_SEVERITY_CRITICAL, "Failsafe: landing")
        self._battery_rules()
        self._landing_rules()

    def _battery_rules(self) -> None:
        v = self.v
        level = v.battery_model.warning_level()
        if level > self.battery_warned:
            texts = {1: "Low battery level! Return advised", 2: "Critical battery level! Land now",
                     3: "Dangerous battery level! Landing"}
            v.statustext(R.MAV_SEVERITY_CRITICAL if level > 1 else R.MAV_SEVERITY_WARNING, texts[level])
            action = v.params["COM_LOW_BAT_ACT"]
            if v.armed and v.in_air and level >= 2 and action in (2, 3) and v.mode != V.MODE_AUTO_LAND:
                self.switch_mode(V.MODE_AUTO_LAND)
                v.failsafe = "battery"
        if level > self.battery_warned or level == 0:
            self.battery_warned = level

    def _landing_rules(self) -> None:
        v = self.v
        z = v.dynamics.position_enu_m[2]
        vz = v.dynamics.velocity_enu_mps[2]
        if v.in_air:
            if z <= GROUND_HEIGHT_M and abs(vz) < 0.3:
                v.in_air = False
                self.touchdown_sim_s = v.sim_time_s
                v.statustext(R.MAV_SEVERITY_INFO, "Landing detected")
            return
        if not v.armed:
            return
        if z > TAKEOFF_HEIGHT_M:
            v.in_air = True
            self.touchdown_sim_s = None
            return
        if self.touchdown_sim_s is not None:
            delay = v.params["COM_DISARM_LAND"]
            if delay >= 0 and v.sim_time_s - self.touchdown_sim_s >= delay:
                self.disarm(forced=True, reason="Disarmed by landing")
        else:
            delay = v.params["COM_DISARM_PRFLT"]
            if delay >= 0 and v.sim_time_s - self.armed_sim_s >= delay:
                self.disarm(forced=True, reason="Disarmed by auto preflight disarming")

    def landed_state(self) -> int:
        v = self.v
        if not v.in_air:
            if v.armed and (v.mode == V.MODE_AUTO_TAKEOFF or v.dynamics.position_enu_m[2] > GROUND_HEIGHT_M):
                return R.MAV_LANDED_STATE_TAKEOFF
            return R.MAV_LANDED_STATE_ON_GROUND
        if v.navigator.landing():
            return R.MAV_LANDED_STATE_LANDING
        return R.MAV_LANDED_STATE_IN_AIR
