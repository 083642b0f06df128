"""Smoke tests of the uav4pe_msgs messages: a separate rospy node publishes each message through a real (private)
ROS master and this process receives it intact."""
import math
import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from msg_publisher import TOPICS, samples  # noqa: E402


def _fields(msg):
    """The message's fields as plain Python values, NaN replaced by a marker so it compares equal."""
    out = {}
    for name in msg.__slots__:
        value = getattr(msg, name)
        if hasattr(value, "__slots__"):
            value = _fields(value)
        elif isinstance(value, (list, tuple)):
            value = ["nan" if isinstance(v, float) and math.isnan(v) else v for v in value]
        elif isinstance(value, bytes):
            value = list(value)
        out[name] = value
    return out


def test_constants_match_the_documented_codes():
    from uav4pe_msgs.msg import Action, Map, MissionState
    assert [MissionState.LANDED, MissionState.HOVERING, MissionState.EXPLORING, MissionState.INSPECTING,
            MissionState.LANDING] == [0, 1, 2, 3, 4]
    assert [Action.STAY_ON_GROUND, Action.HOVER, Action.EXPLORE, Action.INSPECT, Action.LAND] == [0, 1, 2, 3, 4]
    assert [Map.TARGET, Map.UNEXPLORED, Map.SAFE, Map.EXPLORED, Map.BOUNDARY, Map.DANGEROUS] == [2, 1, 0, -1, -2, -3]


@pytest.mark.parametrize("topic", sorted(TOPICS))
def test_message_arrives_intact(rospy_node, spawn, topic):
    spawn(sys.executable, os.path.join(HERE, "msg_publisher.py"))
    received = rospy_node.wait_for_message(topic, TOPICS[topic], timeout=20)
    expected = samples()[topic]
    assert received.header.stamp.secs == 1234 and received.header.stamp.nsecs == 5678
    got, want = _fields(received), _fields(expected)
    got.pop("header"), want.pop("header")
    for key in want:
        assert _same(got[key], want[key]), "field %s of %s: got %r, want %r" % (key, topic, got[key], want[key])


def _same(a, b):
    if isinstance(b, float):
        return isinstance(a, float) and math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12)
    if isinstance(b, list):
        return isinstance(a, list) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(b, dict):
        return isinstance(a, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in b)
    return a == b
