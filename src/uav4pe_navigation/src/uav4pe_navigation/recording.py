"""A mission's rosbag: ``rosbag record`` of the mission topics into the run folder, the folder made first.

    rosrun uav4pe_navigation record_mission [--out DIR] -e REGEX      (record:=true in the mode launch files)

``--out`` empty (the launch files' default) is ``$ROS_HOME/runs`` (``~/.ros/runs`` without ROS_HOME), the folder
the navigation writes its run log and result into; the bag is ``<out>/uav4pe_<date>.bag``. Other arguments (the
topic regular expression, roslaunch's ``__name:=``/``__log:=``) go to rosbag as they are.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys
from typing import List, Optional, Sequence

BAG_PREFIX = "uav4pe"
RECORDER_NICENESS = 10


def runs_dir(out: str = "") -> pathlib.Path:
    """The run folder: ``out``, else ``$ROS_HOME/runs`` (ROS's own default ROS_HOME is ``~/.ros``)."""
    if out:
        return pathlib.Path(out)
    return pathlib.Path(os.environ.get("ROS_HOME") or os.path.expanduser("~/.ros")) / "runs"


def record_command(out: str, rest: Sequence[str]) -> List[str]:
    return ["rosbag", "record", "-o", str(runs_dir(out) / BAG_PREFIX)] + list(rest)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="record_mission", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="", help="folder of the bag (default $ROS_HOME/runs)")
    args, rest = parser.parse_known_args(argv)
    folder = runs_dir(args.out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        print("record_mission: cannot make %s: %s" % (folder, err.strerror), file=sys.stderr)
        return 2
    command = record_command(args.out, rest)
    # the recorder only buffers and writes; at a lower priority it never takes the CPU from the lock-step mission
    # (a 720 s conf7.1 mission, vision off, on a two-core machine at load 6 to 8: +23 % wall time before, +19 %)
    os.nice(RECORDER_NICENESS)
    os.execvp(command[0], command)
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main())
