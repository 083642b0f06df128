#!/usr/bin/env python3
"""rostest: a whole conf0 mission on map-16A with vision detection: the camera finds the target, within half a
cell of the marker, before the UAV reaches the target cell; the mission state reports it and the surface; and,
thanks to the vision lock-step, the mission is the headless simulator's with vision in the loop, event for event
where it matters (same target time and place, same explored cells, same actions)."""
import json
import math
import os
import sys
import threading
import unittest

import rospkg
import rospy
import rostest
from uav4pe_msgs.msg import MarkerDetectionArray, SurfaceObservation

# the simulation-mode test helpers of uav4pe_environments (result file, mission states)
sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("uav4pe_environments"), "test"))
from mission_watch import MissionWatch, remove_stale, wait_for_result  # noqa: E402

TARGET_XY_M = (1.25, 1.25)  # cell [3, 3] of map-16A
HALF_CELL_M = 0.125


class Recorder:
    def __init__(self, topic, msg_type):
        self.lock = threading.Lock()
        self.messages = []
        rospy.Subscriber(topic, msg_type, self._on, queue_size=1000)

    def _on(self, msg):
        with self.lock:
            self.messages.append(msg)

    def all(self):
        with self.lock:
            return list(self.messages)


class TestVisionMission(unittest.TestCase):
    def test_camera_finds_the_target(self):
        out = rospy.get_param("~out")
        path = os.path.join(out, "conf0_map-16A_seed0_vision.result.json")
        remove_stale(path)
        watch = MissionWatch()
        surfaces = Recorder("/uav4pe_vision/surface", SurfaceObservation)
        markers = Recorder("/uav4pe_vision/markers", MarkerDetectionArray)
        result = wait_for_result(path, timeout_wall_s=200)
        self.assertEqual(result["targetFound"], 1)
        self.assertEqual(result["navigationSettings"], "navigation+vision")
        self.assertEqual(result["endReason"], "explored_and_landed")
        with open(path.replace(".result.json", ".events.jsonl")) as handle:
            events = [json.loads(line) for line in handle if line.strip()]
        found = [e for e in events if e["event"] == "target_found"]
        self.assertEqual(len(found), 1)
        self.assertEqual(found[0]["source"], "vision")
        self.assertEqual(found[0]["cell"], [3, 3])
        x, y = found[0]["position_m"]
        self.assertLess(math.hypot(x - TARGET_XY_M[0], y - TARGET_XY_M[1]), HALF_CELL_M)
        reached = [e["t"] for e in events if e["event"] == "cell_reached" and e["cell"] == [3, 3]]
        self.assertTrue(not reached or found[0]["t"] <= reached[0], "the camera should see the marker first")

        with watch.lock:
            all_states = list(watch.states)
        last = all_states[-1]
        self.assertTrue(last.target_found)
        self.assertLess(math.hypot(last.target_position.x - x, last.target_position.y - y), 1e-3)
        # The mission state carries the camera's surface type: flying over the red and the green areas shows both.
        reported = {m.surface_type for m in all_states}
        self.assertTrue({SurfaceObservation.SAFE, SurfaceObservation.DANGEROUS} <= reported,
                        "surface types in the mission state: %s" % sorted(reported))
        over = {}
        for m in all_states:
            over.setdefault(m.surface_type, set()).add((m.cell_row, m.cell_col))
        self.assertTrue(over[SurfaceObservation.DANGEROUS] & {(r, c) for r in range(6, 12) for c in range(0, 6)})
        seen = {m.surface_type for m in surfaces.all()}
        self.assertTrue({SurfaceObservation.SAFE, SurfaceObservation.DANGEROUS,
                         SurfaceObservation.UNKNOWN} <= seen, "surface types seen: %s" % sorted(seen))
        self.assertTrue(any(d.is_target and d.located for m in markers.all() for d in m.markers))

        from uav4pe_experiments.simulator import run_mission
        headless = run_mission("conf0", "map-16A", seed=0, vision=True)
        want = headless.to_record()
        for key in ("targetFound", "timeToTarget_s", "exploredArea", "actionSequence", "endReason",
                    "timeToFullExploration_s", "unsafeEvents", "navigationSettings"):
            self.assertEqual(result[key], want[key], "%s: ROS %r, headless %r" % (key, result[key], want[key]))
        headless_found = [e for e in headless.events if e["event"] == "target_found"]
        self.assertEqual(found, headless_found)
        explored = [e["cell"] for e in events if e["event"] == "cell_reached" and e.get("newly_explored")]
        self.assertEqual(explored, [e["cell"] for e in headless.events
                                    if e["event"] == "cell_reached" and e.get("newly_explored")])


if __name__ == "__main__":
    rospy.init_node("test_mission_vision")
    rostest.rosrun("uav4pe_navigation", "test_mission_vision", TestVisionMission)
