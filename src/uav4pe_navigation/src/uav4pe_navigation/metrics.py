"""Mission metrics: the result record of one run (the paper's Table 3 columns plus extra metrics).

Result file schema (``<run>.result.json``, one JSON object; ``schema_version`` 1; keys are stable, new keys may
be added but none renamed or removed; times in seconds of simulated time, null where a thing never happened):

==========================  ======================================================================================
key                         meaning
==========================  ======================================================================================
schema_version              1
type                        experiment kind: "simulation" for the headless simulator
conf                        configuration name (e.g. "conf7.1")
map                         map name (e.g. "map-16A")
seed                        the run's seed (int)
targetFound                 1 if the target cell was reached during Explore, else 0            (Table 3)
exploredArea                explored percentage of the explorable (U + T) cells, 2 decimals      (Table 3)
takeoffsCount               completed take-offs                                                  (Table 3)
actionsTotal                commands received during the run                                     (Table 3)
actionsCount                counts of [Stay, Hover, Explore, Inspect, Land] in actionSequence    (Table 3)
actionSequence              the commands (ints 0..4) in arrival order                            (Table 3)
actionsToFullExploration    commands up to and including the one during which the last cell was explored, or null
fullyExplored               true if every explorable cell was explored
flightTime_s                time spent armed
pathLength_m                3-D distance flown (sampled at the navigation rate)
lowestBattery               lowest battery fraction seen (0..1)
emergencyLandings           battery emergency landings started
timeToTarget_s              time when the target was found, or null
timeToFullExploration_s     time when the last cell was explored, or null
unsafeEvents                safety-monitor violations (over a boundary cell, touchdown off a safe cell): always 0
missionTime_s               simulated time when the run ended
maxRunTime_s                the run-time limit
endReason                   "explored_and_landed", "max_run_time", or "planner_lost" (no planner action for
                            planner_timeout_periods periods: the failsafe landed the UAV on a safe cell and the
                            mission ended; ROS modes)
plannerLostAt_s             with "planner_lost": when the navigation found the planner silent, else null
notFlownReason              null once a take-off completed; else why the UAV never flew ("offboard refused (mode
                            stayed AUTO.LOITER) (12 failed take-off attempts)", "arming refused", "link lost",
                            "the planner never commanded a flight ...", "battery too low to take off", ...)
strategy                    exploration strategy variant ("paper" or "as_run")
batteryModel                "draining" or "constant"
navigationSettings          the navigation settings preset name or file
decisionPeriod_s            seconds of simulated time between planner decisions
treeQueriesTotal            planner tree queries summed over all decisions (0 for non-searching policies)
eventLog                    file name of the run's event log (JSON Lines) in the same folder
timing                      wall-clock seconds: total, planner, navigation, dynamics (the only non-deterministic key)
==========================  ======================================================================================

Counting follows the original post-processing (original-framework.md 6.5): the original stopped counting at the
"Exploration Completed." line that followed the 100 % line, which its navigation wrote once it had landed after
exploring the last cell; the simulator ends the run at that same point (map fully explored and the UAV landed),
so ``actionsTotal`` counts every command of the run, and ``actionsToFullExploration`` gives the count up to the
command during which exploration completed. ``exploredArea`` is the exact explored share at the end (the original
took the value logged before the last move, at most one cell lower in runs that did not finish).
"""
from __future__ import annotations

import dataclasses
from typing import Any, Dict, List, Optional

from uav4pe_environments import vocabulary
from uav4pe_environments.vocabulary import N_ACTIONS

SCHEMA_VERSION = 1


def problems(record: Dict[str, Any]) -> List[str]:
    """What makes a run not a success whatever it explored (empty for a mission that ran its course): the UAV
    never flew, the planner was lost (the failsafe landed the UAV), or the safety monitor counted unsafe events.
    Works on a result record (the result file's JSON object), so that the commands reading result files agree."""
    found = []
    if record.get("notFlownReason"):
        found.append("the UAV never flew: " + record["notFlownReason"])
    if record.get("endReason") == "planner_lost":
        found.append("the planner was lost at %.1f s; the failsafe landed the UAV" % (record.get("plannerLostAt_s")
                                                                                     or 0.0))
    if record.get("unsafeEvents"):
        found.append("%d unsafe event(s)" % record["unsafeEvents"])
    return found


def count_actions(sequence: List[int]) -> List[int]:
    counts = [0] * N_ACTIONS
    for action in sequence:
        counts[action] += 1
    return counts


@dataclasses.dataclass
class MissionResult:
    conf: str
    map: str
    seed: int
    targetFound: int
    exploredArea: float
    takeoffsCount: int
    actionSequence: List[int]
    actionsToFullExploration: Optional[int]
    fullyExplored: bool
    flightTime_s: float
    pathLength_m: float
    lowestBattery: float
    emergencyLandings: int
    timeToTarget_s: Optional[float]
    timeToFullExploration_s: Optional[float]
    unsafeEvents: int
    missionTime_s: float
    maxRunTime_s: float
    endReason: str
    strategy: str
    batteryModel: str
    navigationSettings: str
    decisionPeriod_s: float
    treeQueriesTotal: int = 0
    plannerLostAt_s: Optional[float] = None
    notFlownReason: Optional[str] = None
    eventLog: Optional[str] = None
    type: str = "simulation"
    timing: Dict[str, float] = dataclasses.field(default_factory=dict)
    # the run's events (also in the event log file); not part of the result record
    events: List[Dict[str, Any]] = dataclasses.field(default_factory=list, repr=False, compare=False)

    @property
    def actionsTotal(self) -> int:
        return len(self.actionSequence)

    @property
    def actionsCount(self) -> List[int]:
        return count_actions(self.actionSequence)

    def to_record(self) -> Dict[str, Any]:
        """The result file's JSON object (key order as in the schema table)."""
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "events"}
        record: Dict[str, Any] = {"schema_version": SCHEMA_VERSION, "type": self.type, "conf": self.conf,
                                  "map": self.map, "seed": self.seed, "targetFound": self.targetFound,
                                  "exploredArea": self.exploredArea, "takeoffsCount": self.takeoffsCount,
                                  "actionsTotal": self.actionsTotal, "actionsCount": self.actionsCount,
                                  "actionSequence": list(self.actionSequence)}
        for key in ("actionsToFullExploration", "fullyExplored", "flightTime_s", "pathLength_m", "lowestBattery",
                    "emergencyLandings", "timeToTarget_s", "timeToFullExploration_s", "unsafeEvents",
                    "missionTime_s", "maxRunTime_s", "endReason", "strategy", "batteryModel",
                    "navigationSettings", "decisionPeriod_s", "treeQueriesTotal", "plannerLostAt_s",
                    "notFlownReason", "eventLog", "timing"):
            record[key] = data[key]
        return record

    @property
    def problems(self) -> List[str]:
        """See :func:`problems`."""
        return problems(self.to_record())

    def action_counts_text(self) -> str:
        """The action counts named as the paper names the actions (the vocabulary's ACTION_NAMES):
        'StayOnGround 3, Hover 2, Explore 48, Inspect 18, Land 1'."""
        return ", ".join("%s %d" % (name, count) for name, count in zip(vocabulary.ACTION_NAMES, self.actionsCount))

    def summary(self) -> str:
        text = ("%s on %s, seed %d: %s after %.1f s; target found %s, explored %.2f %%, %d take-offs, %d actions (%s); "
                "flight %.1f s, path %.1f m, lowest battery %.0f %%, emergency landings %d, unsafe events %d"
                % (self.conf, self.map, self.seed, self.endReason, self.missionTime_s,
                   "yes" if self.targetFound else "no", self.exploredArea, self.takeoffsCount, self.actionsTotal,
                   self.action_counts_text(), self.flightTime_s, self.pathLength_m, 100 * self.lowestBattery,
                   self.emergencyLandings, self.unsafeEvents))
        return text + "".join("; %s" % problem for problem in self.problems)
