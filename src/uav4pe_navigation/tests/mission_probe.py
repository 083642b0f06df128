"""A probe of a running mission on the master of ROS_MASTER_URI (the tests run it against a launch's private
master): its tf tree, as tf2 and `rosrun tf2_tools view_frames.py` see it, and its standard messages.

    python mission_probe.py --ns /uav3/ --vehicle mavlink --view-frames DIR [--timeout-s 120]

Prints one JSON object: "tf" (child -> parent of every frame), "view_frames" (the edges of the frames.gv that
view_frames.py wrote in DIR), "occupancy" (size, origin and the count of each value of the first
nav_msgs/OccupancyGrid), "battery" (the first sensor_msgs/BatteryState of the vehicle's owner), "diagnostics" (the
best level seen of every status name on /diagnostics). Waits, up to the timeout of wall time, until each has come.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import threading
import time

import rospy
import tf2_ros
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import BatteryState

EDGE = re.compile(r'^"([^"]+)" -> "([^"]+)"\[label=', re.M)


def view_frames_edges(directory, env=None, timeout_s=60.0):
    """Run `rosrun tf2_tools view_frames.py` in `directory`; the (parent, child) edges of its frames.gv."""
    subprocess.run(["rosrun", "tf2_tools", "view_frames.py"], cwd=directory, env=env, timeout=timeout_s,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL, check=True)
    return sorted(EDGE.findall(open(os.path.join(directory, "frames.gv")).read()))


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--ns", default="/", help="the mission's namespace, e.g. /uav3/")
    parser.add_argument("--vehicle", required=True, help="node name of the vehicle's owner: uavasr or mavlink")
    parser.add_argument("--view-frames", required=True, metavar="DIR")
    parser.add_argument("--timeout-s", type=float, default=120.0)
    args = parser.parse_args(argv)
    ns = args.ns if args.ns.endswith("/") else args.ns + "/"
    prefix = ns.strip("/") + "/" if ns.strip("/") else ""
    rospy.init_node("mission_probe", anonymous=True, disable_signals=True)
    found, lock = {"diagnostics": {}}, threading.Lock()

    def first(key, convert):
        def callback(msg):
            with lock:
                found.setdefault(key, convert(msg))
        return callback

    def occupancy(msg):
        values = {}
        for v in msg.data:
            values[str(v)] = values.get(str(v), 0) + 1
        o = msg.info.origin
        return {"width": msg.info.width, "height": msg.info.height, "resolution": msg.info.resolution,
                "frame_id": msg.header.frame_id, "origin": [o.position.x, o.position.y, o.orientation.z, o.orientation.w],
                "values": values}

    def battery(msg):
        return {"percentage": msg.percentage, "voltage": msg.voltage, "technology": msg.power_supply_technology,
                "frame_id": msg.header.frame_id, "present": msg.present}

    def diagnostics(msg):
        with lock:
            for status in msg.status:
                seen = found["diagnostics"].get(status.name)
                found["diagnostics"][status.name] = status.level if seen is None else min(seen, status.level)

    rospy.Subscriber(ns + "uav4pe_navigation/occupancy", OccupancyGrid, first("occupancy", occupancy))
    rospy.Subscriber(ns + args.vehicle + "/battery", BatteryState, first("battery", battery))
    rospy.Subscriber("/diagnostics", DiagnosticArray, diagnostics, queue_size=50)
    buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(buffer)
    wanted_diagnostics = {prefix + "uav4pe_navigation: mission", prefix + "uav4pe_mission_planner: planner"}
    if args.vehicle == "mavlink":
        wanted_diagnostics.add(prefix + "mavlink: MAVLink link")
    deadline = time.monotonic() + args.timeout_s
    while time.monotonic() < deadline:
        with lock:
            complete = "occupancy" in found and "battery" in found and \
                wanted_diagnostics <= set(found["diagnostics"])
        if complete and buffer.can_transform("map", prefix + "camera_optical", rospy.Time(0)):
            break
        time.sleep(0.1)
    frames = yaml.safe_load(buffer.all_frames_as_yaml()) or {}
    found["tf"] = {child: info["parent"] for child, info in frames.items()}
    found["view_frames"] = view_frames_edges(args.view_frames)
    print(json.dumps(found, sort_keys=True))
    sys.stdout.flush()
    rospy.signal_shutdown("probe done")
    return 0


if __name__ == "__main__":
    sys.exit(main())
