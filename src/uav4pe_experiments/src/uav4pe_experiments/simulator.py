"""The headless mission simulator: planner, navigation and emulated UAV on one simulated clock, no ROS master.

Cadence (defaults): a planner decision every 10 s of simulated time, the navigation loop at 5 Hz, the dynamics
at 50 Hz (10 ticks per navigation tick, advanced in one tight loop). At each decision the planner first observes
what the navigation reported after its previous action (``observe_report`` with the mission loop's report:
flight state, battery, explored fraction, surface, target found, time, when the policy has it, else the flight
state 0..4 to ``observe``), then acts; the action goes to the
navigation at once. The planner decides at most ``n_steps`` times (its configuration's limit; the last action
then stands). The run ends at the maximum run time (default: the last of the configuration's
``max_run_time_s``, 720 s for the main configurations) or when the map is fully explored and the UAV has
landed. The schedule (decision due times, ticks, camera frames, watchdog, end conditions) is the navigation's
:class:`~uav4pe_navigation.mission.MissionLoop`, the same object the ROS navigation node runs; this module only
adds the emulated vehicle, the in-line planner and the camera. Nothing reads the wall clock except the timing
report, so a run is a pure function of its inputs and seed.
"""
from __future__ import annotations

import itertools
import os
import time
from typing import Any, Callable, Dict, List, Optional, Union

from uav4pe_environments.geometry import cell_to_world
from uav4pe_environments.maps import GridMap
from uav4pe_environments.vehicle import EmulatedVehicle
from uav4pe_mission_planner.policy import make_policy
from uav4pe_navigation.config import NavigationConfig
from uav4pe_navigation.as_run_executor import make_executor
from uav4pe_navigation.metrics import MissionResult
from uav4pe_navigation.mission import LoopSettings, MissionLoop, PolicyDecisions, VisionObservation
from uav4pe_navigation.mission_setup import MissionSetupError, load_mission_setup
from uav4pe_navigation.recorder import MissionRecorder

#: bad simulator input (the message says which); the mission setup's error
SimulationError = MissionSetupError


def run_mission(conf: Any = "conf7.1", map_name: Union[str, GridMap] = "map-16A", seed: int = 0,
                out_dir: Optional[Union[str, os.PathLike]] = None, max_run_time_s: Optional[float] = None,
                navigation: Union[str, NavigationConfig] = "navigation", policy: Any = None,
                decision_period_s: float = 10.0, run_name: Optional[str] = None, vision: Any = False,
                command_gate: Optional[Callable[[PolicyDecisions, List[Dict[str, Any]], Any], Any]] = None
                ) -> MissionResult:
    """Run one mission; with ``out_dir`` write ``<run>.events.jsonl`` and ``<run>.result.json`` there (``run_name``,
    default :meth:`~uav4pe_navigation.mission_setup.MissionSetup.run_name`: every result-changing setting).

    ``conf`` is a configuration name or file, or a loaded ``MissionConfig``. ``policy`` (an object with
    reset/act/observe) replaces the planner built from ``conf``; then ``max_run_time_s`` is required.

    ``vision`` runs the emulated camera and the detector in the loop (True: a
    ``uav4pe_vision.in_the_loop.VisionInTheLoop`` at its default camera rate, seeded with ``seed``, with the
    hardware manifest's camera mount; or such an object): at each camera frame time (``vision.rate_hz``; an object without one is asked at every tick)
    ``vision.process(now, x, y, z, yaw)`` returns a vision result or None, which goes to the executor
    (``observe_vision``), and the target is found by the camera (``target_detection: vision``, the settings name
    gets "+vision"). The wall time it costs is ``timing["vision_s"]``.

    ``command_gate(planner, events, executor)`` returns the decision source to use in place of the planner's own
    schedule: given the planner's decision source, the run's event list (growing as the run goes) and the
    executor, it chooses when each decision is taken (``uav4pe_experiments.replay`` releases the logged commands
    where a 2022 log placed them).
    """
    wall_start = time.perf_counter()
    if not (isinstance(decision_period_s, (int, float)) and decision_period_s > 0):
        raise SimulationError("decision period must be positive, got %r" % (decision_period_s,))
    with_vision = vision is not False and vision is not None
    setup = load_mission_setup(conf, map_name, seed, max_run_time_s, navigation,
                               target_detection="vision" if with_vision else "", with_planner_config=policy is None)
    grid_map, nav_config = setup.grid, setup.nav_config
    steps_per_tick = _steps_per_tick(nav_config)
    if vision is True:
        from uav4pe_environments.camera import CameraConfig
        from uav4pe_hardware.manifest import load_manifest
        from uav4pe_vision.in_the_loop import VisionInTheLoop
        mount = load_manifest().camera_mount   # the camera where the ROS modes' tf tree puts it
        camera = CameraConfig(camera_offset_body_m=mount.offset_body_m, camera_yaw_body_rad=mount.yaw_body_rad)
        vision = VisionInTheLoop(grid_map, camera_config=camera, seed=seed)  # its default rate, as simulation.launch
    rate = getattr(vision, "rate_hz", None) if with_vision else None
    command_timing = nav_config.command_timing
    if not command_timing.first_delay_s < decision_period_s:
        raise SimulationError("command_timing.first_delay_s (%g s) must be shorter than the decision period (%g s)"
                              % (command_timing.first_delay_s, decision_period_s))
    settings = LoopSettings(planning_period_s=decision_period_s, first_decision_s=command_timing.start_s,
                            vision_rate_hz=0.0 if rate is None else float(rate))
    if policy is None:
        policy = make_policy(setup.config, seed)

    recorder = MissionRecorder(setup.conf_name, grid_map.name, setup.seed, setup.max_run_time_s, nav_config.strategy,
                               nav_config.battery.model, setup.navigation_name, decision_period_s)
    x0, y0 = cell_to_world(*grid_map.start_cell, cell_size_m=grid_map.cell_size_m, origin_cell=grid_map.start_cell)
    vehicle = EmulatedVehicle(nav_config.dynamics, nav_config.battery, position_enu_m=(x0, y0, 0.0))
    executor = make_executor(grid_map, vehicle, nav_config, emit=recorder.log)
    loop = MissionLoop(executor, recorder, setup.max_run_time_s, settings, max_decisions=setup.max_decisions)
    planner = PolicyDecisions(policy, report=loop.report)
    if command_gate is not None:
        decisions = command_gate(planner, recorder.log.events, executor)
    elif command_timing.first_delay_s > 0:
        decisions = FirstDecisionLate(planner, command_timing.first_delay_s)
    else:
        decisions = planner
    camera = CameraInTheLoop(vision, vehicle.dynamics) if with_vision else None

    t_dyn = 0.0
    perf = time.perf_counter
    for tick in itertools.count():
        now = loop.tick_time_of(tick)
        end_reason = loop.tick(now, vehicle.state(now), decisions, camera)
        if end_reason is not None:
            break
        t0 = perf()
        vehicle.advance(steps_per_tick)
        t_dyn += perf() - t0

    timing = {"total_s": round(time.perf_counter() - wall_start, 4), "planner_s": round(planner.planner_s, 4),
              "navigation_s": round(loop.navigation_s, 4), "dynamics_s": round(t_dyn, 4)}
    if camera is not None:
        timing["vision_s"] = round(camera.vision_s, 4)
    result = loop.finish(now, end_reason, vehicle.dynamics.armed_time_s, timing)
    if out_dir is not None:
        recorder.write(result, out_dir, run_name or setup.run_name(decision_period_s))
    return result


class FirstDecisionLate:
    """A decision source whose first decision comes ``delay_s`` after it is due, the later ones on time (the
    navigation settings' ``command_timing.first_delay_s``: the 2022 planner's first search was slow)."""

    def __init__(self, source: PolicyDecisions, delay_s: float):
        self.source = source
        self.delay_s = float(delay_s)
        self._first_due_s: Optional[float] = None
        self._first_taken = False

    def take(self, now_s: float, due: bool, observed_state: int, wait_s: float):
        if self._first_taken:
            return self.source.take(now_s, due, observed_state, wait_s)
        if due and self._first_due_s is None:
            self._first_due_s = now_s
        if self._first_due_s is None or now_s < self._first_due_s + self.delay_s - 1e-9:
            return ()
        self._first_taken = True
        return self.source.take(now_s, True, observed_state, wait_s)


class CameraInTheLoop:
    """The headless vision source of the mission loop: the emulated camera and detector at the UAV's true pose."""

    def __init__(self, vision: Any, dynamics):
        self.vision = vision
        self.dynamics = dynamics
        self.vision_s = 0.0   # wall seconds spent

    def take(self, now_s: float, frame_s: Optional[float], wait_s: Optional[float]) -> List[VisionObservation]:
        start = time.perf_counter()
        d = self.dynamics
        seen = self.vision.process(now_s, d.x, d.y, d.z, d.yaw_rad)
        self.vision_s += time.perf_counter() - start
        if seen is None:
            return []
        target = seen.target
        return [VisionObservation(now_s, int(seen.surface.surface_type),
                                  None if target is None else (target.cell_row, target.cell_col),
                                  None if target is None else (target.x_m, target.y_m))]


def _steps_per_tick(nav_config: NavigationConfig) -> int:
    ratio = nav_config.dynamics.rate_hz / nav_config.loop_rate_hz
    steps = int(round(ratio))
    if steps < 1 or abs(ratio - steps) > 1e-6:
        raise SimulationError("the dynamics rate (%g Hz) must be a whole multiple of the navigation rate (%g Hz)"
                              % (nav_config.dynamics.rate_hz, nav_config.loop_rate_hz))
    return steps
