"""Replay a recorded mission (``record:=true``) into rviz: ``./uav4pe replay BAG``.

    uav4pe-replay BAG [--rate 1] [--screenshot OUT.png]

The bag holds the mission's topics (map, mission state, planner actions, tf, ...), not the rviz view, which
recording would slow down; the replay draws the view again. It

1. reads the map from the bag's first ``/uav4pe_navigation/map`` message and writes the rviz view fitted to it
   (``uav4pe_environments.rviz_view``);
2. uses the ROS master of ROS_MASTER_URI when one answers there, else starts its own on a free port (and stops it
   at the end), and sets ``/use_sim_time``;
3. starts rviz on that view (``--screenshot``: a headless rviz under Xvfb that takes one picture once the bag has
   played, as ``uav4pe_environments.rviz_screenshot``);
4. republishes the view from the replayed topics as the navigation node draws it (``ros_conversions``): the
   markers of the live map, the UAV at its ``map -> base_link`` transform, the status with the current action and
   the belief's most likely state, and the flown path;
5. plays the bag with ``rosbag play --clock`` at ``--rate``.

After the bag has played rviz stays open until it is closed (Ctrl-C ends everything). Exit status 0, or 2 with
one line naming the bag and what is wrong with it.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import socket
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client
from typing import Dict, Optional, Sequence

import numpy as np

from uav4pe_environments.maps import GridMap
from uav4pe_environments.processes import stop_group

MAP_TOPIC = "/uav4pe_navigation/map"
STATE_TOPIC = "/uav4pe_navigation/state"
ACTION_TOPIC = "/uav4pe_mission_planner/command"
MASTER_WAIT_S = 20.0


class ReplayError(RuntimeError):
    """A bag or environment that cannot be replayed (the message says which and why)."""


def grid_of(map_msg) -> GridMap:
    """The GridMap of a uav4pe_msgs/Map message."""
    cells = np.array(map_msg.cells, dtype=np.int8).reshape(int(map_msg.height), int(map_msg.width))
    return GridMap(name=map_msg.name, cells=cells, cell_size_m=float(map_msg.cell_size_m),
                   start_cell=(int(map_msg.start_row), int(map_msg.start_col)), source="bag")


def read_first_map(bag_path: pathlib.Path):
    """(first Map message, topics with their counts) of the bag; ReplayError if it cannot be read or has no map."""
    import rosbag
    try:
        with rosbag.Bag(str(bag_path)) as bag:
            topics = {name: info.message_count for name, info in bag.get_type_and_topic_info().topics.items()}
            for _topic, message, _stamp in bag.read_messages(topics=[MAP_TOPIC]):
                return message, topics
    except (OSError, rosbag.ROSBagException) as err:
        raise ReplayError("%s: cannot read the bag: %s" % (bag_path, err)) from None
    raise ReplayError("%s: no %s message in the bag (not a mission recording? record:=true writes one)"
                      % (bag_path, MAP_TOPIC))


# ------------------------------------------------------------------------------------------------ master

def _master_answers(uri: str) -> bool:
    try:
        xmlrpc.client.ServerProxy(uri).getPid("/uav4pe_replay_probe")
        return True
    except (OSError, xmlrpc.client.Error):
        return False


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def ensure_master(env: Dict[str, str]):
    """(roscore process or None, environment pointing at a master that answers)."""
    uri = env.get("ROS_MASTER_URI", "")
    if uri and _master_answers(uri):
        return None, env
    port = _free_port()
    uri = "http://127.0.0.1:%d" % port
    env = dict(env, ROS_MASTER_URI=uri)
    proc = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + MASTER_WAIT_S
    while time.monotonic() < deadline:
        if _master_answers(uri):
            return proc, env
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    stop(proc)
    raise ReplayError("could not start a ROS master on port %d" % port)


def stop(proc: Optional[subprocess.Popen]) -> None:
    if proc is not None:
        stop_group(proc)


# ------------------------------------------------------------------------------------------------ view

class ViewRepublisher:
    """Draws the navigation's rviz view from the replayed map, state, actions and tf (callbacks only store)."""

    def __init__(self, grid: GridMap):
        import rospy
        from nav_msgs.msg import Path
        from tf2_msgs.msg import TFMessage
        from uav4pe_msgs.msg import Action, MissionState
        from uav4pe_msgs.msg import Map as MapMsg
        from visualization_msgs.msg import MarkerArray
        self.grid = grid
        self.targets = grid.target_cells()   # from the first map: the live map marks the target cell explored
        self.lock = threading.Lock()
        self.state = self.action = None
        self.position = (0.0, 0.0, 0.0)
        self.path = Path()
        self.pub_markers = rospy.Publisher("/uav4pe_navigation/markers", MarkerArray, queue_size=1, latch=True)
        self.pub_path = rospy.Publisher("/uav4pe_navigation/path", Path, queue_size=1, latch=True)
        rospy.Subscriber(MAP_TOPIC, MapMsg, self.on_map, queue_size=5)
        rospy.Subscriber(STATE_TOPIC, MissionState, self.on_state, queue_size=5)
        rospy.Subscriber(ACTION_TOPIC, Action, self.on_action, queue_size=5)
        rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=20)
        self.timer = rospy.Timer(rospy.Duration(0.5), self.draw)

    def on_map(self, msg):
        with self.lock:
            self.grid = grid_of(msg)

    def on_state(self, msg):
        with self.lock:
            self.state = msg

    def on_action(self, msg):
        with self.lock:
            self.action = msg

    def on_tf(self, msg):
        for transform in msg.transforms:
            if transform.child_frame_id.lstrip("/") == "base_link":
                t = transform.transform.translation
                with self.lock:
                    self.position = (t.x, t.y, t.z)

    def draw(self, _event=None):
        import rospy

        from uav4pe_navigation import ros_conversions as conv
        with self.lock:
            grid, state, action, position = self.grid, self.state, self.action, self.position
        if state is None:
            return
        stamp = state.header.stamp
        text = conv.status_text(state.flight_state, state.explored_fraction, state.battery_fraction,
                                state.target_found, None if action is None else action.action,
                                None if action is None else list(action.belief))
        targets = self.targets
        self.pub_markers.publish(conv.mission_markers(grid, targets[0] if targets else None, state.target_found,
                                                      position, text, stamp))
        self.path.header.frame_id, self.path.header.stamp = conv.MAP_FRAME, stamp
        if not self.path.poses or self.path.poses[-1].header.stamp < stamp - rospy.Duration(1.0):
            self.path.poses.append(conv.pose_stamped(position, 0.0, stamp))
        self.pub_path.publish(self.path)


# ------------------------------------------------------------------------------------------------ main

def replay(bag_path: pathlib.Path, rate: float = 1.0, screenshot: Optional[pathlib.Path] = None,
           play_timeout_s: float = 3600.0) -> int:
    from uav4pe_environments.rviz_view import write_view
    bag_path = pathlib.Path(bag_path)
    if not bag_path.is_file():
        raise ReplayError("%s: no such bag" % bag_path)
    if not rate > 0:
        raise ReplayError("--rate must be positive, got %r" % rate)
    first_map, topics = read_first_map(bag_path)
    grid = grid_of(first_map)
    view = write_view(grid, pathlib.Path(tempfile.mkdtemp(prefix="uav4pe-replay-")) / ("%s.rviz" % grid.name))
    master, env = ensure_master(dict(os.environ))
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    rviz = player = None
    try:
        import rospy
        rospy.set_param("/use_sim_time", True)
        rospy.init_node("uav4pe_replay", anonymous=True, disable_signals=True)
        ViewRepublisher(grid)
        print("replay: %s (%s, %d messages), rviz view %s" % (bag_path, grid.name, sum(topics.values()), view),
              flush=True)
        if screenshot is None:
            rviz = subprocess.Popen(["rviz", "-d", str(view)], env=env, start_new_session=True)
        player = subprocess.Popen(["rosbag", "play", "--clock", "-q", "-r", "%g" % rate, str(bag_path)], env=env,
                                  stdin=subprocess.DEVNULL, start_new_session=True)
        player.wait(timeout=play_timeout_s)
        if player.returncode != 0:
            raise ReplayError("%s: rosbag play ended with exit status %d" % (bag_path, player.returncode))
        if screenshot is not None:
            from uav4pe_environments.rviz_screenshot import take_screenshot
            take_screenshot(screenshot, config=view, timeout_s=90.0)
            print("replay: screenshot %s" % screenshot, flush=True)
        else:
            print("replay: the bag has played; close rviz (or Ctrl-C) to end", flush=True)
            rviz.wait()
        return 0
    finally:
        for proc in (player, rviz):
            stop(proc)
        try:
            import rospy
            rospy.signal_shutdown("replay over")
        except ImportError:
            pass
        stop(master)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="uav4pe-replay", description=__doc__.split("\n\n")[0])
    parser.add_argument("bag", help="a bag recorded with record:=true (in $ROS_HOME/runs by default)")
    parser.add_argument("--rate", type=float, default=1.0, help="playback speed factor (1 = as recorded)")
    parser.add_argument("--screenshot", metavar="OUT.png", help="no window: play the bag, then take one picture of "
                        "the view headless (Xvfb) and end")
    args = parser.parse_args(argv)
    try:
        return replay(pathlib.Path(args.bag), args.rate, pathlib.Path(args.screenshot) if args.screenshot else None)
    except ReplayError as err:
        print("uav4pe-replay: error: %s" % err, file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except (RuntimeError, subprocess.TimeoutExpired) as err:   # rviz or Xvfb could not run
        print("uav4pe-replay: error: %s" % err, file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
