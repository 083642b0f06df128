"""Helpers of the simulation-mode rostest nodes: watch the mission topics and wait for the run's result file."""
import json
import os
import threading
import time

import rospy
from uav4pe_msgs.msg import Map, MissionState


class MissionWatch:
    """Keeps every MissionState and the latest Map published by the navigation."""

    def __init__(self):
        self.lock = threading.RLock()
        self.states = []
        self.map = None
        rospy.Subscriber("/uav4pe_navigation/state", MissionState, self._on_state, queue_size=1000)
        rospy.Subscriber("/uav4pe_navigation/map", Map, self._on_map, queue_size=10)

    def _on_state(self, msg):
        with self.lock:
            self.states.append(msg)

    def _on_map(self, msg):
        with self.lock:
            self.map = msg

    def latest(self):
        with self.lock:
            return self.states[-1] if self.states else None

    def cell_code(self, row, col):
        with self.lock:
            grid = self.map
        return grid.cells[row * grid.width + col]

    def wait_for(self, condition, timeout_wall_s, what):
        deadline = time.monotonic() + timeout_wall_s
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self.lock:
                value = condition(self)
            if value:
                return value
            time.sleep(0.02)
        raise AssertionError("timed out after %.0f s waiting for %s" % (timeout_wall_s, what))


def remove_stale(path):
    if os.path.exists(path):
        os.remove(path)


def wait_for_result(path, timeout_wall_s):
    """The result record at `path` once the navigation has written it."""
    deadline = time.monotonic() + timeout_wall_s
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if os.path.exists(path):
            with open(path) as handle:
                return json.load(handle)
        time.sleep(0.1)
    raise AssertionError("no result file %s after %.0f s" % (path, timeout_wall_s))


def touchdowns(result_path):
    """The touchdown events of the run's event log: (cell, code) pairs."""
    events_path = result_path.replace(".result.json", ".events.jsonl")
    with open(events_path) as handle:
        events = [json.loads(line) for line in handle if line.strip()]
    return [(tuple(e["cell"]), e["code"]) for e in events if e["event"] == "touchdown"]
