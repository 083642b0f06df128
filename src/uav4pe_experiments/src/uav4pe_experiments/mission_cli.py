"""uav4pe-mission: run one mission of a ROS mode (simulation, emulation or real) and exit with what became of it.

    uav4pe-mission simulation [map:=map-16A] [conf:=conf7.1] [seed:=0] [ARG:=VALUE ...]
    uav4pe-mission emulation  [ARG:=VALUE ...]
    uav4pe-mission real mocap_topic:=/vrpn_client_node/uav/pose [ARG:=VALUE ...]

The arguments are those of the mode's launch file (uav4pe_navigation/launch/<mode>.launch) and go to roslaunch
unchanged. Plain ``roslaunch`` exits 0 whatever happened (a bad map, a node that died, a UAV that never flew);
this command checks the arguments before anything starts and reads the mission's result afterwards:

====  ==================================================================================================
exit  meaning
====  ==================================================================================================
0     the mission ran its course (map explored and landed, or the maximum run time) and flew without problem
2     bad arguments: an unknown one, a map, configuration or navigation settings that do not load, a seed,
      speed or run time out of range, an ``out`` folder that cannot be written (nothing was started)
3     the mission ended with a result, but not as it should have: the UAV never flew (the result's
      notFlownReason: OFFBOARD or arming refused, link lost, ...), the planner was lost (the failsafe landed
      it), or the safety monitor counted unsafe events
1     no result: the launch ended without one (a node failed at start or died, or it was stopped)
130   interrupted (Ctrl-C); the launch is shut down
====  ==================================================================================================

It prints the launch's output as roslaunch does, then one line with the verdict and the result file.
"""
from __future__ import annotations

import math
import os
import pathlib
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ElementTree
from typing import Dict, List, Optional, Sequence, Tuple

from uav4pe_environments.output_paths import OutputPathError, check_output_folder
from uav4pe_navigation.metrics import problems

MODES = ("simulation", "emulation", "real")
EXIT_OK, EXIT_NO_RESULT, EXIT_BAD_ARGUMENTS, EXIT_MISSION_PROBLEM, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
BOOLEAN_ARGS = ("rviz", "record", "vision", "planner", "end_with_mission", "start_emulator", "preflight")
MAX_SEED = 2 ** 31 - 1      # ROS integer parameters are 32-bit
MAX_RUN_TIME_S = 86_400.0


class ArgumentError(ValueError):
    """A launch argument that cannot be used; the message names it."""


def launch_file(mode: str) -> pathlib.Path:
    from uav4pe_environments.resources import find
    return pathlib.Path(find("uav4pe_navigation", "launch/%s.launch" % mode))


def declared_args(path: pathlib.Path) -> Dict[str, Optional[str]]:
    """The top-level <arg> names of a launch file and their defaults (None: required)."""
    root = ElementTree.parse(str(path)).getroot()
    return {arg.get("name"): arg.get("default", arg.get("value")) for arg in root.findall("arg")}


def parse_assignments(items: Sequence[str], known: Dict[str, Optional[str]], mode: str) -> Dict[str, str]:
    values: Dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition(":=")
        if not sep or not name:
            raise ArgumentError("expected NAME:=VALUE, got %r" % item)
        if name not in known:
            raise ArgumentError("unknown argument %r for %s.launch (known: %s)" % (name, mode, ", ".join(sorted(known))))
        if name in values:
            raise ArgumentError("argument %r given twice" % name)
        values[name] = value
    missing = [name for name, default in known.items() if default is None and name not in values]
    if missing:
        raise ArgumentError("%s.launch needs %s" % (mode, ", ".join("%s:=..." % m for m in missing)))
    return values


def _number(values, name, low, high, allow_zero=True) -> Optional[float]:
    if name not in values:
        return None
    text = values[name]
    try:
        number = float(text)
    except ValueError:
        raise ArgumentError("%s:=%s is not a number" % (name, text)) from None
    if not math.isfinite(number) or number < low or number > high or (not allow_zero and number == 0):
        raise ArgumentError("%s:=%s is out of range [%g, %g]%s" % (name, text, low, high,
                                                                   "" if allow_zero else " (and not 0)"))
    return number


def check_arguments(mode: str, values: Dict[str, str], defaults: Dict[str, Optional[str]]):
    """Everything the mission will use, loaded and checked now; returns (mission setup, out folder)."""
    from uav4pe_navigation.mission_setup import load_mission_setup

    merged = {name: value for name, value in defaults.items() if value is not None}
    merged.update(values)
    for name in BOOLEAN_ARGS:
        if name in values and values[name].lower() not in ("true", "false", "1", "0"):
            raise ArgumentError("%s:=%s must be true or false" % (name, values[name]))
    seed_text = merged.get("seed", "0")
    try:
        seed = int(seed_text)
    except ValueError:
        raise ArgumentError("seed:=%s is not an integer" % seed_text) from None
    if not 0 <= seed <= MAX_SEED:
        raise ArgumentError("seed:=%s is out of range [0, %d]" % (seed_text, MAX_SEED))
    _number(values, "speed", 0.0, 1000.0, allow_zero=(mode == "simulation"))
    max_run_time = _number(values, "max_run_time", 0.0, MAX_RUN_TIME_S)
    _number(values, "planning_period", 0.0, 3600.0, allow_zero=False)
    _number(values, "camera_rate", 0.0, 100.0)
    if "/" in merged.get("run_name", ""):
        raise ArgumentError("run_name:=%s must be a file name, not a path" % merged["run_name"])
    vision = merged.get("vision", "true").lower() in ("true", "1")
    try:
        setup = load_mission_setup(merged.get("conf", "conf7.1"), merged.get("map", "map-16A"), seed,
                                   max_run_time or None, merged.get("navigation", "navigation"),
                                   target_detection="vision" if vision else "position")
    except Exception as err:  # the loaders' errors name the file and key
        raise ArgumentError(str(err)) from None
    out = merged.get("out", "") or os.path.join(os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")), "runs")
    try:
        check_output_folder(out, "out:=")
    except OutputPathError as err:
        raise ArgumentError(str(err).replace("out:= ", "out:=", 1)) from None
    return setup, pathlib.Path(out)


def result_path(setup, out: pathlib.Path, values: Dict[str, str], defaults: Dict[str, Optional[str]]) -> pathlib.Path:
    """Where the navigation writes the result: ``run_name``, else the name the navigation node gives the run
    (``MissionSetup.run_name``, from the same setup and planning period)."""
    period = float(values.get("planning_period", defaults.get("planning_period") or 10.0))
    name = values.get("run_name", "") or setup.run_name(period)
    return out / (name + ".result.json")


def verdict(path: pathlib.Path, started_wall_s: float) -> Tuple[int, str]:
    """(exit status, one line) from the result file the mission wrote, if it wrote one after `started_wall_s`."""
    import json
    try:
        fresh = path.stat().st_mtime >= started_wall_s - 1.0
    except FileNotFoundError:
        fresh = False
    if not fresh:
        return EXIT_NO_RESULT, "no mission result (%s was not written): see the launch output above" % path
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        return EXIT_NO_RESULT, "%s: unreadable mission result: %s" % (path, err)
    found = problems(record)
    summary = "%s after %.1f s, explored %.2f %%, %d take-offs" % (record.get("endReason"), record.get(
        "missionTime_s", 0.0), record.get("exploredArea", 0.0), record.get("takeoffsCount", 0))
    if found:
        return EXIT_MISSION_PROBLEM, "mission NOT completed (%s): %s; result %s" % (summary, "; ".join(found), path)
    return EXIT_OK, "mission completed (%s); result %s" % (summary, path)


def main(argv: Optional[List[str]] = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    prog = "uav4pe-mission"
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return EXIT_OK if argv else EXIT_BAD_ARGUMENTS
    mode, items = argv[0], argv[1:]
    try:
        if mode not in MODES:
            raise ArgumentError("unknown mode %r (expected one of %s)" % (mode, ", ".join(MODES)))
        path = launch_file(mode)
        defaults = declared_args(path)
        values = parse_assignments(items, defaults, mode)
        setup, out = check_arguments(mode, values, defaults)
    except (ArgumentError, OSError) as err:
        print("%s: error: %s" % (prog, err), file=sys.stderr)
        return EXIT_BAD_ARGUMENTS
    expected = result_path(setup, out, values, defaults)
    started = time.time()
    launch = subprocess.Popen(["roslaunch", "uav4pe_navigation", "%s.launch" % mode] + items, start_new_session=True)
    try:
        launch.wait()
    except KeyboardInterrupt:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
            launch.wait()
        print("%s: interrupted; the launch was shut down" % prog, file=sys.stderr)
        return EXIT_INTERRUPTED
    status, line = verdict(expected, started)
    print("%s: %s" % (prog, line), file=sys.stderr if status else sys.stdout, flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
