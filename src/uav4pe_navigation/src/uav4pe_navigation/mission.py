"""The lock-step mission loop (ROS-free): one object owns the mission schedule, for every harness.

The headless simulator and the ROS navigation node both call :meth:`MissionLoop.tick` once per navigation tick
(the loop rate, 5 Hz by default) with the tick's time and the vehicle's state, and hand it where decisions and
vision results come from. What one tick does, in this order:

1. the mission record (:class:`~uav4pe_navigation.recorder.MissionRecorder`) samples position and battery (and
   logs them as a ``track`` event once per mission second);
2. end conditions: the map explored and the UAV landed (``explored_and_landed``), or the maximum run time reached
   (``max_run_time``; the result then gives the run time as the mission time);
3. planner decisions: at the due times ``first_decision_s + k * planning_period_s`` (k below the planner's
   ``n_steps``, the last action then stands) the decision source is asked for the decision due now. A ROS source
   waits for it on the wall clock: up to ``first_planner_wait_s`` for the first, ``planner_wait_s`` later, and only
   ``SILENT_PLANNER_WAIT_S`` while the failsafe is active. Decisions stamped earlier (late or manual) are applied
   at the tick that finds them;
4. the planner watchdog (:class:`~uav4pe_navigation.watchdog.PlannerWatchdog`): while decisions are still
   expected, no decision for ``planner_timeout_periods`` periods with the UAV airborne makes the navigation hover,
   and ``failsafe_hover_s`` later land on the nearest safe cell. Once the UAV is landed (and disarmed) with the
   planner still silent that long, the mission ends (``planner_lost``; the result says when it was found silent);
5. vision: with a camera rate (``vision_rate_hz`` > 0) and the target found by vision, the first tick at or after
   each frame time applies that frame's results (a ROS source waits for them: ``first_vision_wait_s`` for the
   first, ``vision_wait_s`` later; after a timeout the loop warns and takes results as they come); without a
   rate, whatever arrived since the last tick;
6. the executor's step, which sets the tick's setpoint and requests.

The harness then advances the emulated vehicle (headless) or sends the tick's command (ROS). Time only enters as
the ``now_s`` arguments; the wall clock is read only by the injected ``timer`` (the timing report).

Mission time is an offset the loop keeps (:class:`MissionClock`): the ROS harness hands it the stamps of the vehicle
states (ROS time, integer nanoseconds) and the loop counts mission time from its origin. On the emulated modes'
/clock, which starts at 0 with the mission, the origin is 0; in real mode every node runs on the wall clock and the
origin is the first tick's stamp (about 1.7e9 s), so that motion capture and camera drivers started before the
launch stamp in the same time as everything else.
"""
from __future__ import annotations

import dataclasses
import logging
import math
import time
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

from uav4pe_environments.schedule import Periodic
from uav4pe_environments.vocabulary import FlightState, Surface, action_label
from uav4pe_mission_planner.formulation import NavigationReport

from uav4pe_navigation.mission_setup import MissionSetupError
from uav4pe_navigation.watchdog import PlannerWatchdog

EXPLORED_AND_LANDED = "explored_and_landed"
MAX_RUN_TIME = "max_run_time"
PLANNER_LOST = "planner_lost"
#: with the failsafe active the planner is silent: do not hold the mission up waiting for it (wall seconds)
SILENT_PLANNER_WAIT_S = 0.05


@dataclasses.dataclass(frozen=True)
class Decision:
    """One planner action, stamped with the due time it was made for."""

    stamp_s: float
    action: int
    info: Any = None   # the planner information (dict or object: tree_queries, root_values, belief, ...)


@dataclasses.dataclass(frozen=True)
class VisionObservation:
    """What the vision saw in the camera frame stamped ``stamp_s`` (see ActionExecutor.observe_vision)."""

    stamp_s: float
    surface_type: Optional[int] = None
    target_cell: Optional[Tuple[int, int]] = None
    target_position_m: Optional[Tuple[float, float]] = None


class MissionClock:
    """Mission time = ROS time - origin, computed on integer nanoseconds (exact: a decision stamped with the ROS
    time of a due time maps back onto that due time). ``starts_at_first_tick``: the origin is the first stamp seen
    (a wall clock); otherwise it is 0 (a mission clock that starts at 0, as the emulated modes' /clock)."""

    def __init__(self, starts_at_first_tick: bool = False):
        self.starts_at_first_tick = starts_at_first_tick
        self.origin_ns: Optional[int] = None if starts_at_first_tick else 0

    @property
    def started(self) -> bool:
        return self.origin_ns is not None

    def start(self, stamp_ns: int) -> None:
        """Fix the origin at the first tick's stamp (a no-op once started, and for a clock that starts at 0)."""
        if self.origin_ns is None:
            self.origin_ns = int(stamp_ns)

    def mission_s(self, stamp_ns: int) -> float:
        """The mission time of a ROS stamp (negative before the origin; 0 for any stamp while not started)."""
        origin = self.origin_ns if self.origin_ns is not None else int(stamp_ns)
        return (int(stamp_ns) - origin) * 1e-9

    def ros_ns(self, mission_s: float) -> int:
        """The ROS stamp (nanoseconds) of a mission time; needs the origin."""
        if self.origin_ns is None:
            raise RuntimeError("the mission clock has not started")
        return self.origin_ns + int(round(mission_s * 1e9))


@dataclasses.dataclass(frozen=True)
class LoopSettings:
    """The schedule's settings; the field names are the navigation node's parameter names."""

    planning_period_s: float = 10.0
    first_decision_s: float = 0.0
    planner_wait_s: float = 5.0          # wall seconds a due decision is waited for (ROS; 0 in real mode)
    first_planner_wait_s: float = 60.0   # the same for the first decision (the planner may still be starting)
    planner_timeout_periods: float = 3.0
    failsafe_hover_s: float = 5.0
    vision_rate_hz: float = 0.0          # camera frames per second of mission time; 0: do not wait for frames
    vision_wait_s: float = 5.0
    first_vision_wait_s: float = 60.0

    def __post_init__(self):
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise MissionSetupError("%s must be a finite number, got %r" % (field.name, value))
        positive = ("planning_period_s", "planner_timeout_periods", "vision_wait_s", "first_vision_wait_s")
        for name in positive:
            if not getattr(self, name) > 0:
                raise MissionSetupError("%s must be > 0, got %r" % (name, getattr(self, name)))
        # 0: never hold a tick for a decision (the real mode: on the wall clock the world does not wait)
        for name in ("first_decision_s", "failsafe_hover_s", "vision_rate_hz", "planner_wait_s",
                     "first_planner_wait_s"):
            if getattr(self, name) < 0:
                raise MissionSetupError("%s must be >= 0, got %r" % (name, getattr(self, name)))

    @classmethod
    def from_lookup(cls, get: Callable[[str, Any], Any]) -> "LoopSettings":
        """The settings from a parameter lookup ``get(name, default)`` (e.g. the node's private parameters)."""
        values = {}
        for field in dataclasses.fields(cls):
            raw = get(field.name, field.default)
            try:
                values[field.name] = float(raw)
            except (TypeError, ValueError):
                raise MissionSetupError("%s must be a number, got %r" % (field.name, raw)) from None
        return cls(**values)


class PolicyDecisions:
    """A decision source that calls a policy in-line at each due time (the headless harness): the policy first
    observes what followed its previous action, then acts. A policy with ``observe_report`` gets everything the
    navigation reported after the previous tick (``report()``, e.g. :meth:`MissionLoop.report`); any other gets
    the flight state (``observe``)."""

    def __init__(self, policy: Any, timer: Callable[[], float] = time.perf_counter,
                 report: Optional[Callable[[], Any]] = None):
        self.policy = policy
        self.timer = timer
        self.report = report
        self._observe_report = getattr(policy, "observe_report", None) if report is not None else None
        self.last_action: Optional[int] = None
        self.planner_s = 0.0   # wall seconds spent in the policy
        policy.reset()

    def take(self, now_s: float, due: bool, observed_state: int, wait_s: float) -> Sequence[Decision]:
        if not due:
            return ()
        start = self.timer()
        if self.last_action is not None:
            if self._observe_report is not None:
                self._observe_report(self.last_action, self.report())
            else:
                self.policy.observe(self.last_action, observed_state)
        action, info = self.policy.act()
        self.planner_s += self.timer() - start
        self.last_action = int(action)
        return (Decision(now_s, self.last_action, info),)


class MissionLoop:
    """The mission schedule around an :class:`~uav4pe_navigation.executor.ActionExecutor`; see the module
    docstring.

    Decision sources have ``take(now_s, due, observed_state, wait_s) -> [Decision]``: the decisions to apply at
    this tick, in order; when ``due``, the one stamped ``now_s`` among them if it came (a source may wait up to
    ``wait_s`` wall seconds for it). Vision sources have ``take(now_s, frame_s, wait_s) -> [VisionObservation]``:
    with ``frame_s`` the results of that frame (and later ones; a source may wait up to ``wait_s`` for them, and
    returns None when they did not come), with ``frame_s`` None whatever arrived.
    """

    def __init__(self, executor, recorder, max_run_time_s: float, settings: LoopSettings = LoopSettings(),
                 max_decisions: Optional[int] = None, warn: Optional[Callable[[str], None]] = None,
                 timer: Callable[[], float] = time.perf_counter, clock: Optional[MissionClock] = None):
        if not (max_run_time_s > 0 and math.isfinite(max_run_time_s)):
            raise MissionSetupError("max run time must be a positive number of seconds, got %r" % (max_run_time_s,))
        self.executor = executor
        self.recorder = recorder
        self.last_decision: Optional[Decision] = None
        self.settings = settings
        self.max_run_time_s = float(max_run_time_s)
        self.warn = warn or logging.getLogger(__name__).warning
        self.timer = timer
        self.clock = clock if clock is not None else MissionClock()
        self.ticks = Periodic.from_rate(executor.config.loop_rate_hz, what="the navigation loop rate")
        self.decision_times = Periodic(settings.planning_period_s, settings.first_decision_s, limit=max_decisions,
                                       what="planning_period_s")
        if not self.decision_times.is_whole_multiple_of(self.ticks):
            raise MissionSetupError("planning_period_s (%g s) and first_decision_s (%g s) must be whole numbers of "
                                    "navigation ticks (%g s)" % (settings.planning_period_s,
                                                                 settings.first_decision_s, self.ticks.period_s))
        self._end_index = self.ticks.next_index(self.max_run_time_s)
        vision_paced = settings.vision_rate_hz > 0 and executor.config.target_detection == "vision"
        self.frames: Optional[Periodic] = (Periodic.from_rate(settings.vision_rate_hz, what="vision_rate_hz")
                                           if vision_paced else None)
        self.watchdog = PlannerWatchdog(settings.planning_period_s, settings.planner_timeout_periods,
                                        settings.failsafe_hover_s, start_s=settings.first_decision_s)
        self.decisions = 0              # decisions applied
        self.planner_lost_at_s: Optional[float] = None
        self.vision_ticks = 0           # ticks that applied vision results
        self._last_frame: Optional[int] = None
        self._reported: Optional[Tuple[Any, float]] = None   # (vehicle state, time) of the last tick
        self.navigation_s = 0.0         # wall seconds spent in the executor

    # --- what the harnesses read ----------------------------------------------------------------------------
    def tick_time(self, stamp_s: float) -> float:
        """The tick time of a mission time: tick index x tick period, as the headless simulator computes it."""
        return self.ticks.snap(stamp_s)

    def tick_time_of_stamp(self, stamp_ns: int) -> float:
        """The tick time of a ROS stamp (nanoseconds): the mission clock starts at the first one, if it starts at
        the first tick, and the mission time is put on the tick grid."""
        self.clock.start(stamp_ns)
        return self.ticks.snap(self.clock.mission_s(stamp_ns))

    def tick_time_of(self, index: int) -> float:
        """The time of navigation tick ``index`` (ticks counted from 0 at mission time 0)."""
        return self.ticks.time_of(index)

    def decision_due(self, now_s: float) -> bool:
        return self.decision_times.due(now_s)

    def planner_done(self, now_s: float) -> bool:
        """The planner's last due time (its n_steps-th) has come: its last action stands, no failsafe."""
        limit = self.decision_times.limit
        latest = self.decision_times.latest_index(now_s)
        return limit is not None and latest is not None and latest >= limit - 1

    @property
    def emergency_reason(self) -> str:
        """Why the navigation acts on its own now: "battery" (emergency landing), "planner silent" (the
        failsafe), or "" (the planner is in charge)."""
        if self.executor.battery_emergency:
            return "battery"
        return "planner silent" if self.watchdog.active else ""

    # --- one tick ---------------------------------------------------------------------------------------------
    def tick(self, now_s: float, state, decisions, vision=None) -> Optional[str]:
        """One navigation tick at ``now_s`` (a tick time) with the vehicle's ``state``; the end reason when the
        mission is over (the tick then does nothing more), else None."""
        executor = self.executor
        self.recorder.sample(state.position_enu_m, state.battery_fraction, now_s)
        if executor.mission_complete:
            return EXPLORED_AND_LANDED
        if self.ticks.nearest_index(now_s) >= self._end_index:
            return MAX_RUN_TIME
        due = self.decision_due(now_s)
        wait_s = (SILENT_PLANNER_WAIT_S if self.watchdog.active else
                  self.settings.first_planner_wait_s if self.decisions == 0 else self.settings.planner_wait_s)
        for decision in decisions.take(now_s, due, executor.flight_state, wait_s):
            self.apply_decision(now_s, decision)
        if self._planner_lost(now_s):
            return PLANNER_LOST
        self._watch(now_s)
        if vision is not None:
            self._apply_vision(now_s, vision)
        start = self.timer()
        executor.update(now_s, state)
        self.navigation_s += self.timer() - start
        self._reported = (state, now_s)
        return None

    def report(self) -> NavigationReport:
        """What the navigation reported after the last tick (the ROS node publishes the same as MissionState):
        flight state, battery, explored fraction, surface under the UAV, target found and mission time."""
        if self._reported is None:
            raise RuntimeError("no navigation tick has run yet")
        state, now_s = self._reported
        executor = self.executor
        return NavigationReport(flight_state=executor.flight_state, battery_fraction=state.battery_fraction,
                                explored_fraction=executor.exploration.fraction,
                                target_found=executor.exploration.target_found, mission_time_s=now_s,
                                surface_type=int(Surface.UNKNOWN) if executor.surface_type is None
                                else executor.surface_type)

    def apply_decision(self, now_s: float, decision: Decision) -> None:
        self.last_decision = decision   # what the views show: the current action and the belief behind it
        action = int(decision.action)
        self.recorder.decision(now_s, action, decision.info, self.executor.flight_state)
        self.executor.command(action, now_s)
        self.watchdog.on_command(now_s)
        self.decisions += 1

    def _planner_lost(self, now_s: float) -> bool:
        """The planner has been silent for the watchdog's timeout while decisions are still expected, and the UAV
        is on the ground (landed by the failsafe, or never airborne): nothing more can happen in this mission."""
        watchdog, executor = self.watchdog, self.executor
        silent_s = now_s - watchdog.last_command_s
        if self.planner_done(now_s) or silent_s <= watchdog.timeout_s:
            return False
        if executor.flight_state != FlightState.LANDED or not executor.landed or executor.battery_emergency:
            return False
        self.planner_lost_at_s = (watchdog.tripped_at_s if watchdog.tripped_at_s is not None
                                  else watchdog.last_command_s + watchdog.timeout_s)
        self.warn("navigation: the planner has been silent since %.1f s and the UAV is landed: ending the mission"
                  % watchdog.last_command_s)
        self.recorder.log.add(now_s, "planner_lost", silent_since_s=round(watchdog.last_command_s, 3),
                              found_at_s=round(self.planner_lost_at_s, 3))
        return True

    def _watch(self, now_s: float) -> None:
        if self.planner_done(now_s):
            return
        failsafe = self.watchdog.check(now_s, airborne=self.executor.flight_state != FlightState.LANDED)
        if failsafe is None:
            return
        self.warn("navigation: no planner action for %.0f s: failsafe %s"
                  % (now_s - self.watchdog.last_command_s, action_label(int(failsafe))))
        self.recorder.log.add(now_s, "planner_failsafe", action=int(failsafe))
        self.executor.command(int(failsafe), now_s)

    def _apply_vision(self, now_s: float, vision) -> None:
        if self.frames is None:
            seen = vision.take(now_s, None, None)
        else:
            index = self.frames.latest_index(now_s)
            if index is None or index == self._last_frame:
                return   # no new camera frame at this tick
            self._last_frame = index
            frame_s = self.frames.time_of(index)
            limit = self.settings.first_vision_wait_s if self.vision_ticks == 0 else self.settings.vision_wait_s
            seen = vision.take(now_s, frame_s, limit)
            if seen is None:
                self.warn("navigation: no vision result for the camera frame at %.2f s within %.1f s; carrying on "
                          "without waiting for vision" % (frame_s, limit))
                self.recorder.log.add(now_s, "vision_wait_timeout", frame_s=round(frame_s, 3))
                self.frames = None
                seen = vision.take(now_s, None, None)
        applied = False
        for observation in seen or ():
            self.executor.observe_vision(now_s, observation.surface_type, observation.target_cell,
                                         observation.target_position_m)
            applied = True
        if applied:
            self.vision_ticks += 1

    # --- the end ----------------------------------------------------------------------------------------------
    def finish(self, now_s: float, reason: str, flight_time_s: float,
               timing: Optional[Dict[str, float]] = None):
        """The mission result (``MissionResult``); at the maximum run time the mission time is the run time."""
        end_s = self.max_run_time_s if reason == MAX_RUN_TIME else now_s
        return self.recorder.finish(end_s, reason, self.executor, flight_time_s, timing,
                                    planner_lost_at_s=self.planner_lost_at_s if reason == PLANNER_LOST else None)
