"""`MavlinkVehicle`: the navigation's `Vehicle` interface over the PX4 autopilot link, plus the real-mode safety
layer (geofence, emergency stop). ROS-free.

The `Vehicle` contract is non-blocking, while PX4 commands wait for their COMMAND_ACK; so requests go to one worker
thread, in order, and their outcome shows in `state()` like with the emulator (a refusal leaves the vehicle
disarmed, the executor sees it and retries). Repeated identical requests while one is pending are merged.
Setpoints go straight to the link, which streams the latest one at its own rate (20 Hz), so PX4's offboard proof
of life never depends on the navigation's 5 Hz tick.

Safety (both trigger the link's failsafe landing, MAV_CMD_NAV_LAND, repeated until the autopilot lands):

* geofence: an axis-aligned box around the origin (4 m x 4 m, 3 m high by default); a breach lands;
* emergency stop: the first call lands now; a second call disarms (forced: the motors stop even in the air);
* link loss (no heartbeat for 2 s) is the link's own failsafe and also lands.

After any of these, setpoints from the navigation are ignored until `reset_safety()`.
"""
import math
import queue
import threading
from dataclasses import dataclass
from typing import Callable, List, Optional, Tuple

from uav4pe_hardware.mavlink_link import LinkConfig, LinkError, MavlinkLink, Telemetry
from uav4pe_environments import vocabulary
from uav4pe_environments.vehicle import Vehicle, VehicleState


@dataclass(frozen=True)
class Geofence:
    """The flying area in ENU metres; `contains` is inclusive."""
    min_xy_m: Tuple[float, float] = (-2.0, -2.0)
    max_xy_m: Tuple[float, float] = (2.0, 2.0)
    max_height_m: float = 3.0

    def __post_init__(self):
        if not (self.min_xy_m[0] < self.max_xy_m[0] and self.min_xy_m[1] < self.max_xy_m[1]
                and self.max_height_m > 0):
            raise ValueError("geofence: min_xy_m must be below max_xy_m and max_height_m > 0, got %r" % (self,))

    @classmethod
    def square(cls, side_m: float = 4.0, max_height_m: float = 3.0, centre_xy_m=(0.0, 0.0)) -> "Geofence":
        half = side_m / 2.0
        return cls((centre_xy_m[0] - half, centre_xy_m[1] - half), (centre_xy_m[0] + half, centre_xy_m[1] + half),
                   max_height_m)

    def contains(self, position_enu_m) -> bool:
        x, y, z = position_enu_m
        return (self.min_xy_m[0] <= x <= self.max_xy_m[0] and self.min_xy_m[1] <= y <= self.max_xy_m[1]
                and z <= self.max_height_m)


class MavlinkVehicle(Vehicle):
    """See the module docstring."""

    def __init__(self, link: MavlinkLink, geofence: Optional[Geofence] = None,
                 log: Optional[Callable[[str], None]] = None):
        self.link = link
        self.geofence = geofence
        self._log = log or (lambda message: None)
        self._requests: "queue.Queue" = queue.Queue()
        self._pending: set = set()
        self._pending_lock = threading.Lock()
        self.refusals: List[str] = []
        self.safety_reason: Optional[str] = None
        self.emergency_stops = 0
        self._worker: Optional[threading.Thread] = None
        link.add_link_lost_listener(self._on_link_lost)

    @classmethod
    def from_url(cls, url: str, geofence: Optional[Geofence] = None, log=None, **link_options) -> "MavlinkVehicle":
        return cls(MavlinkLink(LinkConfig(url=url, **link_options), logger=log), geofence, log)

    # --- lifecycle --------------------------------------------------------------------------------------------
    def connect(self, timeout_s: Optional[float] = None) -> Telemetry:
        """Connect the link (blocking, at start-up only) and start the request worker."""
        telemetry = self.link.connect(timeout_s)
        if self._worker is None:
            self._worker = threading.Thread(target=self._work, name="mavlink-vehicle", daemon=True)
            self._worker.start()
        return telemetry

    def close(self) -> None:
        if self._worker is not None:
            self._requests.put(None)
            self._worker.join(timeout=3.0)
            self._worker = None
        self.link.close()

    # --- Vehicle interface -----------------------------------------------------------------------------------
    def state(self, now_s: float) -> VehicleState:
        t = self.link.telemetry()
        position = t.position_enu_m or (math.nan, math.nan, math.nan)
        velocity = t.velocity_enu_mps or (0.0, 0.0, 0.0)
        if self.geofence is not None and t.position_enu_m is not None and self.safety_reason is None \
                and t.armed and not self.geofence.contains(position):
            self._safety_land("geofence breach at (%.2f, %.2f, %.2f) m" % position)
        battery = t.battery_remaining if math.isfinite(t.battery_remaining) else 0.0
        return VehicleState(now_s, tuple(position), tuple(velocity), t.armed, t.mode, battery,
                            connected=t.connected and not t.link_lost)

    def request_arm(self, arm: bool) -> None:
        if arm and self.safety_reason is not None:
            self.refusals.append("arm refused by the safety layer: %s (reset_safety() first)" % self.safety_reason)
            return
        self._enqueue(("arm", bool(arm)))

    def request_mode(self, mode: str) -> None:
        self._enqueue(("mode", vocabulary.normalise_mode_name(mode)))

    def send_position_target(self, x_enu_m: float, y_enu_m: float, z_enu_m: float, yaw_rad: float = 0.0) -> None:
        if self.safety_reason is None:
            self.link.set_position_setpoint_enu((x_enu_m, y_enu_m, z_enu_m), yaw_rad)

    def send_velocity_target(self, vx_enu_m_s: float, vy_enu_m_s: float, vz_enu_m_s: float,
                             yaw_rad: float = 0.0) -> None:
        if self.safety_reason is None:
            self.link.set_velocity_setpoint_enu((vx_enu_m_s, vy_enu_m_s, vz_enu_m_s), yaw_rad)

    # --- safety ----------------------------------------------------------------------------------------------
    def emergency_stop(self) -> str:
        """First call: land now. Second call: forced disarm. Returns what was done."""
        self.emergency_stops += 1
        if self.emergency_stops == 1:
            self._safety_land("emergency stop")
            return "land"
        self._log("emergency stop (second): forced disarm")
        # not through the request queue: a pending request (e.g. waiting for the offboard stream) must not delay it
        threading.Thread(target=self._force_disarm, daemon=True).start()
        return "disarm"

    def _force_disarm(self) -> None:
        try:
            self.link.disarm(force=True)
        except LinkError as exc:
            self.refusals.append(str(exc))
            self._log("forced disarm failed: %s" % exc)

    def reset_safety(self) -> None:
        """Allow flight again after a safety landing (a person decided it is safe)."""
        self.safety_reason = None
        self.emergency_stops = 0
        self.link.clear_failsafe()

    def _on_link_lost(self, reason: str) -> None:
        if self.safety_reason is None:
            self.safety_reason = "link loss: " + reason

    def _safety_land(self, reason: str) -> None:
        self.safety_reason = reason
        self._log("safety landing: %s" % reason)
        self.link.trigger_failsafe(reason)

    # --- worker ----------------------------------------------------------------------------------------------
    def _enqueue(self, request) -> None:
        with self._pending_lock:
            if request in self._pending:
                return
            self._pending.add(request)
        self._requests.put(request)

    def _work(self) -> None:
        while True:
            request = self._requests.get()
            if request is None:
                return
            kind, value = request
            try:
                if kind == "arm":
                    self.link.arm() if value else self.link.disarm()
                elif value == "OFFBOARD":
                    self.link.request_offboard()
                else:
                    self.link.set_mode(value)
            except (LinkError, ValueError) as exc:
                self.refusals.append(str(exc))
                self._log("vehicle request %s=%s failed: %s" % (kind, value, exc))
            finally:
                with self._pending_lock:
                    self._pending.discard(request)
