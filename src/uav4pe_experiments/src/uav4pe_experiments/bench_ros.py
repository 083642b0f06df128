"""Benchmark of the ROS simulation mode: wall time of a whole conf7.1 mission (720 s of sim time) by roslaunch.

    python -m uav4pe_experiments.bench_ros [--conf conf7.1] [--map map-16A] [--repeats 1] [--vision both|on|off]

Prints, per run, the wall time of the whole launch (master, nodes, mission, shutdown) and of the mission itself
(the navigation's first tick to its result), and the real-time factor of each.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from uav4pe_experiments.launch_runner import free_port


def run_once(conf, map_name, vision, out_dir):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port)
    cmd = ["roslaunch", "-p", str(port), "uav4pe_navigation", "simulation.launch", "conf:=%s" % conf,
           "map:=%s" % map_name, "vision:=%s" % ("true" if vision else "false"), "out:=%s" % out_dir,
           "run_name:=bench"]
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
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    modes = {"both": (False, True), "on": (True,), "off": (False,)}[args.vision]
    print("ROS simulation mode, %s on %s, %d CPU(s)" % (args.conf, args.map, os.cpu_count()))
    for vision in modes:
        for i in range(args.repeats):
            with tempfile.TemporaryDirectory() as out:
                wall, result = run_once(args.conf, args.map, vision, out)
            sim_s = result["missionTime_s"]
            mission_s = result["timing"].get("total_s", float("nan"))
            print("vision %-3s run %d: %.0f s simulated; mission %.2f s wall (%.0fx real time), whole launch %.2f s "
                  "(%.0fx); %s, explored %.2f %%, %d actions"
                  % ("on" if vision else "off", i + 1, sim_s, mission_s, sim_s / mission_s, wall, sim_s / wall,
                     result["endReason"], result["exploredArea"], result["actionsTotal"]), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
