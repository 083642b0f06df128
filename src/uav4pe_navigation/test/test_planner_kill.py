#!/usr/bin/env python3
"""rostest: the planner node is SIGKILLed mid-flight in a mode launched with its default arguments. The navigation
and the vehicle side (emulator or MAVLink bridge) keep running; the navigation's watchdog hovers, lands on the
nearest safe cell and ends the mission; the result records the planner loss."""
import os
import signal
import sys
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
import rostest
from uav4pe_msgs.msg import MissionState

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mission_watch import MissionWatch, remove_stale, touchdowns  # noqa: E402

SAFE = 0
PERIOD_S = 10.0
AIRBORNE = (MissionState.HOVERING, MissionState.EXPLORING, MissionState.INSPECTING)


def node_pid(name):
    """The process id of a running node (its own XML-RPC answer), or None when it is gone."""
    try:
        uri = rosgraph.Master("/test_planner_kill").lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/test_planner_kill")
        return pid if code == 1 else None
    except (OSError, rosgraph.MasterError, xmlrpc.client.Error):
        return None


def alive(pid):
    try:
        os.kill(pid, 0)
        return True
    except ProcessLookupError:
        return False


def read_result(out, timeout_wall_s):
    """(path, record) of the run's result file once written; looked for even after the launch began to shut down
    (with the default arguments the launch ends as soon as the navigation has written it)."""
    import glob
    import json
    deadline = time.monotonic() + timeout_wall_s
    while time.monotonic() < deadline:
        found = glob.glob(os.path.join(out, "*.result.json"))
        if found:
            with open(found[0]) as handle:
                return found[0], json.load(handle)
        time.sleep(0.1)
    raise AssertionError("no result file in %s after %.0f s" % (out, timeout_wall_s))


class TestPlannerKill(unittest.TestCase):
    def test_sigkill_of_the_planner_lands_safe_and_ends_the_mission(self):
        out, vehicle_node = rospy.get_param("~out"), rospy.get_param("~vehicle_node")
        for stale in os.listdir(out) if os.path.isdir(out) else []:
            if stale.endswith((".result.json", ".events.jsonl")):
                remove_stale(os.path.join(out, stale))
        watch = MissionWatch()
        flying = watch.wait_for(lambda w: w.latest() is not None and w.latest().flight_state in AIRBORNE
                                and w.latest().altitude_m > 0.8 and w.latest(), timeout_wall_s=240,
                                what="the UAV airborne")
        planner, navigation, vehicle = (node_pid(n) for n in ("/uav4pe_mission_planner", "/uav4pe_navigation",
                                                                vehicle_node))
        self.assertTrue(planner and navigation and vehicle, "nodes not found: %r" % ((planner, navigation, vehicle),))
        os.kill(planner, signal.SIGKILL)
        killed_at = flying.mission_time_s
        hover = watch.wait_for(lambda w: w.latest().emergency and w.latest().emergency_reason == "planner silent"
                               and w.latest(), timeout_wall_s=120, what="the failsafe hover")
        self.assertFalse(alive(planner), "the planner survived SIGKILL")
        self.assertTrue(alive(navigation) and alive(vehicle), "the navigation or %s stopped" % vehicle_node)
        # the last action came at most one period before the kill; the failsafe needs 3 periods of silence
        self.assertLess(hover.mission_time_s, killed_at + 4 * PERIOD_S + 1.0)
        path, result = read_result(out, timeout_wall_s=240)
        self.assertEqual(result["endReason"], "planner_lost")
        self.assertGreater(result["plannerLostAt_s"], killed_at)
        self.assertEqual(result["unsafeEvents"], 0)
        self.assertIsNone(result["notFlownReason"])
        downs = touchdowns(path)
        self.assertTrue(downs and downs[-1][1] == SAFE, "last touchdown %r" % (downs[-1:],))
        states = [s for s in watch.states if s.mission_time_s > hover.mission_time_s]
        self.assertTrue(states and states[-1].flight_state == MissionState.LANDED,
                        "the navigation stopped publishing before the landing")


if __name__ == "__main__":
    rospy.init_node("test_planner_kill")
    rostest.rosrun("uav4pe_navigation", "test_planner_kill", TestPlannerKill, sys.argv)
