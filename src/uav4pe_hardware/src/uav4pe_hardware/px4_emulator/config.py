"""The emulator's settings (validated once, every error names the field) and the snapshot it reports."""
import math
from dataclasses import dataclass, field
from typing import Dict, Tuple

from uav4pe_hardware.mavlink_transport import parse_url
from .parameters import PX4_PARAMETERS, ParameterStore
from .telemetry import DEFAULT_RATES_HZ

DEFAULT_URL = "udp://127.0.0.1:14580@127.0.0.1:14540"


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
    # where the local frame's origin (PX4's EKF origin) lies on the globe; home is where the vehicle stands
    home_lat_deg: float = -27.47768         # QUT O134 arena (the original's default world)
    home_lon_deg: float = 153.02849
    home_alt_m: float = 0.0                 # AMSL
    params: Dict[str, float] = field(default_factory=dict)
    rates_hz: Dict[str, float] = field(default_factory=dict)

    def __post_init__(self):
        parse_url(self.url)
        if self.gcs_url:
            parse_url(self.gcs_url)
        for name in ("system_id", "component_id"):
            if not 1 <= getattr(self, name) <= 255:
                raise ValueError("EmulatorConfig.%s must be in 1..255, got %r" % (name, getattr(self, name)))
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
        if not (math.isfinite(self.home_lat_deg) and -90.0 <= self.home_lat_deg <= 90.0):
            raise ValueError("EmulatorConfig.home_lat_deg must be in -90..90, got %r" % self.home_lat_deg)
        if not (math.isfinite(self.home_lon_deg) and -180.0 <= self.home_lon_deg <= 180.0):
            raise ValueError("EmulatorConfig.home_lon_deg must be in -180..180, got %r" % self.home_lon_deg)
        if not (math.isfinite(self.home_alt_m) and -500.0 <= self.home_alt_m <= 9000.0):
            raise ValueError("EmulatorConfig.home_alt_m must be in -500..9000 m, got %r" % self.home_alt_m)
        if len(self.start_position_enu_m) != 3 or not all(math.isfinite(v) for v in self.start_position_enu_m):
            raise ValueError("EmulatorConfig.start_position_enu_m must be three finite numbers, got %r"
                             % (self.start_position_enu_m,))
        for name, value in self.params.items():
            problem = ParameterStore.check(name, value)
            if problem:
                raise ValueError("EmulatorConfig.params: %s" % problem)
        for name, rate in self.rates_hz.items():
            if name not in DEFAULT_RATES_HZ or not rate >= 0:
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
    handler_faults: int
    mission_items: int
    mission_current: int
    mission_complete: bool


__all__ = ["DEFAULT_URL", "EmulatorConfig", "EmulatorState", "PX4_PARAMETERS"]
