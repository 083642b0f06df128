"""Benchmark of the headless simulator: wall time of one 720 s conf7.1 mission and where it goes.

    python -m uav4pe_experiments.bench_sim [--conf conf7.1] [--map map-16A] [--seed 0] [--repeat 3]
                                           [--conf0-comparison] [--csv-2022 FILE]

Prints, for the median of ``--repeat`` runs (and for the first, cold one): total wall time, planner / navigation / dynamics shares, and the
speed-up over real time; then the navigation + dynamics time alone (the same action sequence replayed without
planning). ``--conf0-comparison`` also runs the always-Explore baseline with the 2022 settings
(``navigation_as_run``) on the four maps and prints the commands needed to explore each map fully, next to the
2022 simulation runs of conf0 when ``--csv-2022`` names the original results CSV.
"""
from __future__ import annotations

import argparse
import csv
import statistics
import sys
from typing import Dict, List, Optional

from uav4pe_environments.maps import PUBLISHED_MAPS

from uav4pe_experiments.simulator import run_mission


class ReplayPolicy:
    """Sends a recorded action sequence (no planning), to time navigation and dynamics alone."""

    def __init__(self, sequence: List[int]):
        self.sequence = list(sequence)
        self.index = 0

    def reset(self):
        self.index = 0

    def act(self):
        action = self.sequence[min(self.index, len(self.sequence) - 1)]
        self.index += 1
        return action, {"tree_queries": 0}

    def observe(self, action, observation):
        pass


def _median_timing(runs) -> Dict[str, float]:
    return {key: statistics.median(r.timing[key] for r in runs) for key in runs[0].timing}


def conf0_2022(csv_path: str) -> Dict[str, List[int]]:
    counts: Dict[str, List[int]] = {}
    with open(csv_path, newline="", encoding="utf-8") as handle:
        for row in csv.DictReader(handle, delimiter="\t"):
            if row["conf"] == "conf0" and float(row["exploredArea"]) == 100.0:
                counts.setdefault(row["map"], []).append(int(row["actionsTotal"]))
    return counts


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="bench_sim", description=__doc__.split("\n\n")[0])
    parser.add_argument("--conf", default="conf7.1")
    parser.add_argument("--map", default="map-16A")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--max-run-time", type=float, default=720.0)
    parser.add_argument("--conf0-comparison", action="store_true")
    parser.add_argument("--csv-2022", default=None, help="the original simulation results CSV (TAB-separated)")
    args = parser.parse_args(argv)

    runs = [run_mission(args.conf, args.map, args.seed, max_run_time_s=args.max_run_time)
            for _ in range(max(1, args.repeat))]
    t = _median_timing(runs)
    r = runs[0]
    print("%s on %s, seed %d, %.0f s simulated (%s), %d decisions, %d tree queries in total"
          % (args.conf, args.map, args.seed, r.missionTime_s, r.endReason, r.actionsTotal, r.treeQueriesTotal))
    other = t["total_s"] - t["planner_s"] - t["navigation_s"] - t["dynamics_s"]
    print("  wall %.3f s (median of %d): planner %.3f s, navigation %.3f s, dynamics %.3f s, other %.3f s"
          % (t["total_s"], len(runs), t["planner_s"], t["navigation_s"], t["dynamics_s"], other))
    print("  %.0fx faster than real time; the first run of the process (cold caches, planner warm-up) took %.3f s "
          "(planner %.3f s)" % (r.missionTime_s / t["total_s"], r.timing["total_s"], r.timing["planner_s"]))
    replays = [run_mission(args.conf, args.map, args.seed, max_run_time_s=args.max_run_time,
                           policy=ReplayPolicy(r.actionSequence)) for _ in range(max(1, args.repeat))]
    tr = _median_timing(replays)
    assert replays[0].actionSequence == r.actionSequence
    print("  navigation + dynamics alone (same actions replayed): %.3f s (navigation %.3f s, dynamics %.3f s, "
          "%d dynamics ticks)" % (tr["navigation_s"] + tr["dynamics_s"], tr["navigation_s"], tr["dynamics_s"],
                                  int(round(r.missionTime_s * 50))))

    if args.conf0_comparison:
        reference = conf0_2022(args.csv_2022) if args.csv_2022 else {}
        print("conf0 (always Explore), navigation_as_run: commands to full exploration")
        print("  %-9s %6s %6s %6s   %s" % ("map", "total", "to100", "time_s", "2022 simulation conf0"))
        for name in PUBLISHED_MAPS:
            b = run_mission("conf0", name, 0, navigation="navigation_as_run")
            ref = reference.get(name)
            ref_text = ("mean %.2f (min %d, max %d, n %d)" % (statistics.mean(ref), min(ref), max(ref), len(ref))
                        if ref else "-")
            print("  %-9s %6d %6s %6.1f   %s" % (name, b.actionsTotal, b.actionsToFullExploration,
                                                 b.missionTime_s, ref_text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
