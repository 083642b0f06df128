"""The mission recorder: what every harness records of a run (decisions, path, battery) and the result it builds.

The headless simulator and the ROS navigation node both feed one `MissionRecorder`, so a mission writes the same
event log (JSON Lines) and result file (`uav4pe_navigation.metrics`) whichever harness ran it.

Given the mission time, :meth:`MissionRecorder.sample` also logs a ``track`` event (position in the map frame and
battery fraction) at most every ``track_period_s`` of mission time and only when either changed, so that a run's
picture (``uav4pe_experiments.runplot``) can draw the flown path and the battery from the event log alone.
"""
from __future__ import annotations

import math
import pathlib
from typing import Any, Dict, Optional

from uav4pe_environments.vocabulary import ACTION_LABELS, N_ACTIONS

from uav4pe_navigation.metrics import MissionResult
from uav4pe_navigation.runlog import EventLog, write_json_atomic


def info_field(info: Any, name: str, default=None):
    """A field of the planner's information, which may be a dict or an object."""
    if info is None:
        return default
    if isinstance(info, dict):
        return info.get(name, default)
    return getattr(info, name, default)


#: Mission seconds between two ``track`` events (the path and battery in the event log).
TRACK_PERIOD_S = 1.0


class MissionRecorder:
    def __init__(self, conf: str, map_name: str, seed: int, max_run_time_s: float, strategy: str,
                 battery_model: str, navigation_name: str, decision_period_s: float, kind: str = "simulation",
                 track_period_s: float = TRACK_PERIOD_S):
        self.log = EventLog()
        self.conf, self.map_name, self.seed, self.kind = conf, map_name, seed, kind
        self.max_run_time_s = float(max_run_time_s)
        self.strategy, self.battery_model, self.navigation_name = strategy, battery_model, navigation_name
        self.decision_period_s = float(decision_period_s)
        self.sequence = []
        self.tree_queries = 0
        self.lowest_battery: Optional[float] = None
        self.path_length_m = 0.0
        self._last_position = None
        self.track_period_s = float(track_period_s)
        self._last_track = None  # (t, position, battery) of the last track event
        self.log.add(0.0, "run_start", conf=conf, map=map_name, seed=seed, max_run_time_s=self.max_run_time_s,
                     strategy=strategy, battery_model=battery_model, navigation=navigation_name,
                     decision_period_s=self.decision_period_s)

    def decision(self, now_s: float, action: int, info: Any, observed_state: int) -> None:
        """Log one decision; what the planner puts in ``info.log_fields`` (its search tree, a belief summary) is
        logged with it."""
        queries = int(info_field(info, "tree_queries", 0) or 0)
        self.tree_queries += queries
        name = ACTION_LABELS[action] if 0 <= action < N_ACTIONS else None
        fields = dict(action=action, name=name, observed_state=observed_state, tree_queries=queries,
                      root_values=info_field(info, "root_values"), belief=info_field(info, "belief"))
        for key, value in (info_field(info, "log_fields", None) or {}).items():
            fields.setdefault(key, value)
        self.log.add(now_s, "decision", **fields)
        self.sequence.append(action)

    def sample(self, position_enu_m, battery_fraction: float, now_s: Optional[float] = None) -> None:
        """Account the vehicle's position and battery at one navigation tick; with ``now_s`` (mission time) also
        log a ``track`` event when ``track_period_s`` has passed since the last one and something changed."""
        if now_s is not None:
            self._track(now_s, position_enu_m, battery_fraction)
        if self.lowest_battery is None or battery_fraction < self.lowest_battery:
            self.lowest_battery = battery_fraction
        if self._last_position is not None and position_enu_m != self._last_position:
            px, py, pz = self._last_position
            qx, qy, qz = position_enu_m
            self.path_length_m += math.sqrt((qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2)
        self._last_position = tuple(position_enu_m)

    def _track(self, now_s: float, position_enu_m, battery_fraction: float) -> None:
        position = [round(float(v), 3) for v in position_enu_m]
        battery = round(float(battery_fraction), 4)
        last = self._last_track
        if last is not None and (now_s - last[0] < self.track_period_s - 1e-9
                                 or (position == last[1] and battery == last[2])):
            return
        self._last_track = (now_s, position, battery)
        self.log.add(now_s, "track", position_enu_m=position, battery=battery)

    def finish(self, now_s: float, end_reason: str, executor, flight_time_s: float,
               timing: Optional[Dict[str, float]] = None, planner_lost_at_s: Optional[float] = None) -> MissionResult:
        exploration = executor.exploration
        result = MissionResult(
            conf=self.conf, map=self.map_name, seed=self.seed, targetFound=int(exploration.target_found),
            exploredArea=round(100.0 * exploration.fraction, 2), takeoffsCount=executor.takeoffs,
            actionSequence=list(self.sequence), actionsToFullExploration=executor.full_exploration_action_index,
            fullyExplored=exploration.complete, flightTime_s=round(flight_time_s, 3),
            pathLength_m=round(self.path_length_m, 3),
            lowestBattery=round(self.lowest_battery if self.lowest_battery is not None else 1.0, 4),
            emergencyLandings=executor.emergency_landings, timeToTarget_s=executor.target_found_time_s,
            timeToFullExploration_s=executor.full_exploration_time_s, unsafeEvents=executor.unsafe_events,
            missionTime_s=round(now_s, 3), maxRunTime_s=self.max_run_time_s, endReason=end_reason,
            strategy=self.strategy, batteryModel=self.battery_model, navigationSettings=self.navigation_name,
            decisionPeriod_s=self.decision_period_s, treeQueriesTotal=self.tree_queries, type=self.kind,
            timing=dict(timing or {}),
            plannerLostAt_s=None if planner_lost_at_s is None else round(planner_lost_at_s, 3),
            notFlownReason=executor.not_flown_reason)
        self.log.add(now_s, "run_end", reason=end_reason, explored_pct=result.exploredArea,
                     target_found=result.targetFound, actions_total=result.actionsTotal,
                     problems=result.problems)
        result.events = self.log.events
        return result

    def write(self, result: MissionResult, out_dir, run_name: Optional[str] = None) -> pathlib.Path:
        """Write ``<run>.events.jsonl`` and ``<run>.result.json`` (each atomically); returns the result path."""
        name = run_name or "%s_%s_seed%d" % (self.conf, self.map_name, self.seed)
        out = pathlib.Path(out_dir)
        events_path = out / (name + ".events.jsonl")
        result.eventLog = events_path.name
        self.log.write(events_path)
        return write_json_atomic(out / (name + ".result.json"), result.to_record())
