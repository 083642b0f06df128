"""The vehicle interface the navigation's action executor flies through, and its emulator-backed implementation.

A :class:`Vehicle` offers what an autopilot in OFFBOARD mode offers: requests (arm/disarm, mode change) whose
outcome shows up later in :class:`VehicleState` (so a refusal is seen, never assumed away), and ENU setpoints
(position or velocity) that the caller re-sends every navigation tick. Nothing here blocks or sleeps, so the
executor can run inside a 5 Hz timer callback. Implementations: :class:`EmulatedVehicle` (the uavasr-style
dynamics and a battery model, stepped by the harness's clock) and the MAVLink-backed one in this package.
"""
from __future__ import annotations

import abc
import dataclasses
from typing import Tuple

from uav4pe_environments.battery import BatteryParams, make_battery
from uav4pe_environments.dynamics import DynamicsParams, UavasrDynamics


@dataclasses.dataclass(frozen=True)
class VehicleState:
    """What the navigation knows about the vehicle at ``stamp_s``."""

    stamp_s: float
    position_enu_m: Tuple[float, float, float]
    velocity_enu_m_s: Tuple[float, float, float]
    armed: bool
    mode: str
    battery_fraction: float
    connected: bool = True


class Vehicle(abc.ABC):
    """The abstract vehicle: non-blocking requests and setpoints, state read back with :meth:`state`."""

    @abc.abstractmethod
    def state(self, now_s: float) -> VehicleState:
        """The latest known state."""

    @abc.abstractmethod
    def request_arm(self, arm: bool) -> None:
        """Ask to arm (True) or disarm (False); the result appears in ``state().armed``."""

    @abc.abstractmethod
    def request_mode(self, mode: str) -> None:
        """Ask for a PX4 custom mode by name (e.g. 'OFFBOARD'); the result appears in ``state().mode``."""

    @abc.abstractmethod
    def send_position_target(self, x_enu_m: float, y_enu_m: float, z_enu_m: float, yaw_rad: float = 0.0) -> None:
        """Track this ENU position at zero velocity until the next setpoint."""

    @abc.abstractmethod
    def send_velocity_target(self, vx_enu_m_s: float, vy_enu_m_s: float, vz_enu_m_s: float,
                             yaw_rad: float = 0.0) -> None:
        """Track this ENU velocity until the next setpoint."""


class EmulatedVehicle(Vehicle):
    """The emulated UAV: :class:`UavasrDynamics` plus a battery model; the owner advances it with :meth:`advance`.

    The battery drains for every armed second and charges for every second disarmed on the ground.
    """

    def __init__(self, dynamics_params: DynamicsParams = DynamicsParams(),
                 battery_params: BatteryParams = BatteryParams(),
                 position_enu_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)):
        self.dynamics = UavasrDynamics(dynamics_params, position_enu_m=position_enu_m, start_armed=False,
                                       start_mode="OFFBOARD")
        self.battery = make_battery(battery_params)
        self.refused_requests = 0

    def state(self, now_s: float) -> VehicleState:
        d = self.dynamics
        return VehicleState(now_s, (d.x, d.y, d.z), (d.vx, d.vy, d.vz), d.armed, d.mode, self.battery.fraction)

    def request_arm(self, arm: bool) -> None:
        self.dynamics.arm(arm)

    def request_mode(self, mode: str) -> None:
        if not self.dynamics.set_mode(mode):
            self.refused_requests += 1

    def send_position_target(self, x_enu_m, y_enu_m, z_enu_m, yaw_rad=0.0) -> None:
        self.dynamics.set_position_setpoint(x_enu_m, y_enu_m, z_enu_m, yaw_rad)

    def send_velocity_target(self, vx_enu_m_s, vy_enu_m_s, vz_enu_m_s, yaw_rad=0.0) -> None:
        self.dynamics.set_velocity_setpoint(vx_enu_m_s, vy_enu_m_s, vz_enu_m_s, yaw_rad)

    def advance(self, n_steps: int) -> None:
        """Run ``n_steps`` dynamics ticks and account the battery over them."""
        d = self.dynamics
        armed_before = d.armed_time_s
        d.advance(n_steps)
        armed_s = d.armed_time_s - armed_before
        elapsed = n_steps * d.dt_s
        grounded = elapsed - armed_s if (not d.armed and d.z <= 0.05) else 0.0
        self.battery.update(armed_s, grounded)
