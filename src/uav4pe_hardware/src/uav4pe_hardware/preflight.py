"""`uav4pe-preflight`: check a live autopilot link before a real flight and refuse to clear it if anything is off.

Checks (thresholds from the manifest's `preflight` section, overridable by flags):

=============  =================================================================================================
heartbeat      a PX4 heartbeat arrives and keeps arriving (no link loss during the sample)
mode           disarmed, not in a failsafe (system status STANDBY/ACTIVE) and not in AUTO.LAND/RTL/TAKEOFF
battery        remaining charge >= min_battery_fraction
mocap          motion-capture poses arrive at >= min_mocap_rate_hz and the newest is <= max_mocap_age_s old
start_cell     the UAV is on the ground (z <= max_start_height_m) within start_cell_tolerance_m of the start cell
estimator      ESTIMATOR_STATUS reports attitude, velocity and relative position without error flags, the core
               sensors are healthy, and the local position agrees with the motion capture
=============  =================================================================================================

The command prints one line per check and "CLEARED FOR FLIGHT" (exit 0) or "NOT CLEARED" (exit 1); exit 2 on bad
arguments or when no link could be opened. With --mocap-topic it subscribes to a geometry_msgs/PoseStamped topic
(rospy) and forwards each pose to the autopilot as VISION_POSITION_ESTIMATE, so the estimator sees the motion
capture during the check; --no-mocap skips that check (emulation only: the report then says so and still
refuses the flight unless --allow-no-mocap is given too).

With --mocap-topic a ROS master must be running: the command waits for it at most --master-timeout seconds (5 by
default) and then gives up with exit 2 and a message saying so. --out is checked before the link is opened.

The checks themselves (`evaluate`) are a pure function of a telemetry snapshot and the mocap statistics.
"""
import argparse
import collections
import json
import math
import os
import sys
import threading
import time
from dataclasses import asdict, dataclass, field, replace
from typing import Callable, Deque, List, Optional, Tuple

from uav4pe_environments.output_paths import OutputPathError, check_output_file

from uav4pe_hardware.manifest import ManifestError, PreflightThresholds, load_manifest
from uav4pe_hardware.mavlink_link import HeartbeatTimeoutError, LinkConfig, LinkError, MavlinkLink, Telemetry

ESTIMATOR_REQUIRED = 1 | 2 | 4 | 8 | 32   # ATTITUDE, VELOCITY_HORIZ, VELOCITY_VERT, POS_HORIZ_REL, POS_VERT_ABS
ESTIMATOR_ERRORS = 1024 | 2048            # GPS_GLITCH, ACCEL_ERROR
CORE_SENSORS = 1 | 2 | 8                  # 3D gyro, 3D accel, absolute pressure
BAD_MODES = ("AUTO.LAND", "AUTO.RTL", "AUTO.TAKEOFF")
MAV_CMD_SET_MESSAGE_INTERVAL = 511
MAVLINK_MSG_ID_ESTIMATOR_STATUS = 230


class MocapMonitor:
    """Rate, age and last position of motion-capture poses (thread-safe; the clock is injected)."""

    def __init__(self, clock: Callable[[], float] = time.monotonic, window: int = 100):
        self._clock = clock
        self._times: Deque[float] = collections.deque(maxlen=window)
        self._lock = threading.Lock()
        self.last_position_enu_m: Optional[Tuple[float, float, float]] = None
        self.count = 0

    def observe(self, position_enu_m, stamp_s: Optional[float] = None) -> None:
        with self._lock:
            self._times.append(self._clock() if stamp_s is None else stamp_s)
            self.last_position_enu_m = tuple(float(v) for v in position_enu_m)
            self.count += 1

    def rate_hz(self) -> float:
        with self._lock:
            times = list(self._times)
        if len(times) < 2 or times[-1] <= times[0]:
            return 0.0
        return (len(times) - 1) / (times[-1] - times[0])

    def age_s(self, now: Optional[float] = None) -> float:
        with self._lock:
            if not self._times:
                return math.inf
            return (self._clock() if now is None else now) - self._times[-1]


@dataclass(frozen=True)
class Check:
    name: str
    passed: bool
    detail: str


@dataclass(frozen=True)
class PreflightConfig:
    thresholds: PreflightThresholds = PreflightThresholds()
    start_xy_m: Tuple[float, float] = (0.0, 0.0)
    require_mocap: bool = True
    heartbeat_timeout_s: float = 5.0


@dataclass
class PreflightReport:
    checks: List[Check] = field(default_factory=list)

    @property
    def cleared(self) -> bool:
        return bool(self.checks) and all(c.passed for c in self.checks)

    def text(self) -> str:
        lines = ["%-10s %s  %s" % (c.name, "PASS" if c.passed else "FAIL", c.detail) for c in self.checks]
        lines.append("CLEARED FOR FLIGHT" if self.cleared else
                     "NOT CLEARED: " + ", ".join(c.name for c in self.checks if not c.passed))
        return "\n".join(lines)


def evaluate(t: Telemetry, mocap: Optional[MocapMonitor], config: PreflightConfig, now: float,
             link_lost_during_sample: bool = False) -> List[Check]:
    """The preflight checks on one telemetry snapshot (pure)."""
    th = config.thresholds
    checks = []
    age = now - t.heartbeat_time_s if t.connected else math.inf
    ok = t.connected and not t.link_lost and not link_lost_during_sample and age < 2.0
    checks.append(Check("heartbeat", ok, "autopilot %d/%d, last heartbeat %.2f s ago%s"
                        % (t.autopilot_system, t.autopilot_component, age,
                           ", link lost during the check" if link_lost_during_sample else "")
                        if t.connected else "no heartbeat"))
    ok = t.connected and not t.armed and t.system_status in (3, 4) and t.mode not in BAD_MODES \
        and not t.mode.startswith("UNKNOWN")
    checks.append(Check("mode", ok, "mode %s, %s, system status %d (3 standby, 4 active)"
                        % (t.mode, "ARMED" if t.armed else "disarmed", t.system_status)))
    ok = math.isfinite(t.battery_remaining) and t.battery_remaining >= th.min_battery_fraction
    checks.append(Check("battery", ok, "%s remaining (minimum %.0f %%), %.2f V"
                        % ("%.0f %%" % (100 * t.battery_remaining) if math.isfinite(t.battery_remaining)
                           else "unknown", 100 * th.min_battery_fraction, t.battery_voltage_v)))
    if mocap is None:
        checks.append(Check("mocap", not config.require_mocap, "no motion-capture source (--no-mocap)"))
    else:
        rate, mocap_age = mocap.rate_hz(), mocap.age_s(now)
        ok = rate >= th.min_mocap_rate_hz and mocap_age <= th.max_mocap_age_s
        checks.append(Check("mocap", ok, "%d poses, %.1f Hz (minimum %.0f), newest %.3f s old (maximum %.2f)"
                            % (mocap.count, rate, th.min_mocap_rate_hz, mocap_age, th.max_mocap_age_s)))
    if t.position_enu_m is None:
        checks.append(Check("start_cell", False, "no LOCAL_POSITION_NED from the autopilot"))
    else:
        x, y, z = t.position_enu_m
        offset = math.hypot(x - config.start_xy_m[0], y - config.start_xy_m[1])
        ok = offset <= th.start_cell_tolerance_m and z <= th.max_start_height_m
        checks.append(Check("start_cell", ok, "at (%.2f, %.2f, %.2f) m, %.3f m from the start cell (maximum %.3f)"
                            % (x, y, z, offset, th.start_cell_tolerance_m)))
    problems = []
    if t.estimator_flags & ESTIMATOR_REQUIRED != ESTIMATOR_REQUIRED:
        problems.append("estimator flags 0x%x lack 0x%x" % (t.estimator_flags,
                                                             ESTIMATOR_REQUIRED & ~t.estimator_flags))
    if t.estimator_flags & ESTIMATOR_ERRORS:
        problems.append("estimator error flags 0x%x" % (t.estimator_flags & ESTIMATOR_ERRORS))
    unhealthy = t.sensors_present & CORE_SENSORS & ~t.sensors_health
    if unhealthy:
        problems.append("unhealthy sensors 0x%x" % unhealthy)
    if mocap is not None and mocap.last_position_enu_m is not None and t.position_enu_m is not None:
        gap = math.dist(mocap.last_position_enu_m, t.position_enu_m)
        if gap > th.max_estimate_to_mocap_m:
            problems.append("local position %.2f m from the motion capture (maximum %.2f)"
                            % (gap, th.max_estimate_to_mocap_m))
    checks.append(Check("estimator", not problems, "; ".join(problems) or "flags 0x%x, sensors healthy"
                        % t.estimator_flags))
    return checks


def run_preflight(link: MavlinkLink, mocap: Optional[MocapMonitor], config: PreflightConfig,
                  clock: Callable[[], float] = time.monotonic, progress: Callable[[str], None] = None) -> \
        PreflightReport:
    """Connect (if needed), watch the link for `sample_s`, then evaluate."""
    progress = progress or (lambda message: None)
    if not link.telemetry().connected:
        try:
            link.connect(config.heartbeat_timeout_s)
        except HeartbeatTimeoutError as exc:
            return PreflightReport([Check("heartbeat", False, str(exc))])
    # ESTIMATOR_STATUS is not in every PX4 release's onboard stream set: ask for it (best effort)
    try:
        link.command_long(MAV_CMD_SET_MESSAGE_INTERVAL, (MAVLINK_MSG_ID_ESTIMATOR_STATUS, 1e6), retries=1)
    except LinkError as exc:
        progress("could not request ESTIMATOR_STATUS at 1 Hz: %s" % exc)
    losses_before = link.stats.link_losses
    progress("sampling the link for %.1f s" % config.thresholds.sample_s)
    deadline = clock() + config.thresholds.sample_s
    while clock() < deadline:
        time.sleep(0.05)
    lost = link.stats.link_losses != losses_before
    return PreflightReport(evaluate(link.telemetry(), mocap, config, clock(), lost))


def _subscribe_mocap(topic: str, monitor: MocapMonitor, link: Optional[MavlinkLink]):
    """rospy subscriber feeding the monitor and (when `link` is given) forwarding poses to the autopilot."""
    import rospy
    from geometry_msgs.msg import PoseStamped

    from uav4pe_environments import frames

    def on_pose(msg):
        p, q = msg.pose.position, msg.pose.orientation
        monitor.observe((p.x, p.y, p.z))
        if link is not None:
            link.send_vision_position_estimate((p.x, p.y, p.z), frames.quaternion_to_euler(q.w, q.x, q.y, q.z))

    rospy.init_node("uav4pe_preflight", anonymous=True, disable_signals=True)
    return rospy.Subscriber(topic, PoseStamped, on_pose, queue_size=10)


def wait_for_master(timeout_s: float, clock: Callable[[], float] = time.monotonic) -> None:
    """Return once the ROS master answers; ConnectionError naming its URI after ``timeout_s`` seconds."""
    import socket

    import rosgraph
    uri = rosgraph.get_master_uri()
    master = rosgraph.Master("/uav4pe_preflight_probe", master_uri=uri)
    deadline = clock() + timeout_s
    saved = socket.getdefaulttimeout()
    socket.setdefaulttimeout(max(0.1, min(1.0, timeout_s)))  # an unreachable host must not block past the deadline
    try:
        while True:
            try:
                master.getPid()
                return
            except Exception:  # refused, timed out or not yet serving: all mean "no master yet"
                if clock() >= deadline:
                    raise ConnectionError("no ROS master at %s after %.1f s (--mocap-topic needs one): start roscore "
                                          "or the motion-capture bridge, check ROS_MASTER_URI, or raise "
                                          "--master-timeout" % (uri, timeout_s)) from None
                time.sleep(0.1)
    finally:
        socket.setdefaulttimeout(saved)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="uav4pe-preflight", description="Check a live autopilot link before "
                                     "flight; exit 0 only when cleared.")
    parser.add_argument("--manifest", default="", help="hardware manifest YAML (default: the reference UAV)")
    parser.add_argument("--fcu-url", default="", help="autopilot link URL (default: the manifest's, "
                        "/dev/ttyAMA0:921600)")
    parser.add_argument("--mocap-topic", default="", help="geometry_msgs/PoseStamped motion-capture topic")
    parser.add_argument("--no-forward", action="store_true", help="do not forward mocap poses to the autopilot")
    parser.add_argument("--no-mocap", action="store_true", help="no motion capture (emulation)")
    parser.add_argument("--allow-no-mocap", action="store_true", help="with --no-mocap: do not fail on it")
    parser.add_argument("--min-battery", type=float, default=None, help="minimum battery fraction 0..1")
    parser.add_argument("--sample-s", type=float, default=None, help="seconds to watch the link")
    parser.add_argument("--heartbeat-timeout", type=float, default=5.0)
    parser.add_argument("--start-x", type=float, default=0.0, help="start cell x, ENU m (default 0)")
    parser.add_argument("--start-y", type=float, default=0.0, help="start cell y, ENU m (default 0)")
    parser.add_argument("--master-timeout", type=float, default=5.0,
                        help="seconds to wait for the ROS master with --mocap-topic (default 5)")
    parser.add_argument("--out", default="", help="also write the report as JSON here")
    args = parser.parse_args(argv)
    try:
        if args.out:
            check_output_file(args.out)
        if not (args.master_timeout > 0 and math.isfinite(args.master_timeout)):
            raise ValueError("--master-timeout must be a positive number of seconds, got %r" % args.master_timeout)
        manifest = load_manifest(args.manifest or None)
        thresholds = manifest.preflight
        if args.min_battery is not None:
            if not 0.0 <= args.min_battery <= 1.0:
                raise ValueError("--min-battery must be in 0..1, got %r" % args.min_battery)
            thresholds = replace(thresholds, min_battery_fraction=args.min_battery)
        if args.sample_s is not None:
            if not args.sample_s > 0:
                raise ValueError("--sample-s must be > 0")
            thresholds = replace(thresholds, sample_s=args.sample_s)
        if not args.mocap_topic and not args.no_mocap:
            raise ValueError("give --mocap-topic TOPIC, or --no-mocap for a vehicle without motion capture")
        if args.mocap_topic:
            wait_for_master(args.master_timeout)
        config = PreflightConfig(thresholds, (args.start_x, args.start_y), require_mocap=not args.allow_no_mocap,
                                 heartbeat_timeout_s=args.heartbeat_timeout)
        link = MavlinkLink(LinkConfig(url=args.fcu_url or manifest.fcu_url, failsafe_land_on_link_loss=False))
        link.open()
    except (ManifestError, OutputPathError, ValueError, ConnectionError, OSError) as exc:
        print("uav4pe-preflight: error: %s" % exc, file=sys.stderr)
        return 2
    try:
        mocap = None
        if args.mocap_topic:
            mocap = MocapMonitor()
            _subscribe_mocap(args.mocap_topic, mocap, None if args.no_forward else link)
        report = run_preflight(link, mocap, config, progress=lambda m: print("uav4pe-preflight: " + m,
                                                                             file=sys.stderr, flush=True))
    finally:
        link.close()
    print(report.text(), flush=True)
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as handle:
            json.dump({"cleared": report.cleared, "checks": [asdict(c) for c in report.checks]}, handle, indent=2)
        os.replace(tmp, args.out)
    return 0 if report.cleared else 1


if __name__ == "__main__":
    sys.exit(main())
