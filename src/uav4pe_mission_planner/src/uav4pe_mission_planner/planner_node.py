"""The mission planner node: one planner decision per planning period, on the mission clock.

Subscribes
  ~state (uav4pe_msgs/MissionState, remapped to the navigation's): what the navigation reports (flight state,
      battery, explored fraction, surface, target found, mission time), which the configuration's formulation turns
      into its observation, with the tick period and the mission clock's origin. Messages with an unknown flight
      state are rejected with a throttled warning.
Publishes
  ~command (uav4pe_msgs/Action, latched): each decision, stamped with the ROS time of its due time, with the planner
      information (tree queries, planning time, root values and visits by navigation command, belief over the
      flight states before the decision).
  /diagnostics (diagnostic_updater, 1 Hz of ROS time): "planner" (decisions, planning time, the next due time; WARN
      when a decision is late).
Parameters
  ~conf (str, "conf7.1"): configuration name (a shipped YAML or an original INI) or a file path.
  ~seed (int, 0): seed of the planner's random generator.
  planning_period_s (float, 10.0) and first_decision_s (float, 0.0), from the mission's namespace (mission.launch
      sets them once there, for the navigation as well): decision k is due at mission time first + k * period.
  ~state_wait_s (2.0): decision k observes the mission state of the navigation tick before its due time (as the
      headless simulator does), waiting up to this many wall seconds for it.
Mission time: under sim time (the emulated modes) ROS time itself; on the wall clock (real mode) ROS time minus the
navigation's mission_start, which the node takes from the first MissionState. Decisions stop after the
configuration's nSteps. A configuration that does not load makes the node exit at once with the loader's message
(the navigation loads the same configuration and stops the launch). The mode launch files do not require this node:
when it dies the navigation's watchdog lands the UAV on a safe cell.
"""
import math
import sys
import threading
import time

import diagnostic_updater
import rospy
from diagnostic_msgs.msg import DiagnosticStatus
from rosgraph_msgs.msg import Clock
from uav4pe_msgs.msg import Action, MissionState

from uav4pe_environments.schedule import CLOCK_TOLERANCE_S, Periodic, reached
from uav4pe_environments.vocabulary import N_ACTIONS, N_FLIGHT_STATES

from uav4pe_mission_planner.config import load_config
from uav4pe_mission_planner.formulation import NavigationReport
from uav4pe_mission_planner.policy import make_policy


class PlannerNode:
    """Wires the policy to ROS; the decision loop runs in the main thread, callbacks only store the state."""

    def __init__(self, policy, n_steps, period_s, first_decision_s, state_wait_s):
        self.policy = policy
        self.n_steps = n_steps
        self.period_s = period_s
        self.first_decision_s = first_decision_s
        self.state_wait_s = state_wait_s
        self.cond = threading.Condition()
        self.latest = None          # (the latest MissionState, its NavigationReport)
        self.decisions = 0
        self.origin_ns = 0          # ROS time of mission time 0
        self.next_due_s = first_decision_s
        self.last_planning_s = math.nan
        self.pub = rospy.Publisher("~command", Action, queue_size=10, latch=True)
        self.diagnostics = diagnostic_updater.Updater()
        self.diagnostics.setHardwareID("none")
        self.diagnostics.add("planner", self.diagnose)
        rospy.Subscriber("~state", MissionState, self.on_state, queue_size=50)

    def on_state(self, msg):
        if msg.flight_state >= N_FLIGHT_STATES:
            rospy.logwarn_throttle(5.0, "mission planner: ignoring a MissionState with unknown flight_state %d"
                                   % msg.flight_state)
            return
        try:
            report = report_of(msg)
        except ValueError as error:
            rospy.logwarn_throttle(5.0, "mission planner: ignoring a MissionState: %s" % error)
            return
        with self.cond:
            self.latest = (msg, report)
            self.cond.notify_all()

    def wait_for_mission_start(self):
        """The navigation's mission clock origin (ROS nanoseconds) from its first state; None on shutdown."""
        with self.cond:
            while not rospy.is_shutdown():
                if self.latest is not None:
                    return self.latest[0].mission_start.to_nsec()
                self.cond.wait(0.1)
        return None

    def mission_not_started(self, wait_s):
        """True when the navigation's mission has had no decision yet (its states, waited for up to `wait_s` wall
        seconds, count no command): then this start is the mission's, and decision 0 is due whatever the clock
        reads (an emulation bridge's clock runs from its own start, and the planner may take a while to come up).
        False without any state (nothing says the mission is new) or after a decision (a restart)."""
        deadline = time.monotonic() + wait_s
        with self.cond:
            while self.latest is None and not rospy.is_shutdown():
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self.cond.wait(min(left, 0.1))
            return self.latest is not None and self.latest[0].command_count == 0

    def _observation(self, due_s):
        """The navigation's report of the tick before `due_s` (or the latest one after a wall-clock wait)."""
        deadline = time.monotonic() + self.state_wait_s
        with self.cond:
            while not rospy.is_shutdown():
                state = None if self.latest is None else self.latest[0]
                if state is not None and reached(state.mission_time_s, due_s - state.tick_period_s,
                                                 CLOCK_TOLERANCE_S):
                    break
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self.cond.wait(min(left, 0.1))
            return None if self.latest is None else self.latest[1]

    def run(self, origin_ns, now_s=0.0, fresh=False):
        """Decide at every due time (mission seconds) from `now_s` on: a planner (re)started mid-mission (more than
        one period after the first due time, unless the mission is `fresh`: no decision yet) joins at the next due
        time instead of replaying the decisions it missed (its policy starts again from the initial belief)."""
        self.policy.reset()
        self.origin_ns = origin_ns
        last_action = None
        schedule = Periodic(self.period_s, self.first_decision_s, what="planning_period_s")
        first_slot = 0 if fresh else schedule.join_index(now_s)  # at once within the first period, else the next
        while not rospy.is_shutdown() and self.decisions < self.n_steps:
            due = schedule.time_of(first_slot + self.decisions)
            self.next_due_s = due
            stamp_ns = origin_ns + int(round(due * 1e9))
            if not wait_until(stamp_ns * 1e-9, self.diagnostics.update):
                return
            if last_action is not None:
                report = self._observation(due)
                if report is not None:
                    observe(self.policy, last_action, report)
            start = time.perf_counter()
            action, info = self.policy.act()
            self.last_planning_s = time.perf_counter() - start
            self.decisions += 1
            last_action = int(action)
            self.pub.publish(action_message(action, self.decisions, info,
                                            rospy.Time(stamp_ns // 10 ** 9, stamp_ns % 10 ** 9),
                                            getattr(self.policy, "formulation", None)))
        self.next_due_s = math.nan

    def diagnose(self, stat):
        now_s = rospy.get_rostime().to_nsec() * 1e-9 - self.origin_ns * 1e-9
        late = math.isfinite(self.next_due_s) and now_s > self.next_due_s + self.period_s
        if late:
            stat.summary(DiagnosticStatus.WARN, "decision due at %.1f s is late" % self.next_due_s)
        elif self.decisions >= self.n_steps:
            stat.summary(DiagnosticStatus.OK, "done: %d decisions" % self.decisions)
        else:
            stat.summary(DiagnosticStatus.OK, "%d of %d decisions" % (self.decisions, self.n_steps))
        stat.add("decisions", "%d / %d" % (self.decisions, self.n_steps))
        stat.add("planning period (s)", "%.1f" % self.period_s)
        stat.add("next due (mission s)", "%.1f" % self.next_due_s)
        stat.add("last planning time (s)", "%.4f" % self.last_planning_s)
        stat.add("observed state", "none yet" if self.latest is None else str(self.latest[1].flight_state))
        return stat


def report_of(msg) -> NavigationReport:
    """The planner's NavigationReport of a uav4pe_msgs/MissionState."""
    return NavigationReport(flight_state=int(msg.flight_state),
                            battery_fraction=min(1.0, max(0.0, float(msg.battery_fraction))),
                            explored_fraction=min(1.0, max(0.0, float(msg.explored_fraction))),
                            surface_type=int(msg.surface_type), target_found=bool(msg.target_found),
                            mission_time_s=max(0.0, float(msg.mission_time_s)))


def observe(policy, action, report: NavigationReport) -> None:
    """Everything the navigation reported to a policy that takes it, else the flight state."""
    if hasattr(policy, "observe_report"):
        policy.observe_report(action, report)
    else:
        policy.observe(action, report.flight_state)


def wait_until(due_s, idle=lambda: None):
    """Block until ROS time reaches `due_s`, calling `idle` (the diagnostics) while waiting; False on shutdown.
    (rospy.sleep is not used: under sim time, called while the clock still reads 0 it counts the duration from the
    first clock message instead of from 0.)"""
    if rospy.rostime.is_wallclock():
        while not rospy.is_shutdown():
            now_s = rospy.get_rostime().to_sec()
            if reached(now_s, due_s, CLOCK_TOLERANCE_S):
                return True
            idle()
            time.sleep(min(due_s - now_s, 0.1))
        return False
    cond = rospy.rostime.get_rostime_cond()
    while not rospy.is_shutdown():
        if reached(rospy.get_rostime().to_sec(), due_s, CLOCK_TOLERANCE_S):
            return True
        idle()
        with cond:
            cond.wait(0.1)
    return False


def _info(info, key, default):
    value = info.get(key, default) if isinstance(info, dict) else getattr(info, key, default)
    return default if value is None else value


def action_message(action, decision_number, info, stamp, formulation=None):
    """The uav4pe_msgs/Action of a decision and its planner information; with the policy's `formulation`, root
    values and visits are given by navigation command (its actions may be more, or named otherwise)."""
    msg = Action(action=int(action), decision_number=decision_number)
    msg.header.stamp = stamp
    msg.tree_queries = int(_info(info, "tree_queries", 0))
    msg.planning_time_s = float(_info(info, "planning_time_s", 0.0))
    values = _info(info, "root_values", [math.nan] * N_ACTIONS)
    visits = _info(info, "root_visits", [0] * N_ACTIONS)
    if formulation is not None:
        values, visits = formulation.per_command(values, visits)
    msg.root_values = [float(v) for v in values]
    msg.root_visits = [int(v) for v in visits]
    msg.belief = [float(v) for v in _info(info, "belief", [1.0] + [0.0] * (N_FLIGHT_STATES - 1))]
    return msg


def warm_up(config, seed):
    """Run one act/observe/act cycle on a throwaway policy so that compiled kernels are ready before the
    mission: the first real decisions then take their usual milliseconds."""
    policy = make_policy(config, seed)
    policy.reset()
    action, _ = policy.act()
    observe(policy, int(action), NavigationReport(flight_state=0, battery_fraction=1.0, explored_fraction=0.0,
                                                  surface_type=1, target_found=False, mission_time_s=0.0))
    policy.act()


def main(argv=None):
    rospy.init_node("uav4pe_mission_planner", argv=argv if argv is not None else sys.argv)
    conf = str(rospy.get_param("~conf", "conf7.1"))
    seed = rospy.get_param("~seed", 0)
    try:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError("~seed must be a non-negative integer, got %r" % (seed,))
        config = load_config(conf)
        period_s = float(rospy.get_param("planning_period_s", 10.0))
        first_s = float(rospy.get_param("first_decision_s", 0.0))
        if not (period_s > 0 and first_s >= 0):
            raise ValueError("%s must be > 0 and %s >= 0" % (rospy.resolve_name("planning_period_s"),
                                                             rospy.resolve_name("first_decision_s")))
    except Exception as err:  # the loader's errors name the file and key: report them and stop the launch
        rospy.logfatal("mission planner: %s" % err)
        sys.stderr.write("mission planner: %s\n" % err)
        return 1
    warm_up(config, seed)
    node = PlannerNode(make_policy(config, seed), int(config.n_steps), period_s, first_s,
                       float(rospy.get_param("~state_wait_s", 2.0)))
    if not rospy.rostime.is_wallclock():
        origin_ns = 0   # the emulated modes' /clock is the mission clock
        try:  # the current sim time (the emulator repeats its clock until the mission has started)
            now = rospy.wait_for_message("/clock", Clock, timeout=120.0).clock.to_sec()
        except (rospy.ROSException, rospy.ROSInterruptException):
            now = 0.0
    else:
        origin_ns = node.wait_for_mission_start()   # the navigation's first tick
        if origin_ns is None:
            return 0
        now = (rospy.get_rostime().to_nsec() - origin_ns) * 1e-9
    fresh = node.mission_not_started(node.state_wait_s)
    rospy.loginfo("mission planner: %s (%s), seed %d, one decision every %.1f s%s"
                  % (config.name, config.policy, seed, period_s, ", from decision 0" if fresh else ""))
    node.run(origin_ns, now, fresh)
    while not rospy.is_shutdown():   # the last action stands; keep reporting
        node.diagnostics.update()
        time.sleep(0.2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
