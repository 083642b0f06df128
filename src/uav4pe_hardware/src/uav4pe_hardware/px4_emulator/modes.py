"""What each PX4 flight mode does with the vehicle (PX4's navigator and offboard setpoint intake), ENU inside.

Offboard setpoints (PX4 v1.14 `mavlink_receiver.cpp` rules, as the emulator models them):

* SET_POSITION_TARGET_LOCAL_NED in MAV_FRAME_LOCAL_NED (absolute), LOCAL_OFFSET_NED (offset from the current
  position), BODY_NED / BODY_OFFSET_NED (offset and velocity rotated by the current heading); other frames are
  ignored. Position wins over velocity, velocity over acceleration. An axis whose bit says "ignore", or whose
  value is NaN or infinite, is not controlled (it holds its current value); a NaN or infinite yaw means "keep the
  heading", as on PX4. A setpoint that controls position, velocity or acceleration is proof of life for OFFBOARD.
* SET_POSITION_TARGET_GLOBAL_INT in the GLOBAL(_INT), GLOBAL_RELATIVE_ALT(_INT) and GLOBAL_TERRAIN_ALT(_INT)
  frames (terrain taken as flat at home), projected into the local frame: the same rules.
* SET_ATTITUDE_TARGET: a quaternion (FRD->NED) and a thrust (0..1, MPC_THR_HOVER 0.5 hovers) become the
  acceleration a multicopter with that tilt and thrust has; body rates without an attitude turn the heading at
  the yaw rate and keep the vehicle level. An attitude that is not a finite unit-ish quaternion is ignored.

Modes: OFFBOARD flies the latest setpoint; AUTO.TAKEOFF climbs at MPC_TKO_SPEED to the take-off altitude and
switches to AUTO.LOITER within NAV_MC_ALT_RAD of it (still climbing to it); AUTO.LOITER holds, or flies to a
MAV_CMD_DO_REPOSITION target at the cruise speed; AUTO.LAND descends at MPC_LAND_SPEED where it is; AUTO.RTL
climbs to RTL_RETURN_ALT, flies home and lands; AUTO.MISSION flies the uploaded mission (see `MissionRunner`).
"""
import math
from dataclasses import dataclass
from typing import Optional, Tuple

from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_environments import frames
from uav4pe_environments import vocabulary as V
from uav4pe_hardware import px4_modes

Vector = Tuple[float, float, float]

GRAVITY_M_S2 = 9.80665
HOVER_THRUST = 0.5          # PX4's MPC_THR_HOVER default
POSITION_IGNORE = 1 | 2 | 4
VELOCITY_IGNORE = 8 | 16 | 32
ACCELERATION_IGNORE = 64 | 128 | 256
YAW_IGNORE = 1024
YAW_RATE_IGNORE = 2048
ATTITUDE_RATES_IGNORE = 1 | 2 | 4
ATTITUDE_THRUST_IGNORE = 64
ATTITUDE_IGNORE = 128

LOCAL_FRAMES = (mavlink2.MAV_FRAME_LOCAL_NED, mavlink2.MAV_FRAME_LOCAL_OFFSET_NED, mavlink2.MAV_FRAME_BODY_NED,
                mavlink2.MAV_FRAME_BODY_OFFSET_NED)
GLOBAL_AMSL_FRAMES = (mavlink2.MAV_FRAME_GLOBAL, mavlink2.MAV_FRAME_GLOBAL_INT)
GLOBAL_RELATIVE_FRAMES = (mavlink2.MAV_FRAME_GLOBAL_RELATIVE_ALT, mavlink2.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                          mavlink2.MAV_FRAME_GLOBAL_TERRAIN_ALT, mavlink2.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT)


def finite(value) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value)


@dataclass(frozen=True)
class Setpoint:
    """An offboard setpoint in ENU: kind 'position', 'velocity', 'acceleration', 'attitude' or 'rates'."""
    kind: str
    vector: Vector                       # m, m/s or m/s^2 (attitude: the acceleration it produces)
    yaw: Optional[float] = None          # ENU rad, None: keep the heading
    yaw_rate: Optional[float] = None     # ENU rad/s (counter-clockwise positive)
    tilt_rp: Tuple[float, float] = (0.0, 0.0)   # attitude: roll, pitch (FLU/ENU), for the ATTITUDE stream


class Navigator:
    """Turns the mode and its targets into dynamics setpoints, one physics step at a time."""

    def __init__(self, vehicle):
        self.v = vehicle
        self.offboard: Optional[Setpoint] = None
        self.last_setpoint_s: Optional[float] = None     # wall time of the last proof-of-life setpoint
        self.setpoints_received = 0
        self.hold_enu: Vector = tuple(vehicle.dynamics.position_enu_m)
        self.hold_yaw = vehicle.dynamics.yaw_enu_rad
        self.goal_speed_mps: Optional[float] = None      # reposition ground speed, None: cruise
        self.cruise_override_mps: Optional[float] = None  # DO_CHANGE_SPEED
        self.takeoff_alt_m = 0.0
        self.rtl_phase = ""
        self.target_enu: Vector = self.hold_enu           # what POSITION_TARGET_LOCAL_NED reports
        self.target_yaw = self.hold_yaw
        self.mission = MissionRunner(self)

    # ------------------------------------------------------------------ offboard setpoint intake
    def _accept(self, setpoint: Setpoint, now: float) -> None:
        self.offboard = setpoint
        self.last_setpoint_s = now
        self.setpoints_received += 1

    def _yaw_fields(self, mask: int, yaw_ned: float, yaw_rate_ned: float):
        yaw = frames.wrap_angle_rad(frames.yaw_ned_to_enu(yaw_ned)) if not mask & YAW_IGNORE and finite(yaw_ned) \
            else None
        rate = -yaw_rate_ned if not mask & YAW_RATE_IGNORE and finite(yaw_rate_ned) else None
        return yaw, rate

    def _ned_vector(self, values, axis_ignored, fallback_ned) -> Vector:
        """The NED vector of a setpoint with ignored or non-finite axes replaced by `fallback_ned`."""
        return tuple(value if not ignored and finite(value) else fallback
                     for value, ignored, fallback in zip(values, axis_ignored, fallback_ned))

    def on_local_setpoint(self, m, now: float) -> None:
        if m.coordinate_frame not in LOCAL_FRAMES:
            return  # PX4 ignores the frames it does not support
        mask = m.type_mask
        d = self.v.dynamics
        here_ned = frames.enu_to_ned(*d.position_enu_m)
        heading_ned = frames.yaw_enu_to_ned(d.yaw_enu_rad)
        body = m.coordinate_frame in (mavlink2.MAV_FRAME_BODY_NED, mavlink2.MAV_FRAME_BODY_OFFSET_NED)
        offset = m.coordinate_frame != mavlink2.MAV_FRAME_LOCAL_NED

        def rotate(vector):
            if not body:
                return vector
            c, s = math.cos(heading_ned), math.sin(heading_ned)
            return (c * vector[0] - s * vector[1], s * vector[0] + c * vector[1], vector[2])

        yaw, yaw_rate = self._yaw_fields(mask, m.yaw, m.yaw_rate)
        if (mask & POSITION_IGNORE) != POSITION_IGNORE:
            bits = (mask & 1, mask & 2, mask & 4)
            if offset:
                delta = rotate(self._ned_vector((m.x, m.y, m.z), bits, (0.0, 0.0, 0.0)))
                target = tuple(h + dv for h, dv in zip(here_ned, delta))
            else:
                target = self._ned_vector((m.x, m.y, m.z), bits, here_ned)
            self._accept(Setpoint("position", frames.ned_to_enu(*target), yaw, yaw_rate), now)
        elif (mask & VELOCITY_IGNORE) != VELOCITY_IGNORE:
            velocity = rotate(self._ned_vector((m.vx, m.vy, m.vz), (mask & 8, mask & 16, mask & 32), (0.0,) * 3))
            self._accept(Setpoint("velocity", frames.ned_to_enu(*velocity), yaw, yaw_rate), now)
        elif (mask & ACCELERATION_IGNORE) != ACCELERATION_IGNORE:
            accel = rotate(self._ned_vector((m.afx, m.afy, m.afz), (mask & 64, mask & 128, mask & 256), (0.0,) * 3))
            self._accept(Setpoint("acceleration", frames.ned_to_enu(*accel), yaw, yaw_rate), now)

    def on_global_setpoint(self, m, now: float) -> None:
        frame = m.coordinate_frame
        if frame not in GLOBAL_AMSL_FRAMES + GLOBAL_RELATIVE_FRAMES:
            return
        mask = m.type_mask
        yaw, yaw_rate = self._yaw_fields(mask, m.yaw, m.yaw_rate)
        here = self.v.dynamics.position_enu_m
        if (mask & POSITION_IGNORE) != POSITION_IGNORE:
            x, y, z = here
            lat, lon = m.lat_int / 1e7, m.lon_int / 1e7
            if not mask & 3 and abs(lat) <= 90.0 and abs(lon) <= 180.0:
                north, east = self.v.projection.project(lat, lon)
                x, y = east, north
            if not mask & 4 and finite(m.alt):
                z = self.v.enu_z_of(m.alt, relative=frame in GLOBAL_RELATIVE_FRAMES)
            self._accept(Setpoint("position", (x, y, z), yaw, yaw_rate), now)
        elif (mask & VELOCITY_IGNORE) != VELOCITY_IGNORE:
            velocity = self._ned_vector((m.vx, m.vy, m.vz), (mask & 8, mask & 16, mask & 32), (0.0,) * 3)
            self._accept(Setpoint("velocity", frames.ned_to_enu(*velocity), yaw, yaw_rate), now)
        elif (mask & ACCELERATION_IGNORE) != ACCELERATION_IGNORE:
            accel = self._ned_vector((m.afx, m.afy, m.afz), (mask & 64, mask & 128, mask & 256), (0.0,) * 3)
            self._accept(Setpoint("acceleration", frames.ned_to_enu(*accel), yaw, yaw_rate), now)

    def on_attitude_setpoint(self, m, now: float) -> None:
        mask = m.type_mask
        thrust = m.thrust if not mask & ATTITUDE_THRUST_IGNORE and finite(m.thrust) else HOVER_THRUST
        thrust = min(1.0, max(0.0, thrust))
        specific = GRAVITY_M_S2 * thrust / HOVER_THRUST
        if not mask & ATTITUDE_IGNORE:
            q = tuple(m.q)
            if not all(finite(c) for c in q) or not 0.5 < math.sqrt(sum(c * c for c in q)) < 2.0:
                return
            norm = math.sqrt(sum(c * c for c in q))
            roll, pitch, yaw_ned = frames.quaternion_to_euler(*(c / norm for c in q))
            # the body z axis in NED; thrust pushes along -z
            cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
            cy, sy = math.cos(yaw_ned), math.sin(yaw_ned)
            z_axis = (cr * sp * cy + sr * sy, cr * sp * sy - sr * cy, cr * cp)
            accel_ned = (-specific * z_axis[0], -specific * z_axis[1], GRAVITY_M_S2 - specific * z_axis[2])
            r_enu, p_enu, yaw_enu = frames.euler_frd_ned_to_flu_enu(roll, pitch, yaw_ned)
            self._accept(Setpoint("attitude", frames.ned_to_enu(*accel_ned), frames.wrap_angle_rad(yaw_enu),
                                  None, (r_enu, p_enu)), now)
        elif (mask & ATTITUDE_RATES_IGNORE) != ATTITUDE_RATES_IGNORE:
            rate = -m.body_yaw_rate if not mask & 4 and finite(m.body_yaw_rate) else 0.0
            self._accept(Setpoint("rates", (0.0, 0.0, GRAVITY_M_S2 - specific), None, rate), now)

    # ------------------------------------------------------------------ targets set by the commander
    def hold_here(self) -> None:
        d = self.v.dynamics
        self.hold_enu = tuple(d.position_enu_m)
        self.hold_yaw = d.yaw_enu_rad
        self.goal_speed_mps = None

    def reposition(self, target_enu: Vector, yaw_enu: Optional[float], speed_mps: Optional[float]) -> None:
        self.hold_enu = tuple(target_enu)
        if yaw_enu is not None:
            self.hold_yaw = yaw_enu
        self.goal_speed_mps = speed_mps

    def start_takeoff(self, altitude_m: float) -> None:
        self.hold_here()
        self.takeoff_alt_m = altitude_m

    def start_rtl(self) -> None:
        self.hold_here()
        self.rtl_phase = "climb"

    def cruise_speed(self) -> float:
        p = self.v.params
        speed = self.cruise_override_mps if self.cruise_override_mps is not None else p["MPC_XY_CRUISE"]
        return max(0.1, min(speed, p["MPC_XY_VEL_MAX"]))

    # ------------------------------------------------------------------ control, one physics step
    def fly_to(self, target: Vector, yaw: float, speed_xy: float, speed_z: float) -> None:
        """A position setpoint that moves the vehicle to `target` at about the given speeds (a carrot ahead of it
        on the straight line; the tracker's steady speed is carrot distance x w0 / 2)."""
        d = self.v.dynamics
        lookahead = getattr(d, "lookahead_s", 2.0)
        x, y, z = d.position_enu_m
        dx, dy, dz = target[0] - x, target[1] - y, target[2] - z
        dxy = math.hypot(dx, dy)
        reach_xy = speed_xy * lookahead
        if dxy > reach_xy:
            x, y = x + dx / dxy * reach_xy, y + dy / dxy * reach_xy
        else:
            x, y = target[0], target[1]
        reach_z = speed_z * lookahead
        z = z + math.copysign(reach_z, dz) if abs(dz) > reach_z else target[2]
        self.target_enu, self.target_yaw = (x, y, z), yaw
        d.set_position_setpoint((x, y, z), yaw)

    def descend(self, xy, yaw: float) -> None:
        d = self.v.dynamics
        x, y, _ = d.position_enu_m
        speed = self.v.params["MPC_LAND_SPEED"]
        self.target_enu, self.target_yaw = (xy[0], xy[1], 0.0), yaw
        d.set_velocity_setpoint((xy[0] - x, xy[1] - y, -speed), yaw)

    def control(self, dt: float) -> None:
        v = self.v
        d = v.dynamics
        if not v.armed:
            d.set_armed(False)
            self.target_enu, self.target_yaw = tuple(d.position_enu_m), d.yaw_enu_rad
            return
        d.set_armed(True)
        mode = v.mode
        if mode == V.MODE_OFFBOARD and self.offboard is not None:
            self._offboard(dt)
        elif mode == V.MODE_AUTO_TAKEOFF:
            target = (self.hold_enu[0], self.hold_enu[1], self.takeoff_alt_m)
            self.fly_to(target, self.hold_yaw, self.cruise_speed(), v.params["MPC_TKO_SPEED"])
            if abs(d.position_enu_m[2] - self.takeoff_alt_m) <= v.params["NAV_MC_ALT_RAD"]:
                v.commander.switch_mode(V.MODE_AUTO_LOITER, hold=False)
                self.hold_enu = target            # PX4 loiters at the take-off point, so the climb ends there
        elif mode == V.MODE_AUTO_LAND:
            self.descend(self.hold_enu, self.hold_yaw)
        elif mode == V.MODE_AUTO_RTL:
            self._rtl()
        elif mode == V.MODE_AUTO_MISSION:
            self.mission.step(dt)
        else:  # AUTO.LOITER, or OFFBOARD before its first setpoint
            speed = self.goal_speed_mps if self.goal_speed_mps else self.cruise_speed()
            self.fly_to(self.hold_enu, self.hold_yaw, speed, 1.0)

    def _offboard(self, dt: float) -> None:
        d = self.v.dynamics
        sp = self.offboard
        if sp.yaw_rate is not None:
            self.hold_yaw = frames.wrap_angle_rad(d.yaw_enu_rad + sp.yaw_rate * dt)
            yaw = self.hold_yaw
        else:
            yaw = d.yaw_enu_rad if sp.yaw is None else sp.yaw
        if sp.kind == "position":
            self.target_enu, self.target_yaw = sp.vector, yaw
            d.set_position_setpoint(sp.vector, yaw)
            return
        if sp.kind == "velocity":
            velocity = sp.vector
        else:
            # acceleration-like setpoints: a velocity target whose damping term gives that acceleration
            w0 = 2.0 / getattr(d, "lookahead_s", 2.0)
            velocity = tuple(v + a / (2.0 * w0) for v, a in zip(d.velocity_enu_mps, sp.vector))
        self.target_enu, self.target_yaw = velocity, yaw
        d.set_velocity_setpoint(velocity, yaw)

    def _rtl(self) -> None:
        v = self.v
        d = v.dynamics
        x, y, z = d.position_enu_m
        home = v.home_enu
        speed = self.cruise_speed()
        if self.rtl_phase == "climb":
            alt = max(z, home[2] + v.params["RTL_RETURN_ALT"])
            self.fly_to((x, y, alt), self.hold_yaw, speed, 1.0)
            if z >= alt - 0.1:
                self.rtl_phase, self.hold_enu = "return", (x, y, alt)
        elif self.rtl_phase == "return":
            target = (home[0], home[1], self.hold_enu[2])
            self.fly_to(target, self.hold_yaw, speed, 1.0)
            if math.hypot(home[0] - x, home[1] - y) < 0.1:
                self.rtl_phase, self.hold_enu = "land", target
        else:
            self.descend(self.hold_enu, self.hold_yaw)

    def landing(self) -> bool:
        mode = self.v.mode
        return (mode == V.MODE_AUTO_LAND or (mode == V.MODE_AUTO_RTL and self.rtl_phase == "land")
                or (mode == V.MODE_AUTO_MISSION and self.mission.landing))


NAV_WAYPOINT = mavlink2.MAV_CMD_NAV_WAYPOINT
NAV_LOITER_UNLIM = mavlink2.MAV_CMD_NAV_LOITER_UNLIM
NAV_LOITER_TURNS = mavlink2.MAV_CMD_NAV_LOITER_TURNS
NAV_LOITER_TIME = mavlink2.MAV_CMD_NAV_LOITER_TIME
NAV_RETURN_TO_LAUNCH = mavlink2.MAV_CMD_NAV_RETURN_TO_LAUNCH
NAV_LAND = mavlink2.MAV_CMD_NAV_LAND
NAV_TAKEOFF = mavlink2.MAV_CMD_NAV_TAKEOFF
NAV_DELAY = mavlink2.MAV_CMD_NAV_DELAY
DO_CHANGE_SPEED = mavlink2.MAV_CMD_DO_CHANGE_SPEED
POSITION_COMMANDS = (NAV_WAYPOINT, NAV_LOITER_UNLIM, NAV_LOITER_TURNS, NAV_LOITER_TIME)


class MissionRunner:
    """AUTO.MISSION: PX4's mission execution for a multicopter.

    Items run in order from the current one. On the ground, a first position item is preceded by an implicit
    take-off to max(MIS_TAKEOFF_ALT, its altitude). NAV_TAKEOFF climbs vertically; NAV_WAYPOINT, NAV_LOITER_TIME
    and NAV_LOITER_TURNS fly to their position at the cruise speed and count as reached within the acceptance
    radius (param2, or NAV_ACC_RAD) and NAV_MC_ALT_RAD, after their hold time (param1); NAV_LOITER_UNLIM holds
    there for ever; NAV_DELAY holds for param1 s; NAV_LAND flies over its position (or stays where it is without
    one) and lands, and is reached on touchdown; NAV_RETURN_TO_LAUNCH hands over to AUTO.RTL; DO_CHANGE_SPEED
    sets the cruise speed (param2 > 0, else the default); other accepted DO items are reached at once. After the
    last item the vehicle holds the last position (or stays landed) and the mission is complete."""

    def __init__(self, nav: Navigator):
        self.nav = nav
        self.landing = False
        self._phase_seq = -1
        self._takeoff_needed = False
        self._reached_position = False
        self._hold_until_s: Optional[float] = None
        self._start_xy = (0.0, 0.0)

    def restart_item(self) -> None:
        self._phase_seq = -1

    def step(self, dt: float) -> None:
        v = self.nav.v
        missions = v.missions
        for _ in range(16):   # DO items finish at once: run several per step
            seq = missions.current_seq
            if missions.complete or seq >= len(missions.items):
                self.landing = False
                if v.in_air:
                    self.nav.fly_to(self.nav.hold_enu, self.nav.hold_yaw, self.nav.cruise_speed(), 1.0)
                return
            item = missions.items[seq]
            if self._phase_seq != seq:
                self._begin(item)
            if not self._run(item, dt):
                return
            missions.item_reached(seq)
            if item.command == NAV_RETURN_TO_LAUNCH:
                missions.finish()
                v.commander.switch_mode(V.MODE_AUTO_RTL)
                return
            if not missions.advance():
                self.nav.hold_here()
                if not v.in_air:
                    self.landing = False
                return

    def _begin(self, item) -> None:
        v = self.nav.v
        self._phase_seq = item.seq
        self._reached_position = False
        self._hold_until_s = None
        self.landing = False
        x, y, _ = v.dynamics.position_enu_m
        self._start_xy = (x, y)
        self._takeoff_needed = item.command in POSITION_COMMANDS and not v.in_air

    def _item_enu(self, item) -> Vector:
        """The item's position in ENU; missing coordinates keep the vehicle's."""
        v = self.nav.v
        x, y, z = v.dynamics.position_enu_m
        if item.has_position:
            north, east = v.projection.project(item.lat_deg, item.lon_deg)
            x, y = east, north
        if finite(item.z):
            z = v.enu_z_of(item.z, relative=item.frame in GLOBAL_RELATIVE_FRAMES)
        return x, y, z

    def _run(self, item, dt: float) -> bool:
        """Fly `item` one step; True once it is reached (done)."""
        nav, v = self.nav, self.nav.v
        p = v.params
        d = v.dynamics
        x, y, z = d.position_enu_m
        yaw = d.yaw_enu_rad
        command = item.command
        if command == DO_CHANGE_SPEED:
            nav.cruise_override_mps = item.param2 if finite(item.param2) and item.param2 > 0 else None
            return True
        if command == NAV_TAKEOFF or self._takeoff_needed:
            home_z = v.home_enu[2]
            target_z = self._item_enu(item)[2]
            if self._takeoff_needed:
                target_z = max(home_z + p["MIS_TAKEOFF_ALT"], target_z)
            target = (self._start_xy[0], self._start_xy[1], target_z)
            nav.hold_enu, nav.hold_yaw = target, yaw
            nav.fly_to(target, yaw, nav.cruise_speed(), p["MPC_TKO_SPEED"])
            if abs(z - target_z) > p["NAV_MC_ALT_RAD"]:
                return False
            if command == NAV_TAKEOFF:
                return True
            self._takeoff_needed = False
            return False
        if command == NAV_LAND:
            target = self._item_enu(item)
            if not self._reached_position:
                nav.fly_to((target[0], target[1], z), yaw, nav.cruise_speed(), 1.0)
                self._reached_position = math.hypot(target[0] - x, target[1] - y) < 0.2
                return False
            self.landing = True
            nav.descend((target[0], target[1]), yaw)
            return not v.in_air
        if command in POSITION_COMMANDS:
            target = self._item_enu(item)
            item_yaw = frames.wrap_angle_rad(frames.yaw_ned_to_enu(math.radians(item.param4))) \
                if command == NAV_WAYPOINT and finite(item.param4) else yaw
            nav.hold_enu, nav.hold_yaw = target, item_yaw
            nav.fly_to(target, item_yaw, nav.cruise_speed(), 1.0)
            radius = item.param2 if command == NAV_WAYPOINT and finite(item.param2) and item.param2 > 0 \
                else p["NAV_ACC_RAD"]
            if not self._reached_position:
                self._reached_position = (math.hypot(target[0] - x, target[1] - y) <= radius
                                          and abs(target[2] - z) <= p["NAV_MC_ALT_RAD"])
                if not self._reached_position:
                    return False
            if command == NAV_LOITER_UNLIM:
                return False
            hold_s = item.param1 if command in (NAV_WAYPOINT, NAV_LOITER_TIME) and finite(item.param1) else 0.0
            return self._hold_done(max(0.0, hold_s))
        if command == NAV_DELAY:
            nav.fly_to(nav.hold_enu, nav.hold_yaw, nav.cruise_speed(), 1.0)
            return self._hold_done(max(0.0, item.param1) if finite(item.param1) else 0.0)
        return True   # an accepted DO item without an effect on the emulated vehicle

    def _hold_done(self, hold_s: float) -> bool:
        now = self.nav.v.sim_time_s
        if self._hold_until_s is None:
            self._hold_until_s = now + hold_s
        return now >= self._hold_until_s


def mode_name_px4(main_mode: int, sub_mode: int) -> str:
    """PX4's own name of a mode, as its STATUSTEXTs spell it ("Switching to Offboard is currently not
    available")."""
    names = {V.MODE_MANUAL: "Manual", V.MODE_ALTCTL: "Altitude", V.MODE_POSCTL: "Position", V.MODE_ACRO: "Acro",
             V.MODE_OFFBOARD: "Offboard", V.MODE_STABILIZED: "Stabilized", V.MODE_RATTITUDE: "Rattitude",
             V.MODE_AUTO_TAKEOFF: "Takeoff", V.MODE_AUTO_LOITER: "Hold", V.MODE_AUTO_MISSION: "Mission",
             V.MODE_AUTO_RTL: "Return", V.MODE_AUTO_LAND: "Land", V.MODE_AUTO_READY: "Ready"}
    name = px4_modes.mode_name(main_mode, sub_mode)
    return names.get(name, name)
