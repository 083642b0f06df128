"""Benchmark of the ROS simulation mode: wall time of a whole conf7.1 mission (720 s of sim time) by roslaunch.

    python -m uav4pe_experiments.bench_ros [--conf conf7.1] [--map map-16A] [--repeats 1] [--vision both|on|off]
                                           [--record off|on|both]

Prints, per run, the wall time of the whole launch (master, nodes, mission, shutdown) and of the mission itself
(the navigation's first tick to its result), and the real-time factor of each. ``--record both`` runs each case
without and with ``record:=true`` (a rosbag of the mission topics) and prints how much the recording slows the
lock-step mission (mean mission wall time with / without, minus 1).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from uav4pe_experiments.launch_runner import free_port


def run_once(conf, map_name, vision, out_dir, record=False):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port)
    cmd = ["roslaunch", "-p", str(port), "uav4pe_navigation", "simulation.launch", "conf:=%s" % conf,
           "map:=%s" % map_name, "vision:=%s" % ("true" if vision else "false"), "out:=%s" % out_dir,
           "run_name:=bench", "record:=%s" % ("true" if record else "false")]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=1800)
    wall = time.perf_counter() - t0
    path = os.path.join(out_dir, "bench.result.json")
    if not os.path.exists(path):
        raise RuntimeError("the launch wrote no result (exit %d):\n%s" % (proc.returncode, proc.stdout[-2000:]))
    with open(path) as handle:
        result = json.load(handle)
    return wall, result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--conf", default="conf7.1")
    parser.add_argument("--map", default="map-16A")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--vision", choices=("both", "on", "off"), default="both")
    parser.add_argument("--record", choices=("both", "on", "off"), default="off")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    choices = {"both": (False, True), "on": (True,), "off": (False,)}
    print("ROS simulation mode, %s on %s, %d CPU(s)" % (args.conf, args.map, os.cpu_count()))
    for vision in choices[args.vision]:
        mission_walls = {}
        for i in range(args.repeats):
            for record in choices[args.record]:   # interleaved, so a change in machine load hits both alike
                with tempfile.TemporaryDirectory() as out:
                    wall, result = run_once(args.conf, args.map, vision, out, record)
                sim_s = result["missionTime_s"]
                mission_s = result["timing"].get("total_s", float("nan"))
                mission_walls.setdefault(record, []).append(mission_s)
                print("vision %-3s record %-3s run %d: %.0f s simulated; mission %.2f s wall (%.0fx real time), "
                      "whole launch %.2f s (%.0fx); %s, explored %.2f %%, %d actions"
                      % ("on" if vision else "off", "on" if record else "off", i + 1, sim_s, mission_s,
                         sim_s / mission_s, wall, sim_s / wall, result["endReason"], result["exploredArea"],
                         result["actionsTotal"]), flush=True)
        if len(mission_walls) == 2:
            without, with_bag = (sum(mission_walls[k]) / len(mission_walls[k]) for k in (False, True))
            print("vision %s: recording slows the mission by %+.1f %% (mean %.2f s with, %.2f s without)"
                  % ("on" if vision else "off", 100.0 * (with_bag / without - 1.0), with_bag, without), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
