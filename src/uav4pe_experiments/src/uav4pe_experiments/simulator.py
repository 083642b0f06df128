"""The headless mission simulator: planner, navigation and emulated UAV on one simulated clock, no ROS master.

Cadence (defaults): a planner decision every 10 s of simulated time, the navigation loop at 5 Hz, the dynamics
at 50 Hz (10 ticks per navigation tick, advanced in one tight loop). At each decision the planner first observes
the navigation's flight state (0..4) that followed its previous action, then acts; the action goes to the
navigation at once. The planner decides at most ``n_steps`` times (its configuration's limit; the last action
then stands). The run ends at the maximum run time (default: the last of the configuration's
``max_run_time_s``, 720 s for the main configurations) or when the map is fully explored and the UAV has
landed. Nothing reads the wall clock except the timing report, so a run is a pure function of its inputs and
seed.
"""
from __future__ import annotations

import dataclasses
import math
import os
import pathlib
import time
from typing import Any, Optional, Tuple, Union

from uav4pe_environments.maps import GridMap, load_map
from uav4pe_navigation.config import NavigationConfig, load_navigation_config
from uav4pe_navigation.executor import ACTION_NAMES, ActionExecutor
from uav4pe_navigation.geometry import cell_to_world
from uav4pe_navigation.vehicle import EmulatedVehicle

from uav4pe_experiments.metrics import MissionResult
from uav4pe_experiments.runlog import EventLog, write_json_atomic


class SimulationError(ValueError):
    """Bad simulator input (the message says which)."""


def _info_field(info: Any, name: str, default=None):
    if info is None:
        return default
    if isinstance(info, dict):
        return info.get(name, default)
    return getattr(info, name, default)


def default_max_run_time(config: Any) -> float:
    """The configuration's run length: the last entry of ``max_run_time_s`` (the latest 2022 batch length)."""
    value = getattr(config, "max_run_time_s", None)
    if isinstance(value, (list, tuple)):
        if not value:
            raise SimulationError("configuration %s has an empty max_run_time_s" % getattr(config, "name", "?"))
        value = value[-1]
    if value is None:
        raise SimulationError("configuration %s has no max_run_time_s" % getattr(config, "name", "?"))
    return float(value)


def load_planner(conf: str, seed: int):
    """(config, policy) from the mission planner package."""
    try:
        from uav4pe_mission_planner.config import load_config
        from uav4pe_mission_planner.policy import make_policy
    except ImportError as err:
        raise SimulationError("the mission planner (uav4pe_mission_planner) is not available: %s" % err) from None
    config = load_config(conf)
    return config, make_policy(config, seed)


def run_mission(conf: str = "conf7.1", map_name: Union[str, GridMap] = "map-16A", seed: int = 0,
                out_dir: Optional[Union[str, os.PathLike]] = None, max_run_time_s: Optional[float] = None,
                navigation: Union[str, NavigationConfig] = "navigation", policy: Any = None,
                decision_period_s: float = 10.0, run_name: Optional[str] = None, vision: Any = False) -> MissionResult:
    """Run one mission; with ``out_dir`` write ``<run>.events.jsonl`` and ``<run>.result.json`` there.

    ``policy`` (an object with reset/act/observe) replaces the planner built from ``conf``; then
    ``max_run_time_s`` is required.

    ``vision`` runs the emulated camera and the detector in the loop (True: a
    ``uav4pe_vision.in_the_loop.VisionInTheLoop`` at the navigation rate, seeded with ``seed``; or such an object):
    at every navigation tick ``vision.process(now, x, y, z, yaw)`` returns a vision result or None, which goes to
    the executor (``observe_vision``), and the target is found by the camera (``target_detection: vision``, the
    settings name gets "+vision"). The wall time it costs is ``timing["vision_s"]``.
    """
    wall_start = time.perf_counter()
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SimulationError("seed must be a non-negative integer, got %r" % (seed,))
    if max_run_time_s is not None and not (max_run_time_s > 0 and math.isfinite(max_run_time_s)):
        raise SimulationError("max run time must be a positive number of seconds, got %r" % (max_run_time_s,))
    if not decision_period_s > 0:
        raise SimulationError("decision period must be positive, got %r" % (decision_period_s,))
    grid_map = map_name if isinstance(map_name, GridMap) else load_map(map_name)
    if isinstance(navigation, NavigationConfig):
        nav_config, nav_name = navigation, "custom"
    else:
        nav_config, nav_name = load_navigation_config(navigation), str(navigation)
    if vision is True:
        from uav4pe_vision.in_the_loop import VisionInTheLoop
        vision = VisionInTheLoop(grid_map, rate_hz=nav_config.loop_rate_hz, seed=seed)
    elif vision is False:
        vision = None
    if vision is not None and nav_config.target_detection != "vision":
        nav_config, nav_name = dataclasses.replace(nav_config, target_detection="vision"), nav_name + "+vision"
    max_decisions = None
    if policy is None:
        config, policy = load_planner(conf, seed)
        if max_run_time_s is None:
            max_run_time_s = default_max_run_time(config)
        max_decisions = getattr(config, "n_steps", None)
    elif max_run_time_s is None:
        raise SimulationError("max_run_time_s is required when a policy object is given")

    nav_dt, steps_per_tick = _tick_sizes(nav_config)
    ticks_per_decision = max(1, int(round(decision_period_s / nav_dt)))
    n_ticks = int(math.ceil(max_run_time_s / nav_dt - 1e-9))

    log = EventLog()
    x0, y0 = cell_to_world(*grid_map.start_cell, cell_size_m=grid_map.cell_size_m, origin_cell=grid_map.start_cell)
    vehicle = EmulatedVehicle(nav_config.dynamics, nav_config.battery, position_enu_m=(x0, y0, 0.0))
    executor = ActionExecutor(grid_map, vehicle, nav_config, emit=log)
    log.add(0.0, "run_start", conf=conf, map=grid_map.name, seed=seed, max_run_time_s=max_run_time_s,
            strategy=nav_config.strategy, battery_model=nav_config.battery.model, navigation=nav_name,
            decision_period_s=decision_period_s)
    policy.reset()

    sequence = []
    tree_queries = 0
    last_action = None
    lowest_battery = vehicle.battery.fraction
    path_length = 0.0
    px, py, pz = vehicle.dynamics.position_enu_m
    t_planner = t_nav = t_dyn = t_vision = 0.0
    perf = time.perf_counter
    end_reason = "max_run_time"
    now = 0.0
    dynamics = vehicle.dynamics
    for tick in range(n_ticks + 1):
        now = tick * nav_dt
        if executor.mission_complete:
            end_reason = "explored_and_landed"
            break
        if tick == n_ticks:
            now = max_run_time_s
            break
        state = vehicle.state(now)
        if tick % ticks_per_decision == 0 and (max_decisions is None or len(sequence) < max_decisions):
            t0 = perf()
            if last_action is not None:
                policy.observe(last_action, executor.flight_state)
            action, info = policy.act()
            t_planner += perf() - t0
            action = int(action)
            queries = _info_field(info, "tree_queries", 0) or 0
            tree_queries += int(queries)
            log.add(now, "decision", action=action, name=ACTION_NAMES[action] if 0 <= action < 5 else None,
                    observed_state=executor.flight_state, tree_queries=int(queries),
                    root_values=_info_field(info, "root_values"), belief=_info_field(info, "belief"))
            sequence.append(action)
            last_action = action
            executor.command(action, now)
        if vision is not None:
            t_vision += _feed_vision(vision, executor, now, dynamics)
        t0 = perf()
        executor.update(now, state)
        t1 = perf()
        vehicle.advance(steps_per_tick)
        t_dyn += perf() - t1
        t_nav += t1 - t0
        b = vehicle.battery.fraction
        if b < lowest_battery:
            lowest_battery = b
        qx, qy, qz = dynamics.x, dynamics.y, dynamics.z
        if qx != px or qy != py or qz != pz:
            path_length += math.sqrt((qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2)
            px, py, pz = qx, qy, qz

    exploration = executor.exploration
    wall = time.perf_counter() - wall_start
    result = MissionResult(
        conf=conf, map=grid_map.name, seed=seed, targetFound=int(exploration.target_found),
        exploredArea=round(100.0 * exploration.fraction, 2), takeoffsCount=executor.takeoffs,
        actionSequence=sequence, actionsToFullExploration=executor.full_exploration_action_index,
        fullyExplored=exploration.complete, flightTime_s=round(dynamics.armed_time_s, 3),
        pathLength_m=round(path_length, 3), lowestBattery=round(lowest_battery, 4),
        emergencyLandings=executor.emergency_landings, timeToTarget_s=executor.target_found_time_s,
        timeToFullExploration_s=executor.full_exploration_time_s, unsafeEvents=executor.unsafe_events,
        missionTime_s=round(now, 3), maxRunTime_s=float(max_run_time_s), endReason=end_reason,
        strategy=nav_config.strategy, batteryModel=nav_config.battery.model, navigationSettings=nav_name,
        decisionPeriod_s=float(decision_period_s), treeQueriesTotal=tree_queries,
        timing={"total_s": round(wall, 4), "planner_s": round(t_planner, 4), "navigation_s": round(t_nav, 4),
                "dynamics_s": round(t_dyn, 4)})
    if vision is not None:
        result.timing["vision_s"] = round(t_vision, 4)
    log.add(now, "run_end", reason=end_reason, explored_pct=result.exploredArea, target_found=result.targetFound,
            actions_total=result.actionsTotal)
    if out_dir is not None:
        name = run_name or "%s_%s_seed%d" % (conf, grid_map.name, seed)
        out = pathlib.Path(out_dir)
        events_path = out / (name + ".events.jsonl")
        result.eventLog = events_path.name
        log.write(events_path)
        write_json_atomic(out / (name + ".result.json"), result.to_record())
    result.events = log.events
    return result


def _feed_vision(vision: Any, executor: ActionExecutor, now: float, dynamics) -> float:
    """Run the camera and detector for this tick (if a frame is due) and hand the result to the executor;
    returns the wall seconds spent."""
    start = time.perf_counter()
    seen = vision.process(now, dynamics.x, dynamics.y, dynamics.z, dynamics.yaw_rad)
    if seen is not None:
        target = seen.target
        executor.observe_vision(now, int(seen.surface.surface_type),
                                None if target is None else (target.cell_row, target.cell_col),
                                None if target is None else (target.x_m, target.y_m))
    return time.perf_counter() - start


def _tick_sizes(nav_config: NavigationConfig) -> Tuple[float, int]:
    nav_dt = 1.0 / nav_config.loop_rate_hz
    ratio = nav_config.dynamics.rate_hz / nav_config.loop_rate_hz
    steps = int(round(ratio))
    if steps < 1 or abs(ratio - steps) > 1e-6:
        raise SimulationError("the dynamics rate (%g Hz) must be a whole multiple of the navigation rate (%g Hz)"
                              % (nav_config.dynamics.rate_hz, nav_config.loop_rate_hz))
    return nav_dt, steps
