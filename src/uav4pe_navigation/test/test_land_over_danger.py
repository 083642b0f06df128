#!/usr/bin/env python3
"""rostest: the test plays the planner (Explore every period); when the UAV is over a dangerous cell it commands
Land, and the UAV must touch down on a safe cell, never on the dangerous one."""
import os
import sys
import unittest

import rospy
import rostest
from uav4pe_msgs.msg import Action, MissionState

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mission_watch import MissionWatch  # noqa: E402

SAFE, DANGEROUS = 0, -3


class TestLandOverDanger(unittest.TestCase):
    def test_land_over_dangerous_area_ends_on_safe_cell(self):
        watch = MissionWatch()
        pub = rospy.Publisher("/uav4pe_mission_planner/command", Action, queue_size=10, latch=True)
        period = 10.0
        decision = 0
        landing_from = None

        def poll(w):
            s = w.latest()
            if s is None or w.map is None:
                return None
            if s.flight_state == MissionState.EXPLORING and w.cell_code(s.cell_row, s.cell_col) == DANGEROUS:
                return ("danger", s)
            if s.mission_time_s >= due + period - 0.2 - 1e-6:
                return ("next", s)
            return None

        # Explore every period (stamped with its due time, as the planner does) until over a dangerous cell.
        while landing_from is None:
            due = decision * period
            msg = Action(action=Action.EXPLORE, decision_number=decision + 1)
            msg.header.stamp = rospy.Time.from_sec(due)
            pub.publish(msg)
            decision += 1
            kind, state = watch.wait_for(poll, timeout_wall_s=30, what="a dangerous cell or the next decision")
            self.assertLess(state.mission_time_s, 600, "never flew over a dangerous cell")
            if kind == "danger":
                landing_from = state
        rospy.loginfo("over dangerous cell (%d, %d) at %.1f s: commanding Land",
                      landing_from.cell_row, landing_from.cell_col, landing_from.mission_time_s)
        land = Action(action=Action.LAND, decision_number=decision + 1)
        land.header.stamp = rospy.Time.from_sec(landing_from.mission_time_s)
        pub.publish(land)
        landed = watch.wait_for(
            lambda w: (w.latest().flight_state == MissionState.LANDED and w.latest().altitude_m < 0.05
                       and w.latest().mission_time_s > landing_from.mission_time_s) and w.latest(),
            timeout_wall_s=60, what="the UAV landed after the Land command")
        self.assertEqual(watch.cell_code(landed.cell_row, landed.cell_col), SAFE,
                         "landed on cell (%d, %d)" % (landed.cell_row, landed.cell_col))
        with watch.lock:
            after = [s for s in watch.states if s.mission_time_s >= landing_from.mission_time_s]
        for s in after:
            if s.altitude_m < 0.05:
                self.assertNotEqual(watch.cell_code(s.cell_row, s.cell_col), DANGEROUS)


if __name__ == "__main__":
    rospy.init_node("test_land_over_danger")
    rostest.rosrun("uav4pe_navigation", "test_land_over_danger", TestLandOverDanger, sys.argv)
