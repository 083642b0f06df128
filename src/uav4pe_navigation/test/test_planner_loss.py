#!/usr/bin/env python3
"""rostest: when the planner node dies mid-mission, the navigation notices (no action for 3 planning periods),
hovers, then lands on the nearest safe cell."""
import os
import sys
import unittest

import rosnode
import rospy
import rostest
from uav4pe_msgs.msg import MissionState

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mission_watch import MissionWatch  # noqa: E402

SAFE = 0
PERIOD_S = 10.0


class TestPlannerLoss(unittest.TestCase):
    def test_silent_planner_leads_to_hover_then_safe_landing(self):
        watch = MissionWatch()
        flying = watch.wait_for(lambda w: w.latest() is not None and w.latest().mission_time_s > 40.0 and
                                w.latest().flight_state == MissionState.EXPLORING and w.latest(),
                                timeout_wall_s=90, what="the UAV exploring after 40 s")
        killed_at = flying.mission_time_s
        self.assertEqual(rosnode.kill_nodes(["/uav4pe_mission_planner"])[1], [], "could not kill the planner")
        hover = watch.wait_for(lambda w: w.latest().emergency and w.latest().flight_state == MissionState.HOVERING
                               and w.latest(), timeout_wall_s=60, what="the failsafe hover")
        self.assertEqual(hover.emergency_reason, "planner silent")
        # the last action came at most one period before the kill; the failsafe needs 3 periods of silence
        self.assertGreater(hover.mission_time_s, killed_at + 2 * PERIOD_S - 0.5)
        self.assertLess(hover.mission_time_s, killed_at + 4 * PERIOD_S + 0.5)
        watch.wait_for(lambda w: w.latest().flight_state == MissionState.LANDING, timeout_wall_s=30,
                       what="the failsafe landing")
        landed = watch.wait_for(lambda w: w.latest().flight_state == MissionState.LANDED and
                                w.latest().altitude_m < 0.05 and w.latest(), timeout_wall_s=60,
                                what="the UAV landed")
        self.assertEqual(watch.cell_code(landed.cell_row, landed.cell_col), SAFE)


if __name__ == "__main__":
    rospy.init_node("test_planner_loss")
    rostest.rosrun("uav4pe_navigation", "test_planner_loss", TestPlannerLoss, sys.argv)
