#!/usr/bin/env python3
"""rostest: a whole conf0 mission on map-16AD in simulation mode explores 100 %, finds the target and lands on a
safe cell."""
import os
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mission_watch import MissionWatch, remove_stale, touchdowns, wait_for_result  # noqa: E402

SAFE = 0


class TestConf0Mission(unittest.TestCase):
    def test_explores_everything_finds_target_lands_safe(self):
        out = rospy.get_param("~out")
        path = os.path.join(out, "conf0_map-16AD_seed0_vision.result.json")
        remove_stale(path)
        watch = MissionWatch()
        result = wait_for_result(path, timeout_wall_s=150)
        self.assertEqual(result["exploredArea"], 100.0)
        self.assertEqual(result["targetFound"], 1)
        self.assertEqual(result["endReason"], "explored_and_landed")
        self.assertEqual(result["unsafeEvents"], 0)
        downs = touchdowns(path)
        self.assertTrue(downs, "the UAV never touched down")
        self.assertEqual(downs[-1][1], SAFE, "last touchdown on cell %s with code %s" % downs[-1])
        last = watch.latest()
        self.assertIsNotNone(last, "no MissionState received")
        self.assertTrue(last.target_found)
        self.assertAlmostEqual(last.explored_fraction, 1.0)
        self.assertEqual(watch.cell_code(last.cell_row, last.cell_col), SAFE)


if __name__ == "__main__":
    rospy.init_node("test_mission_conf0")
    rostest.rosrun("uav4pe_navigation", "test_mission_conf0", TestConf0Mission, sys.argv)
