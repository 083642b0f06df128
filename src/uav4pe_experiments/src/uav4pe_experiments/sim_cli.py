"""uav4pe-sim: run one headless mission (planner + navigation + emulated UAV) and write its log and result.

    uav4pe-sim [--conf conf7.1] [--map map-16A] [--seed 0] [--out sim_runs] [--max-run-time S]
               [--navigation navigation|navigation_as_run|FILE.yaml] [--decision-period 10] [--vision]
               [--log-tree DEPTH] [--plot]

Writes ``<out>/<conf>_<map>_seed<seed>.events.jsonl`` (one JSON event per line) and ``...result.json`` (the schema
in uav4pe_navigation.metrics) and prints a short summary; ``--plot`` also draws the run
(``uav4pe_experiments.runplot``) to ``...plot.png`` beside them. Bad input: one line on stderr, exit status 2, no
files. A mission that did not complete (the UAV never flew, or the safety monitor counted unsafe events): exit
status 3, with the reason on stderr (the files are written).
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys
from typing import List, Optional

from uav4pe_environments.maps import MapError
from uav4pe_environments.output_paths import OutputPathError, check_output_folder
from uav4pe_navigation.config import ConfigError as NavigationConfigError

from uav4pe_experiments.arguments import OneLineErrorParser, non_negative_int, positive_seconds
from uav4pe_experiments.simulator import SimulationError, run_mission


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineErrorParser(prog="uav4pe-sim", description=__doc__.split("\n\n")[0])
    parser.add_argument("--conf", default="conf7.1", help="mission configuration name or YAML file (conf7.1)")
    parser.add_argument("--map", default="map-16A", help="map name or .map file (map-16A)")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="random seed (0)")
    parser.add_argument("--out", default="sim_runs", help="output folder (sim_runs)")
    parser.add_argument("--max-run-time", type=positive_seconds, default=None,
                        help="run length in simulated seconds (default: the configuration's)")
    parser.add_argument("--navigation", default="navigation",
                        help="navigation settings preset or YAML file (navigation; navigation_as_run = 2022)")
    parser.add_argument("--decision-period", type=positive_seconds, default=10.0,
                        help="simulated seconds between planner decisions (10)")
    parser.add_argument("--vision", action="store_true",
                        help="run the emulated camera and the vision detector in the loop; the camera finds the target")
    parser.add_argument("--log-tree", type=non_negative_int, default=None, metavar="DEPTH",
                        help="write each decision's POMCP search tree to the event log, DEPTH action levels deep "
                             "(default: the configuration's solver.tree_log_depth, 0 = none)")
    parser.add_argument("--plot", action="store_true",
                        help="draw the run (map, path, belief, actions, battery, explored %%) to <run>.plot.png")
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        check_output_folder(args.out)
        conf = args.conf
        if args.log_tree is not None:
            from uav4pe_mission_planner.config import load_config
            conf = load_config(args.conf).with_tree_log(args.log_tree)
        result = run_mission(conf=conf, map_name=args.map, seed=args.seed, out_dir=args.out,
                             max_run_time_s=args.max_run_time, navigation=args.navigation,
                             decision_period_s=args.decision_period, vision=args.vision)
    except (SimulationError, MapError, NavigationConfigError, OutputPathError, ValueError) as err:
        print("uav4pe-sim: error: %s" % err, file=sys.stderr)
        return 2
    except OSError as err:
        print("uav4pe-sim: error: %s: %s" % (err.filename or args.out, err.strerror or err), file=sys.stderr)
        return 2
    print(result.summary())
    out = pathlib.Path(args.out)
    result_path = out / result.eventLog.replace(".events.jsonl", ".result.json")
    print("wall %.3f s (planner %.3f, navigation %.3f, dynamics %.3f); files: %s and %s"
          % (result.timing["total_s"], result.timing["planner_s"], result.timing["navigation_s"],
             result.timing["dynamics_s"], out / result.eventLog, result_path))
    if "vision_s" in result.timing:
        print("of which vision in the loop (camera + detector): %.3f s" % result.timing["vision_s"])
    if args.plot:
        from uav4pe_experiments import runplot
        try:
            grid_map = args.map if (args.map.endswith(".map") or os.sep in args.map) else None
            print("plot: %s" % runplot.plot_run(result_path, grid_map=grid_map))
        except runplot.RunPlotError as err:
            print("uav4pe-sim: error: %s" % err, file=sys.stderr)
            return 2
    if result.problems:  # never flew, planner lost, unsafe events: not a completed mission
        print("uav4pe-sim: mission NOT completed: %s" % "; ".join(result.problems), file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
