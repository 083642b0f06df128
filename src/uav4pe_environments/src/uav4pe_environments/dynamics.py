"""Point-mass UAV dynamics that behave like the QUTAS uavasr emulator (original-framework.md section 4.1).

Per tick (50 Hz by default, dt = 1 / rate_hz), for each axis a critically damped second-order tracker:
``a = w0^2 (x_sp - p) + 2 w0 (v_sp - v)``; then ``v += a dt``, per-axis speed clamp (2.5 m/s in x and y, 1.0 m/s
in z), ``p += v dt``; a ground clamp at z = 0; automatic disarm on touchdown once the UAV has been at least
``auto_disarm_height_m`` above the ground since the last disarm. Setpoints are in ENU: a position setpoint
tracks (x, y, z) with zero velocity; a velocity setpoint tracks (vx, vy, vz) with the position target pinned to
the current position (so only the damping term acts). While disarmed, or before any setpoint, the target is
"hold the current position at zero velocity". Yaw follows its setpoint instantly.

Time never comes from the wall clock: the owner calls :meth:`UavasrDynamics.step` (one tick) or
:meth:`UavasrDynamics.advance` (n ticks in one tight loop, the same arithmetic, for the headless simulator).
"""
from __future__ import annotations

import dataclasses
from typing import Tuple

from uav4pe_environments.vocabulary import EMULATOR_MODE_NAMES, MODE_OFFBOARD, normalise_mode_name

PX4_MODES = EMULATOR_MODE_NAMES

SETPOINT_NONE = 0
SETPOINT_POSITION = 1
SETPOINT_VELOCITY = 2


@dataclasses.dataclass(frozen=True)
class DynamicsParams:
    """The uavasr emulator's parameters, with its defaults."""

    rate_hz: float = 50.0
    w0_xy: float = 1.0
    w0_z: float = 1.0
    max_vel_xy: float = 2.5
    max_vel_z: float = 1.0
    auto_disarm_height_m: float = 0.2

    def __post_init__(self):
        for name in ("rate_hz", "w0_xy", "w0_z", "max_vel_xy", "max_vel_z"):
            if not getattr(self, name) > 0:
                raise ValueError("dynamics parameter %s must be positive, got %r" % (name, getattr(self, name)))
        if self.auto_disarm_height_m < 0:
            raise ValueError("dynamics parameter auto_disarm_height_m must be >= 0")


class UavasrDynamics:
    """The emulated UAV: position, velocity, yaw, arming and mode state."""

    def __init__(self, params: DynamicsParams = DynamicsParams(),
                 position_enu_m: Tuple[float, float, float] = (0.0, 0.0, 0.0), start_armed: bool = False,
                 start_mode: str = MODE_OFFBOARD):
        self.params = params
        self.dt_s = 1.0 / params.rate_hz
        self.x, self.y, self.z = (float(v) for v in position_enu_m)
        self.vx = self.vy = self.vz = 0.0
        self.yaw_rad = 0.0
        self.armed = bool(start_armed)
        self.mode = start_mode
        self.max_height_m = max(self.z, 0.0)
        self.setpoint_kind = SETPOINT_NONE
        self.setpoint = (0.0, 0.0, 0.0)
        self.setpoint_yaw_rad = 0.0
        self.time_s = 0.0
        self.armed_time_s = 0.0
        self.auto_disarms = 0

    # --- commands -------------------------------------------------------------------------------------------
    def arm(self, armed: bool) -> bool:
        """The arming service: always accepted (uavasr answers success)."""
        self.armed = bool(armed)
        if not self.armed:
            self.max_height_m = max(self.z, 0.0)
        return True

    def set_mode(self, mode: str) -> bool:
        """The set_mode service: a PX4 mode name as the vocabulary spells it ('AUTO.LAND'; 'AUTO_LAND' is read as
        the same mode); unknown names are refused."""
        mode = normalise_mode_name(mode)
        if mode not in PX4_MODES:
            return False
        self.mode = mode
        return True

    def set_position_setpoint(self, x: float, y: float, z: float, yaw_rad: float = 0.0) -> None:
        self.setpoint_kind = SETPOINT_POSITION
        self.setpoint = (float(x), float(y), float(z))
        self.setpoint_yaw_rad = float(yaw_rad)

    def set_velocity_setpoint(self, vx: float, vy: float, vz: float, yaw_rad: float = 0.0) -> None:
        self.setpoint_kind = SETPOINT_VELOCITY
        self.setpoint = (float(vx), float(vy), float(vz))
        self.setpoint_yaw_rad = float(yaw_rad)

    # --- state ----------------------------------------------------------------------------------------------
    @property
    def position_enu_m(self) -> Tuple[float, float, float]:
        return (self.x, self.y, self.z)

    @property
    def velocity_enu_m_s(self) -> Tuple[float, float, float]:
        return (self.vx, self.vy, self.vz)

    @property
    def at_rest_on_ground(self) -> bool:
        return (not self.armed and self.z <= 0.0 and self.vx == 0.0 and self.vy == 0.0 and self.vz == 0.0)

    # --- time -----------------------------------------------------------------------------------------------
    def step(self, dt_s: float = None) -> None:
        """Advance one tick of ``dt_s`` seconds (default 1 / rate_hz)."""
        self._run(1, self.dt_s if dt_s is None else float(dt_s))

    def advance(self, n_steps: int) -> None:
        """Advance ``n_steps`` ticks of 1 / rate_hz with the current setpoint."""
        if n_steps <= 0:
            return
        if self.at_rest_on_ground:
            # Disarmed, on the ground and still: every tick is a no-op (hold the current position).
            self.time_s += n_steps * self.dt_s
            return
        self._run(int(n_steps), self.dt_s)

    def _run(self, n_steps: int, dt: float) -> None:
        p = self.params
        wxy2, wz2 = p.w0_xy * p.w0_xy, p.w0_z * p.w0_z
        dxy, dz = 2.0 * p.w0_xy, 2.0 * p.w0_z
        vmax_xy, vmax_z = p.max_vel_xy, p.max_vel_z
        disarm_height = p.auto_disarm_height_m
        x, y, z, vx, vy, vz = self.x, self.y, self.z, self.vx, self.vy, self.vz
        armed = self.armed
        max_height = self.max_height_m
        kind = self.setpoint_kind
        s0, s1, s2 = self.setpoint
        armed_steps = 0
        for _ in range(n_steps):
            if armed and kind == SETPOINT_POSITION:
                ax = wxy2 * (s0 - x) - dxy * vx
                ay = wxy2 * (s1 - y) - dxy * vy
                az = wz2 * (s2 - z) - dz * vz
            elif armed and kind == SETPOINT_VELOCITY:
                ax = dxy * (s0 - vx)
                ay = dxy * (s1 - vy)
                az = dz * (s2 - vz)
            else:
                ax = -dxy * vx
                ay = -dxy * vy
                az = -dz * vz
            vx += ax * dt
            vy += ay * dt
            vz += az * dt
            if vx > vmax_xy:
                vx = vmax_xy
            elif vx < -vmax_xy:
                vx = -vmax_xy
            if vy > vmax_xy:
                vy = vmax_xy
            elif vy < -vmax_xy:
                vy = -vmax_xy
            if vz > vmax_z:
                vz = vmax_z
            elif vz < -vmax_z:
                vz = -vmax_z
            x += vx * dt
            y += vy * dt
            z += vz * dt
            if armed:
                armed_steps += 1
            if z > max_height:
                max_height = z
            if z <= 0.0:
                z = 0.0
                vz = 0.0
                if disarm_height > 0.0 and max_height >= disarm_height and armed:
                    armed = False
                    max_height = 0.0
                    self.auto_disarms += 1
                    # once disarmed on the ground the target is "hold here": horizontal motion decays
        self.x, self.y, self.z, self.vx, self.vy, self.vz = x, y, z, vx, vy, vz
        if not armed and z <= 0.0 and abs(vx) < 1e-9 and abs(vy) < 1e-9:
            self.vx = self.vy = 0.0
        self.armed = armed
        self.max_height_m = max_height
        self.yaw_rad = self.setpoint_yaw_rad if kind != SETPOINT_NONE else self.yaw_rad
        self.time_s += n_steps * dt
        self.armed_time_s += armed_steps * dt
