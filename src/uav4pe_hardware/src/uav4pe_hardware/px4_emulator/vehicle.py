"""The emulated airframe: the uavasr point-mass dynamics behind the small interface the emulator drives, and PX4
SITL's battery simulator."""
import math

from uav4pe_environments import vocabulary as V

GRAVITY_M_S2 = 9.80665


def make_dynamics(position_enu_m=(0.0, 0.0, 0.0)):
    """The core vehicle dynamics of `uav4pe_environments.dynamics` behind the small interface the emulator uses."""
    return DynamicsAdapter(position_enu_m)


class DynamicsAdapter:
    """`UavasrDynamics` (the uavasr point-mass model, ENU) as the emulator drives it: the emulator owns arming and
    the PX4 landing rules, so the core's own touchdown auto-disarm is switched off; gusts shift the position; roll
    and pitch are the small-angle lean a multicopter needs for its horizontal acceleration."""

    def __init__(self, position_enu_m=(0.0, 0.0, 0.0)):
        from uav4pe_environments.dynamics import DynamicsParams, UavasrDynamics
        self._core = UavasrDynamics(DynamicsParams(auto_disarm_height_m=0.0), position_enu_m=position_enu_m,
                                    start_armed=False, start_mode=V.MODE_OFFBOARD)
        self._accel_enu = (0.0, 0.0, 0.0)
        # a position setpoint this far ahead makes the critically damped tracker move at the wanted speed
        self.lookahead_s = 2.0 / self._core.params.w0_xy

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
        g = GRAVITY_M_S2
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


class SitlBattery:
    """PX4 SITL's battery simulator (`battery_model='px4_sitl'`: full while disarmed, linear drain over
    SIM_BAT_DRAIN s while armed, floor SIM_BAT_MIN_PCT) or a battery that keeps its charge between flights
    (`'persistent'`, drains to 0); voltage BAT1_N_CELLS x (BAT1_V_EMPTY..BAT1_V_CHARGED)."""

    def __init__(self, model: str, remaining: float, params):
        self.model = model
        self.remaining = float(remaining)
        self.params = params

    def step(self, dt_s: float, armed: bool) -> None:
        if not armed:
            return
        floor = self.params["SIM_BAT_MIN_PCT"] / 100.0 if self.model == "px4_sitl" else 0.0
        if self.remaining > floor:
            self.remaining = max(floor, self.remaining - dt_s / self.params["SIM_BAT_DRAIN"])

    def on_disarm(self) -> None:
        if self.model == "px4_sitl":
            self.remaining = 1.0   # PX4 SITL's battery simulator refills while disarmed

    def voltage_v(self) -> float:
        empty, full = self.params["BAT1_V_EMPTY"], self.params["BAT1_V_CHARGED"]
        return self.params["BAT1_N_CELLS"] * (empty + (full - empty) * self.remaining)

    def warning_level(self) -> int:
        """0 none, 1 low, 2 critical, 3 emergency (BAT_LOW_THR, BAT_CRIT_THR, BAT_EMERGEN_THR)."""
        p = self.params
        return (3 if self.remaining < p["BAT_EMERGEN_THR"] else 2 if self.remaining < p["BAT_CRIT_THR"] else
                1 if self.remaining < p["BAT_LOW_THR"] else 0)
