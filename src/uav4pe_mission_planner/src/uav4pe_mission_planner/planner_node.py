"""The mission planner node: one planner decision per planning period, on ROS time.

Subscribes
  ~state (uav4pe_msgs/MissionState, default /uav4pe_navigation/state): the navigation's flight state, the
      planner's observation. Messages with an unknown flight state are rejected with a throttled warning.
Publishes
  ~command (uav4pe_msgs/Action, latched): each decision, stamped with its due time, with the planner information
      (tree queries, planning time, root values and visits, belief before the decision).
Parameters
  ~conf (str, "conf7.1"): configuration name (a shipped YAML or an original INI) or a file path.
  ~seed (int, 0): seed of the planner's random generator.
  ~planning_period_s (float, 10.0): ROS time between two decisions; ~first_decision_s (float, 0.0): due time of
      the first, counted from ROS time 0 under sim time, else from the node's start.
  ~state_period_s (float, 0.2): the navigation's tick; decision k observes the mission state stamped one tick
      before its due time (as the headless simulator does), waiting up to ~state_wait_s (2.0) wall seconds for it.
Decisions stop after the configuration's nSteps. A configuration that does not load makes the node exit at once
with the loader's message (the launch then stops, as the node is required).
"""
import math
import sys
import threading
import time

import rospy
from rosgraph_msgs.msg import Clock
from uav4pe_msgs.msg import Action, MissionState

from uav4pe_environments.schedule import CLOCK_TOLERANCE_S, Periodic, reached
from uav4pe_environments.vocabulary import N_ACTIONS, N_FLIGHT_STATES

from uav4pe_mission_planner.config import load_config
from uav4pe_mission_planner.policy import make_policy


class PlannerNode:
    """Wires the policy to ROS; the decision loop runs in the main thread, callbacks only store the state."""

    def __init__(self, policy, n_steps, period_s, first_decision_s, state_period_s, state_wait_s):
        self.policy = policy
        self.n_steps = n_steps
        self.period_s = period_s
        self.first_decision_s = first_decision_s
        self.state_period_s = state_period_s
        self.state_wait_s = state_wait_s
        self.cond = threading.Condition()
        self.latest = None          # (stamp_s, flight_state)
        self.decisions = 0
        self.pub = rospy.Publisher("~command", Action, queue_size=10, latch=True)
        rospy.Subscriber("~state", MissionState, self.on_state, queue_size=50)

    def on_state(self, msg):
        if msg.flight_state >= N_FLIGHT_STATES:
            rospy.logwarn_throttle(5.0, "mission planner: ignoring a MissionState with unknown flight_state %d"
                                   % msg.flight_state)
            return
        with self.cond:
            self.latest = (msg.header.stamp.to_sec(), int(msg.flight_state))
            self.cond.notify_all()

    def _observation(self, due_s):
        """The flight state of the tick before `due_s` (or the latest one after a wall-clock wait)."""
        wanted = due_s - self.state_period_s
        deadline = time.monotonic() + self.state_wait_s
        with self.cond:
            while not rospy.is_shutdown():
                if self.latest is not None and reached(self.latest[0], wanted, CLOCK_TOLERANCE_S):
                    break
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self.cond.wait(min(left, 0.1))
            return None if self.latest is None else self.latest[1]

    def run(self, origin_s, now_s=0.0):
        """Decide at every due time from `now_s` on: a planner (re)started mid-mission (more than one period after
        the first due time) joins at the next due time instead of replaying the decisions it missed (its policy
        starts again from the initial belief)."""
        self.policy.reset()
        last_action = None
        schedule = Periodic(self.period_s, origin_s + self.first_decision_s, what="~planning_period_s")
        first_slot = schedule.join_index(now_s)  # at once within the first period, else the next due time
        while not rospy.is_shutdown() and self.decisions < self.n_steps:
            due = schedule.time_of(first_slot + self.decisions)
            if not wait_until(due):
                return
            if last_action is not None:
                observation = self._observation(due)
                if observation is not None:
                    self.policy.observe(last_action, observation)
            action, info = self.policy.act()
            self.decisions += 1
            last_action = int(action)
            self.pub.publish(action_message(action, self.decisions, info, rospy.Time.from_sec(due)))


def wait_until(due_s):
    """Block until ROS time reaches `due_s`; False on shutdown. (rospy.sleep is not used: under sim time, called
    while the clock still reads 0 it counts the duration from the first clock message instead of from 0.)"""
    if rospy.rostime.is_wallclock():
        while not rospy.is_shutdown():
            now_s = rospy.get_rostime().to_sec()
            if reached(now_s, due_s, CLOCK_TOLERANCE_S):
                return True
            time.sleep(min(due_s - now_s, 0.1))
        return False
    cond = rospy.rostime.get_rostime_cond()
    while not rospy.is_shutdown():
        if reached(rospy.get_rostime().to_sec(), due_s, CLOCK_TOLERANCE_S):
            return True
        with cond:
            cond.wait(0.1)
    return False


def _info(info, key, default):
    value = info.get(key, default) if isinstance(info, dict) else getattr(info, key, default)
    return default if value is None else value


def action_message(action, decision_number, info, stamp):
    """The uav4pe_msgs/Action of a decision and its planner information."""
    msg = Action(action=int(action), decision_number=decision_number)
    msg.header.stamp = stamp
    msg.tree_queries = int(_info(info, "tree_queries", 0))
    msg.planning_time_s = float(_info(info, "planning_time_s", 0.0))
    msg.root_values = [float(v) for v in _info(info, "root_values", [math.nan] * N_ACTIONS)]
    msg.root_visits = [int(v) for v in _info(info, "root_visits", [0] * N_ACTIONS)]
    msg.belief = [float(v) for v in _info(info, "belief", [1.0] + [0.0] * (N_FLIGHT_STATES - 1))]
    return msg


def warm_up(config, seed):
    """Run one act/observe/act cycle on a throwaway policy so that compiled kernels are ready before the
    mission: the first real decisions then take their usual milliseconds."""
    policy = make_policy(config, seed)
    policy.reset()
    action, _ = policy.act()
    policy.observe(int(action), 0)
    policy.act()


def main(argv=None):
    rospy.init_node("uav4pe_mission_planner", argv=argv if argv is not None else sys.argv)
    conf = str(rospy.get_param("~conf", "conf7.1"))
    seed = rospy.get_param("~seed", 0)
    try:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError("~seed must be a non-negative integer, got %r" % (seed,))
        config = load_config(conf)
        period_s = float(rospy.get_param("~planning_period_s", 10.0))
        first_s = float(rospy.get_param("~first_decision_s", 0.0))
        if not (period_s > 0 and first_s >= 0):
            raise ValueError("~planning_period_s must be > 0 and ~first_decision_s >= 0")
    except Exception as err:  # the loader's errors name the file and key: report them and stop the launch
        rospy.logfatal("mission planner: %s" % err)
        sys.stderr.write("mission planner: %s\n" % err)
        return 1
    warm_up(config, seed)
    node = PlannerNode(make_policy(config, seed), int(config.n_steps), period_s, first_s,
                       float(rospy.get_param("~state_period_s", 0.2)), float(rospy.get_param("~state_wait_s", 2.0)))
    if rospy.get_param("/use_sim_time", False):
        origin = 0.0
        try:  # the current sim time (the emulator repeats its clock until the mission has started)
            now = rospy.wait_for_message("/clock", Clock, timeout=120.0).clock.to_sec()
        except (rospy.ROSException, rospy.ROSInterruptException):
            now = 0.0
    else:
        origin = now = rospy.get_rostime().to_sec()
    rospy.loginfo("mission planner: %s (%s), seed %d, one decision every %.1f s"
                  % (config.name, config.policy, seed, period_s))
    node.run(origin, now)
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
