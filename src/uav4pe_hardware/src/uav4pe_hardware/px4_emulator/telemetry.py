"""The telemetry streams of PX4 SITL's onboard link (v1.14 `mavlink_main.cpp`, MAVLINK_MODE_ONBOARD), STATUSTEXT,
and the message requests (MAV_CMD_SET_MESSAGE_INTERVAL, GET_MESSAGE_INTERVAL, REQUEST_MESSAGE and the older
REQUEST_AUTOPILOT_CAPABILITIES / GET_HOME_POSITION). A request for a message the emulator does not produce is
DENIED (PROTOCOL_VERSION is not in the MAVLink dialect of the pinned pymavlink, so it is one of them).

All streams share one estimate per tick (truth plus the configured position noise), so LOCAL_POSITION_NED,
ODOMETRY, GLOBAL_POSITION_INT, GPS_RAW_INT and ALTITUDE agree as PX4's do. STATUSTEXT: texts up to PX4's 127-byte
log buffer (126 characters) in 50-byte chunks with an id and chunk_seq (id 0 for a one-chunk text, as MAVLink
asks); longer texts are cut at 126.
"""
import math
from typing import Dict, List

import numpy as np
from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_environments import frames
from uav4pe_environments import vocabulary as V
from uav4pe_hardware import px4_modes

c = mavlink2

# PX4 v1.14's onboard-mode stream rates (Hz). GPS_RAW_INT is "unlimited" there (every GPS sample); the emulated
# receiver delivers 10 samples per second. MISSION_CURRENT is the mission manager's 1 Hz report.
DEFAULT_RATES_HZ: Dict[str, float] = {
    "HEARTBEAT": 1.0, "ATTITUDE": 100.0, "ATTITUDE_QUATERNION": 50.0, "LOCAL_POSITION_NED": 30.0,
    "ODOMETRY": 30.0, "GLOBAL_POSITION_INT": 50.0, "GPS_RAW_INT": 10.0, "ALTITUDE": 10.0, "VFR_HUD": 10.0,
    "EXTENDED_SYS_STATE": 5.0, "SYS_STATUS": 5.0, "BATTERY_STATUS": 0.5, "POSITION_TARGET_LOCAL_NED": 10.0,
    "POSITION_TARGET_GLOBAL_INT": 10.0, "HOME_POSITION": 0.5, "ESTIMATOR_STATUS": 1.0,
}
MESSAGE_IDS = {name: getattr(c, "MAVLINK_MSG_ID_" + name) for name in DEFAULT_RATES_HZ}
MESSAGE_NAMES = {msg_id: name for name, msg_id in MESSAGE_IDS.items()}
STATUSTEXT_MAX = 126
STATUSTEXT_CHUNK = 50

_SENSORS = (c.MAV_SYS_STATUS_SENSOR_3D_GYRO | c.MAV_SYS_STATUS_SENSOR_3D_ACCEL | c.MAV_SYS_STATUS_SENSOR_3D_MAG
            | c.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE | c.MAV_SYS_STATUS_SENSOR_GPS
            | c.MAV_SYS_STATUS_SENSOR_BATTERY | c.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS | c.MAV_SYS_STATUS_AHRS)
_ESTIMATOR_GOOD = (c.ESTIMATOR_ATTITUDE | c.ESTIMATOR_VELOCITY_HORIZ | c.ESTIMATOR_VELOCITY_VERT
                   | c.ESTIMATOR_POS_HORIZ_REL | c.ESTIMATOR_POS_HORIZ_ABS | c.ESTIMATOR_POS_VERT_ABS
                   | c.ESTIMATOR_PRED_POS_HORIZ_REL | c.ESTIMATOR_PRED_POS_HORIZ_ABS)
_VISION_RECENT_S = 1.0
_NAN21 = [math.nan] * 21


def _i32(value: float) -> int:
    return int(max(-2 ** 31, min(2 ** 31 - 1, round(value))))


class Telemetry:
    """Stream schedule and message builders of the emulated vehicle `v` (a Px4Emulator)."""

    def __init__(self, vehicle, rates_hz: Dict[str, float], now: float):
        self.v = vehicle
        self.rates_hz = dict(DEFAULT_RATES_HZ)
        self.rates_hz.update(rates_hz)
        self._next_s = {name: now for name in self.rates_hz}
        self._statustext_id = 0

    # ------------------------------------------------------------------ schedule
    def reset(self, now: float) -> None:
        self._next_s = {name: now for name in self.rates_hz}

    def due(self, now: float) -> List:
        out = []
        for name, rate in self.rates_hz.items():
            if rate <= 0:
                self._next_s[name] = now + 1.0
                continue
            if now < self._next_s[name]:
                continue
            out.append(self.message(name, now))
            period = 1.0 / rate
            self._next_s[name] = max(self._next_s[name] + period, now - period)
        return out

    def next_due_s(self) -> float:
        return min(self._next_s.values())

    def command(self, command: int, p, now: float) -> int:
        """The message-request commands; UNSUPPORTED for every other command (PX4's commander default)."""
        if command == c.MAV_CMD_SET_MESSAGE_INTERVAL:
            return self._set_interval(p[0], p[1], now)
        if command == c.MAV_CMD_GET_MESSAGE_INTERVAL:
            if not math.isfinite(p[0]) or int(p[0]) not in MESSAGE_NAMES:
                return c.MAV_RESULT_FAILED
            rate = self.rates_hz[MESSAGE_NAMES[int(p[0])]]
            self.v.emit(c.MAVLink_message_interval_message(int(p[0]), int(1e6 / rate) if rate > 0 else -1))
            return c.MAV_RESULT_ACCEPTED
        if command == c.MAV_CMD_REQUEST_MESSAGE:
            if not math.isfinite(p[0]):
                return c.MAV_RESULT_FAILED
            return self._send_requested(int(p[0]), now)
        if command == c.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            return self._send_requested(c.MAVLINK_MSG_ID_AUTOPILOT_VERSION, now)
        if command == c.MAV_CMD_GET_HOME_POSITION:
            return self._send_requested(c.MAVLINK_MSG_ID_HOME_POSITION, now)
        return c.MAV_RESULT_UNSUPPORTED

    def _set_interval(self, msg_id: float, interval_us: float, now: float) -> int:
        if not (math.isfinite(msg_id) and math.isfinite(interval_us)) or int(msg_id) not in MESSAGE_NAMES:
            return c.MAV_RESULT_FAILED
        name = MESSAGE_NAMES[int(msg_id)]
        if interval_us == 0:
            rate = DEFAULT_RATES_HZ[name]
        elif interval_us < 0:
            rate = 0.0
        else:
            rate = min(1e6 / interval_us, 1000.0)
        self.rates_hz[name] = rate
        self._next_s[name] = now
        return c.MAV_RESULT_ACCEPTED

    def _send_requested(self, msg_id: int, now: float) -> int:
        if msg_id == c.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            self.v.emit(self.autopilot_version())
        elif msg_id == c.MAVLINK_MSG_ID_MISSION_CURRENT:
            self.v.emit(self.v.missions.current_message())
        elif msg_id in MESSAGE_NAMES:
            self.v.emit(self.message(MESSAGE_NAMES[msg_id], now))
        else:
            return c.MAV_RESULT_DENIED
        return c.MAV_RESULT_ACCEPTED

    # ------------------------------------------------------------------ STATUSTEXT
    def statustext(self, severity: int, text: str) -> List:
        data = text.encode("utf-8", "replace")[:STATUSTEXT_MAX]
        chunks = [data[i:i + STATUSTEXT_CHUNK] for i in range(0, max(1, len(data)), STATUSTEXT_CHUNK)]
        if len(chunks) == 1:
            return [c.MAVLink_statustext_message(severity, chunks[0], 0, 0)]
        self._statustext_id = self._statustext_id % 65535 + 1
        return [c.MAVLink_statustext_message(severity, chunk, self._statustext_id, seq)
                for seq, chunk in enumerate(chunks)]

    # ------------------------------------------------------------------ builders
    def message(self, name: str, now: float):
        return getattr(self, "_" + name.lower())(now)

    def _heartbeat(self, now):
        v = self.v
        base = (px4_modes.FLAG_CUSTOM_MODE_ENABLED | px4_modes.FLAG_AUTO_ENABLED | px4_modes.FLAG_GUIDED_ENABLED
                | px4_modes.FLAG_STABILIZE_ENABLED)
        if v.armed:
            base |= px4_modes.FLAG_SAFETY_ARMED
        status = c.MAV_STATE_CRITICAL if v.failsafe else c.MAV_STATE_ACTIVE if v.armed else c.MAV_STATE_STANDBY
        return c.MAVLink_heartbeat_message(c.MAV_TYPE_QUADROTOR, c.MAV_AUTOPILOT_PX4, base,
                                           px4_modes.encode_custom_mode(v.main_mode, v.sub_mode), status, 3)

    def _local_position_ned(self, now):
        x, y, z = frames.enu_to_ned(*self.v.estimate_enu)
        vx, vy, vz = frames.enu_to_ned(*self.v.dynamics.velocity_enu_mps)
        return c.MAVLink_local_position_ned_message(self.v.boot_ms(now), x, y, z, vx, vy, vz)

    def _attitude(self, now):
        roll, pitch, yaw = self.v.attitude_frd_ned
        p, q, r = self.v.body_rates_frd
        return c.MAVLink_attitude_message(self.v.boot_ms(now), roll, pitch, yaw, p, q, r)

    def _attitude_quaternion(self, now):
        w, x, y, z = frames.euler_to_quaternion(*self.v.attitude_frd_ned)
        p, q, r = self.v.body_rates_frd
        return c.MAVLink_attitude_quaternion_message(self.v.boot_ms(now), w, x, y, z, p, q, r, [0.0] * 4)

    def _odometry(self, now):
        v = self.v
        x, y, z = frames.enu_to_ned(*v.estimate_enu)
        roll, pitch, yaw = v.attitude_frd_ned
        q = frames.euler_to_quaternion(roll, pitch, yaw)
        velocity_body = _ned_to_body(frames.enu_to_ned(*v.dynamics.velocity_enu_mps), roll, pitch, yaw)
        pose_cov = list(_NAN21)
        velocity_cov = list(_NAN21)
        for i in (0, 6, 11):
            pose_cov[i] = max(v.config.position_noise_std_m, 0.01) ** 2
            velocity_cov[i] = 0.01
        for i in (15, 18, 20):
            pose_cov[i] = 1e-4
        return c.MAVLink_odometry_message(v.boot_us(now), c.MAV_FRAME_LOCAL_NED, c.MAV_FRAME_BODY_FRD, x, y, z, q,
                                          *velocity_body, *v.body_rates_frd, pose_cov, velocity_cov, 0,
                                          c.MAV_ESTIMATOR_TYPE_AUTOPILOT, 100)

    def _global_position_int(self, now):
        v = self.v
        lat, lon, alt = v.global_estimate()
        ve, vn, vu = v.dynamics.velocity_enu_mps
        heading = math.degrees(frames.yaw_enu_to_ned(v.dynamics.yaw_enu_rad)) % 360.0
        return c.MAVLink_global_position_int_message(
            v.boot_ms(now), _i32(lat * 1e7), _i32(lon * 1e7), _i32(alt * 1000), _i32((alt - v.home_alt_m) * 1000),
            _i32(vn * 100), _i32(ve * 100), _i32(-vu * 100), int(heading * 100) % 36000)

    def _gps_raw_int(self, now):
        v = self.v
        lat, lon, alt = v.global_estimate()
        ve, vn, _ = v.dynamics.velocity_enu_mps
        speed = math.hypot(ve, vn)
        cog = int(math.degrees(math.atan2(ve, vn)) % 360.0 * 100) % 36000 if speed > 0.05 else 65535
        return c.MAVLink_gps_raw_int_message(v.boot_us(now), c.GPS_FIX_TYPE_3D_FIX, _i32(lat * 1e7),
                                             _i32(lon * 1e7), _i32(alt * 1000), 80, 120, int(speed * 100), cog, 12,
                                             _i32(alt * 1000), 500, 800, 250, 0, 0)

    def _altitude(self, now):
        v = self.v
        _, _, alt = v.global_estimate()
        local_up = v.estimate_enu[2]
        return c.MAVLink_altitude_message(v.boot_us(now), alt, alt, local_up, alt - v.home_alt_m, math.nan,
                                          math.nan)

    def _vfr_hud(self, now):
        v = self.v
        ve, vn, vu = v.dynamics.velocity_enu_mps
        speed = math.hypot(ve, vn)
        heading = int(round(math.degrees(frames.yaw_enu_to_ned(v.dynamics.yaw_enu_rad)))) % 360
        throttle = 50 if v.armed else 0
        return c.MAVLink_vfr_hud_message(speed, speed, heading, throttle, v.global_estimate()[2], vu)

    def _extended_sys_state(self, now):
        return c.MAVLink_extended_sys_state_message(c.MAV_VTOL_STATE_MC, self.v.landed_state())

    def _sys_status(self, now):
        v = self.v
        present = _SENSORS | c.MAV_SYS_STATUS_PREARM_CHECK
        if v.vision_recent(now, _VISION_RECENT_S):
            present |= c.MAV_SYS_STATUS_SENSOR_VISION_POSITION
        health = present
        # the pre-arm bit is what ground stations read (MAVSDK's is_armable, QGroundControl's "Ready To Fly")
        if v.battery < v.params["BAT_LOW_THR"]:
            health &= ~(c.MAV_SYS_STATUS_SENSOR_BATTERY | c.MAV_SYS_STATUS_PREARM_CHECK)
        current_ca = 1000 if v.armed else 50
        return c.MAVLink_sys_status_message(present, present, health, 200, int(v.battery_model.voltage_v() * 1000),
                                            current_ca, int(round(100 * v.battery)), 0, 0, 0, 0, 0, 0)

    def _battery_status(self, now):
        v = self.v
        cells = int(v.params["BAT1_N_CELLS"])
        cell_mv = int(v.battery_model.voltage_v() / cells * 1000)
        voltages = [cell_mv] * min(cells, 10) + [0xFFFF] * (10 - min(cells, 10))
        capacity = v.params["BAT1_CAPACITY"]
        return c.MAVLink_battery_status_message(
            0, c.MAV_BATTERY_FUNCTION_ALL, c.MAV_BATTERY_TYPE_LIPO, 2500, voltages, 1000 if v.armed else 50,
            _i32(max(0.0, capacity) * (1.0 - v.battery)), -1, int(round(100 * v.battery)), 0,
            self._charge_state(), [0, 0, 0, 0], 0, 0)

    def _charge_state(self) -> int:
        return (c.MAV_BATTERY_CHARGE_STATE_OK, c.MAV_BATTERY_CHARGE_STATE_LOW, c.MAV_BATTERY_CHARGE_STATE_CRITICAL,
                c.MAV_BATTERY_CHARGE_STATE_EMERGENCY)[self.v.battery_model.warning_level()]

    def _target(self):
        nav = self.v.navigator
        sp = nav.offboard if self.v.mode == V.MODE_OFFBOARD else None
        kind = sp.kind if sp is not None else "position"
        vector = nav.target_enu if kind in ("position", "velocity") else self.v.dynamics.velocity_enu_mps
        return ("position" if kind == "position" else "velocity"), vector, nav.target_yaw

    def _position_target_local_ned(self, now):
        kind, vector, yaw = self._target()
        x, y, z = frames.enu_to_ned(*vector)
        yaw_ned = frames.yaw_enu_to_ned(yaw)
        if kind == "position":
            return c.MAVLink_position_target_local_ned_message(self.v.boot_ms(now), c.MAV_FRAME_LOCAL_NED, 2552,
                                                               x, y, z, 0, 0, 0, 0, 0, 0, yaw_ned, 0)
        return c.MAVLink_position_target_local_ned_message(self.v.boot_ms(now), c.MAV_FRAME_LOCAL_NED, 2503,
                                                           0, 0, 0, x, y, z, 0, 0, 0, yaw_ned, 0)

    def _position_target_global_int(self, now):
        v = self.v
        kind, vector, yaw = self._target()
        yaw_ned = frames.yaw_enu_to_ned(yaw)
        if kind == "position":
            lat, lon = v.projection.reproject(vector[1], vector[0])
            return c.MAVLink_position_target_global_int_message(
                v.boot_ms(now), c.MAV_FRAME_GLOBAL_INT, 2552, _i32(lat * 1e7), _i32(lon * 1e7),
                v.origin_alt_m + vector[2], 0, 0, 0, 0, 0, 0, yaw_ned, 0)
        vn, ve, vd = frames.enu_to_ned(*vector)
        return c.MAVLink_position_target_global_int_message(v.boot_ms(now), c.MAV_FRAME_GLOBAL_INT, 2503, 0, 0, 0,
                                                            vn, ve, vd, 0, 0, 0, yaw_ned, 0)

    def _home_position(self, now):
        v = self.v
        x, y, z = frames.enu_to_ned(*v.home_enu)
        q = frames.euler_to_quaternion(0.0, 0.0, v.home_yaw_ned)
        return c.MAVLink_home_position_message(_i32(v.home_lat_deg * 1e7), _i32(v.home_lon_deg * 1e7),
                                               _i32(v.home_alt_m * 1000), x, y, z, q, 0.0, 0.0, 0.0, v.boot_us(now))

    def _estimator_status(self, now):
        return c.MAVLink_estimator_status_message(self.v.boot_us(now), _ESTIMATOR_GOOD, 0.1, 0.1, 0.1, 0.1, 0.0,
                                                  0.0, 0.02, 0.02)

    def autopilot_version(self):
        capabilities = (c.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | c.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                        | c.MAV_PROTOCOL_CAPABILITY_MISSION_INT | c.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                        | c.MAV_PROTOCOL_CAPABILITY_PARAM_UNION      # = PARAM_ENCODE_BYTEWISE in newer MAVLink
                        | c.MAV_PROTOCOL_CAPABILITY_FTP | c.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
                        | c.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                        | c.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
                        | c.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | c.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
                        | c.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY)
        version = (1 << 24) | (14 << 16) | (0 << 8) | 255  # reports as PX4 v1.14.0 (release)
        return c.MAVLink_autopilot_version_message(capabilities, version, version, 0, 0, [0] * 8, [0] * 8, [0] * 8,
                                                   0, 0, self.v.config.system_id, [0] * 18)


def _ned_to_body(vector_ned, roll: float, pitch: float, yaw: float):
    """A NED vector in the FRD body frame of Z-Y-X Euler angles (the transpose of the body-to-NED rotation)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw),
                              math.sin(yaw))
    rotation = np.array([[cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy],
                         [cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy],
                         [-sp, sr * cp, cr * cp]])
    return tuple(float(value) for value in rotation.T @ np.asarray(vector_ned, dtype=float))
