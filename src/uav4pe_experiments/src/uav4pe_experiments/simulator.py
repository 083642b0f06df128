"""The headless mission simulator: planner, navigation and emulated UAV on one simulated clock, no ROS master.

Cadence (defaults): a planner decision every 10 s of simulated time, the navigation loop at 5 Hz, the dynamics
at 50 Hz (10 ticks per navigation tick, advanced in one tight loop). At each decision the planner first observes
the navigation's report that followed its previous action (flight state, battery, explored fraction, surface, target
found, time: ``policy.observe_report`` when the policy has it, else the flight state 0..4 to ``observe``), then acts; the action goes to the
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
import time
from typing import Any, Optional, Tuple, Union

from uav4pe_environments.maps import GridMap, load_map
from uav4pe_navigation.config import NavigationConfig, load_navigation_config
from uav4pe_navigation.executor import ActionExecutor
from uav4pe_environments.geometry import cell_to_world
from uav4pe_environments.vehicle import EmulatedVehicle
from uav4pe_environments.vocabulary import Surface

from uav4pe_navigation.metrics import MissionResult
from uav4pe_navigation.recorder import MissionRecorder


class SimulationError(ValueError):
    """Bad simulator input (the message says which)."""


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


def load_planner(conf: Any, seed: int):
    """(config, policy) from the mission planner package; `conf` is a configuration name or file, or an already
    loaded ``MissionConfig``."""
    try:
        from uav4pe_mission_planner.config import load_config
        from uav4pe_mission_planner.policy import make_policy
    except ImportError as err:
        raise SimulationError("the mission planner (uav4pe_mission_planner) is not available: %s" % err) from None
    config = load_config(conf) if isinstance(conf, (str, os.PathLike)) else conf
    return config, make_policy(config, seed)


def run_mission(conf: Any = "conf7.1", map_name: Union[str, GridMap] = "map-16A", seed: int = 0,
                out_dir: Optional[Union[str, os.PathLike]] = None, max_run_time_s: Optional[float] = None,
                navigation: Union[str, NavigationConfig] = "navigation", policy: Any = None,
                decision_period_s: float = 10.0, run_name: Optional[str] = None, vision: Any = False) -> MissionResult:
    """Run one mission; with ``out_dir`` write ``<run>.events.jsonl`` and ``<run>.result.json`` there.

    ``conf`` is a configuration name or file, or a loaded ``MissionConfig``. ``policy`` (an object with
    reset/act/observe) replaces the planner built from ``conf``; then ``max_run_time_s`` is required.

    ``vision`` runs the emulated camera and the detector in the loop (True: a
    ``uav4pe_vision.in_the_loop.VisionInTheLoop`` at its default camera rate, seeded with ``seed``; or such an object):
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
        vision = VisionInTheLoop(grid_map, seed=seed)  # its default camera rate, as simulation.launch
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

    recorder = MissionRecorder(conf if isinstance(conf, str) else conf.name, grid_map.name, seed, max_run_time_s, nav_config.strategy,
                               nav_config.battery.model, nav_name, decision_period_s)
    x0, y0 = cell_to_world(*grid_map.start_cell, cell_size_m=grid_map.cell_size_m, origin_cell=grid_map.start_cell)
    vehicle = EmulatedVehicle(nav_config.dynamics, nav_config.battery, position_enu_m=(x0, y0, 0.0))
    executor = ActionExecutor(grid_map, vehicle, nav_config, emit=recorder.log)
    policy.reset()

    sequence = recorder.sequence
    last_action = None
    dynamics = vehicle.dynamics
    battery = vehicle.battery
    recorder.sample(dynamics.position_enu_m, battery.fraction)
    t_planner = t_nav = t_dyn = t_vision = 0.0
    perf = time.perf_counter
    end_reason = "max_run_time"
    now = 0.0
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
                _observe(policy, last_action, executor, *reported)
            action, info = policy.act()
            t_planner += perf() - t0
            action = int(action)
            recorder.decision(now, action, info, executor.flight_state)
            last_action = action
            executor.command(action, now)
        if vision is not None:
            t_vision += _feed_vision(vision, executor, now, dynamics)
        t0 = perf()
        executor.update(now, state)
        reported = (state, now)  # what the navigation reports after this tick (the ROS node's MissionState)
        t1 = perf()
        vehicle.advance(steps_per_tick)
        t_dyn += perf() - t1
        t_nav += t1 - t0
        recorder.sample((dynamics.x, dynamics.y, dynamics.z), battery.fraction)

    wall = time.perf_counter() - wall_start
    timing = {"total_s": round(wall, 4), "planner_s": round(t_planner, 4), "navigation_s": round(t_nav, 4),
              "dynamics_s": round(t_dyn, 4)}
    if vision is not None:
        timing["vision_s"] = round(t_vision, 4)
    result = recorder.finish(now, end_reason, executor, dynamics.armed_time_s, timing)
    if out_dir is not None:
        recorder.write(result, out_dir, run_name)
    return result


def _observe(policy: Any, action: int, executor: ActionExecutor, vehicle_state, time_s: float) -> None:
    """What followed the policy's last action: everything the navigation reports (the planner's
    ``NavigationReport``, as the ROS navigation node publishes it after the previous tick) for a policy that takes
    it (``observe_report``), else the flight state (``observe``)."""
    observe_report = getattr(policy, "observe_report", None)
    if observe_report is None:
        policy.observe(action, executor.flight_state)
        return
    from uav4pe_mission_planner.formulation import NavigationReport
    exploration = executor.exploration
    observe_report(action, NavigationReport(
        flight_state=executor.flight_state, battery_fraction=vehicle_state.battery_fraction,
        explored_fraction=exploration.fraction, target_found=exploration.target_found, mission_time_s=time_s,
        surface_type=int(Surface.UNKNOWN) if executor.surface_type is None else executor.surface_type))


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
