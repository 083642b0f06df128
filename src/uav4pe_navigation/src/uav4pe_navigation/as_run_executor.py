"""The 2022 navigation node's execution, as it ran (``execution: as_run`` in the navigation settings).

The published execution (:class:`uav4pe_navigation.executor.ActionExecutor`) does what the paper describes: a new
command takes over at once. The 2022 node (original-framework.md 2.5 and 9) did something else, and the 2022 logs
show it; :class:`AsRunExecutor` reproduces it so that a replay of a 2022 run's commands (``uav4pe_experiments
.replay``) gives the 2022 run again. Each difference below names the log pattern it explains (counts over the 2022
simulation logs):

1. **Two threads.** Commands were handled one after another by the command subscriber's thread, and a command
   that flies (Land, Stay on ground while airborne, Inspect, and the take-off of a Hover or Inspect from the
   ground) blocked the ones behind it until its flight goals had finished ("received:" lines appear only after
   "Landed." of the previous Land). Explore only raised a flag; a 5 Hz timer thread did the exploring, one move per
   timer call, and a call started at once after a long one.
2. **One goal slot shared by both threads (spar's action client).** A new goal replaced the running one, and a
   thread waiting for "its" goal waited for whatever goal was current. Inspect cancelled the move in progress and
   at once sent its descent; the explore thread then saw the descent succeed and logged the move as reached,
   marking its cell explored although the UAV stopped half-way and descended ("received: Inspect" followed by
   "Reached cell", 3331 times, against 9 "Skipping command"). Hover, Stay on ground and Land cancelled and wrote a
   log line first, so the explore thread saw the abort ("Skipping command. Spar state: 4.", 936, 682 and 912
   times; glued "Going to a safe zone... explore_state, Skipping command").
3. **The flight goals of spar** (the QUTAS flight action server, 20 Hz): a straight line from the pose when the
   goal arrives to the goal at the goal's speed, success once the line is done and the UAV within 0.25 m (3-D);
   spar's timer calls come every 50 ms on their own schedule, each taken at its own time in the emulator tick it
   falls in, and the next goal, sent in reply to a success, leaves when spar reported it (a cell that reaching it
   does not change is commanded 8, 9 and 10 times in a row as often as in 2022; calls rounded to the emulator's
   ticks made it 9 and 10 times far more often, and the take-off after a landing crossed the first cell's borders
   in another order: see ``SPAR_PHASE_S``);
   a cancel holds the current position, but only that of an active goal (actionlib passes a cancel to spar only
   then): a cancel after the goal finished leaves the setpoint where it ended, so a Hover after a take-off
   climbs on to the take-off height (the Explore after it commands its first cell 4 times, as a run's first
   Explore does: 449 of 485 such Explores) and a Hover after Inspect goes on down to 0.7 m; while spar does not
   see the UAV armed in OFFBOARD (1 Hz state messages) it aborts every goal. Take-off: set OFFBOARD, arm, wait
   3 s ("Takeoff in progress..."), climb at 1 m/s for the height difference, then hold until converged.
4. **Land flew to the safe landing position**, the map origin (cell [8, 8]), whatever the nearest safe cell,
   descended with a goal to the ground and disarmed as soon as that goal converged, 0.25 m up ("Going to a safe
   zone... ", "Landing...", "Request arm_disarm Result: False.", "Landed.").
5. **Stay on ground** only checked the altitude when low ("Check if landed", then "Landed." at once), else landed
   as Land. Hover and Inspect took off only when the recorded state was LANDED; a take-off already under way in
   the explore thread then ran a second one ("Take-off complete!" twice).
6. The planning cell is the cell under the measured position (``pose_cell: measured``), so a goal that converged
   0.25 m short leaves the UAV in the previous cell, and the same cell is commanded again ("Moving to un-explored
   cell: [7, 7]" four times in a row at the start of every conf0 run).

Not modelled: the battery emergency (the 2022 simulation's battery never drained; the safety monitor still counts
unsafe events), and what the node did after "Exploration Completed." and the landing that followed (the run ends
there, as the 2022 post-processing ended it).

Events: those of :class:`ActionExecutor` (``command``, ``moving_to_cell``, ``cell_reached``, ``takeoff_complete``,
``landed``, ``state``, ...) where the 2022 node wrote the matching log line, plus ``check_landed``,
``goal_skipped`` and ``takeoff_in_progress``. ``landed`` is emitted where the 2022 log says "Landed." (also for a
Stay on ground that found the UAV low).
"""
from __future__ import annotations

import math
from collections import deque
from typing import Callable, Deque, Dict, Iterator, Optional, Tuple

from uav4pe_environments.geometry import cell_to_world
from uav4pe_environments.maps import GridMap
from uav4pe_environments.vehicle import Vehicle, VehicleState
from uav4pe_environments.vocabulary import MODE_OFFBOARD, Action, FlightState, action_label

from uav4pe_navigation.config import NavigationConfig
from uav4pe_navigation.executor import ActionExecutor

LANDED, HOVERING, EXPLORING, INSPECTING, LANDING = (int(s) for s in FlightState)

ACTIVE, SUCCEEDED, ABORTED, PREEMPTED = "active", "succeeded", "aborted", "preempted"
SPAR_PERIOD_S = 1.0 / 20.0      # spar's update rate
MAV_STATE_PERIOD_S = 1.0        # the emulator's state messages, which spar reads to know it may fly
EXPLORE_TIMER_PERIOD_S = 0.2    # the 5 Hz explore timer
ACTION_TIMEOUT_S = 10.0         # every wait for a goal's result (actionsTimeout)
TAKEOFF_SLEEP_S = 3.0           # the sleep before "Takeoff in progress..."
# spar's 20 Hz timer ran on its own wall-clock schedule, not on the emulator's 50 Hz ticks: each spar call is taken
# at its own time (this phase after the emulator's first tick, then every 50 ms), within the emulator tick it falls
# in: it sees the pose of that tick's start (the last pose message) and its setpoint drives the next emulator step
# (uavasr integrates with the last setpoint received). Calls rounded to the emulator's ticks instead (40 and 60 ms
# apart, each up to 20 ms late) left every move's setpoint line up to 10 ms behind; a cell that reaching it does not
# change was then commanded 9 or 10 times in a row far more often than in 2022 (whole archive, log order: 2022 8,
# 9 and 10 times 59,888, 23,872 and 2,759 times; those calls rounded 47,608, 32,804 and 5,882).
SPAR_PHASE_S = 0.010
# From spar reporting a goal done (or a command arriving) to the next goal starting in spar: the action messages
# and the log lines written between two moves ("Reached cell", the 16 map lines, "Moving to un-explored cell",
# "Explored:"). Fitted with the spar calls above on the 48 conf0 runs (always Explore), at every command within one
# cell in log order / on the grid, and how often a cell was commanded 9 times in a row (2022 28 %): 5 ms 46 / 41
# (66 %), 7 ms 39 / 26 (49 %), 8 ms 44 / 43 (31 %), 9 ms 44 / 40 (27 %), 10 ms 36 / 14 (24 %).
GOAL_LATENCY_S = 0.008


class _Goal:
    __slots__ = ("kind", "end", "duration", "start_time", "start", "status")

    def __init__(self, kind: str, end: Tuple[float, float, float]):
        self.kind = kind  # "goto" or "takeoff"
        self.end = end
        self.duration = 0.0
        self.start_time = 0.0
        self.start = end
        self.status = ACTIVE


class SparModel:
    """The QUTAS spar flight action server as the 2022 node used it (one goal at a time, original-framework.md 5)."""

    def __init__(self, velocity_m_s: float, radius_m: float, tick_s: float = 0.02, phase_s: float = SPAR_PHASE_S):
        self.velocity = velocity_m_s
        self.radius = radius_m
        self.tick_s = tick_s        # the caller's tick (the emulator's), in which each spar call is taken
        self.goal: Optional[_Goal] = None
        self.succeeded_at = -1.0    # the spar call that last made a goal succeed
        self._latency_draw: Optional[Callable[[], float]] = None
        self.running = False
        self.output: Optional[Tuple[str, float, float, float]] = None
        self._mav_ok = False
        self._next_mav_state = 0.0
        self._next_update = float(phase_s)

    def send(self, goal: _Goal, now: float, vs: VehicleState) -> _Goal:
        if self.goal is not None and self.goal.status == ACTIVE:
            self.goal.status = PREEMPTED
        self.goal = goal
        if not self.running:
            self._stop(vs)
            goal.status = ABORTED  # "Rejecting goal: aircraft not ready for offboard control"
            return goal
        # a goal sent in reply to a success (the explore thread's next move, the landing's next goal) left when
        # spar reported the success, inside this tick; any other goal when the tick began
        base = self.succeeded_at if self.succeeded_at >= now - 1e-9 else now
        latency = GOAL_LATENCY_S if self._latency_draw is None else float(self._latency_draw())
        if not latency >= 0.0:
            raise ValueError("a goal's latency must be >= 0 s, got %r" % (latency,))
        goal.start_time = base + latency
        goal.start = vs.position_enu_m
        dx, dy, dz = (goal.end[i] - goal.start[i] for i in range(3))
        if goal.kind == "takeoff":
            goal.end = (goal.start[0], goal.start[1], goal.end[2])
            goal.duration = abs(dz) / self.velocity
        else:
            goal.duration = max(math.hypot(dx, dy), abs(dz)) / self.velocity
        return goal

    def set_phase(self, phase_s: float) -> None:
        """When spar's first timer call comes (then every 50 ms): its phase against the emulator's ticks, which the
        2022 runs do not record (``experiments replay --members`` draws it). Only before the first call."""
        if not 0.0 <= phase_s < SPAR_PERIOD_S:
            raise ValueError("spar's phase must be in [0, %g) s, got %r" % (SPAR_PERIOD_S, phase_s))
        self._next_update = float(phase_s)

    def draw_latencies(self, draw: Optional[Callable[[], float]]) -> None:
        """Each goal's latency from ``draw()`` instead of ``GOAL_LATENCY_S`` (None: back to it): the 2022 node's
        wall-clock delays varied from goal to goal, which its logs do not record (``experiments replay --members``
        draws them)."""
        self._latency_draw = draw

    def cancel(self, vs: VehicleState) -> None:
        """A client's cancel: actionlib calls spar's preempt callback only for an active goal, so a cancel after the
        goal has finished changes nothing and the setpoint stays where that goal ended."""
        if self.goal is not None and self.goal.status == ACTIVE:
            self._stop(vs)
            self.goal.status = ABORTED

    def _stop(self, vs: VehicleState) -> None:
        x, y, z = vs.position_enu_m
        self.output = ("pos", x, y, z)

    def update(self, now: float, vs: VehicleState) -> None:
        """spar's timer (20 Hz, each call at its own time, taken in the caller's tick [now, now + tick) it falls in,
        with that tick's state): start when armed in OFFBOARD, move the setpoint along the active goal's line,
        succeed when the line is done and the UAV within the radius, stop (and abort the goal) when the UAV is no
        longer armed in OFFBOARD."""
        if now + 1e-9 >= self._next_mav_state:
            self._next_mav_state += MAV_STATE_PERIOD_S
            self._mav_ok = vs.armed and vs.mode == MODE_OFFBOARD
        if now + self.tick_s - 1e-9 <= self._next_update:
            return  # the next call falls in a later tick
        now = max(now, self._next_update)
        self._next_update += SPAR_PERIOD_S
        if not self.running and self._mav_ok:
            self.running = True
        goal = self.goal
        if goal is not None and goal.status == ACTIVE:
            elapsed = now - goal.start_time
            alpha = max(0.0, min(1.0, elapsed / goal.duration)) if goal.duration > 0 else float(elapsed >= 0)
            sx, sy, sz = goal.start
            ex, ey, ez = goal.end
            if goal.kind == "takeoff":
                self.output = ("vel", 0.0, 0.0, self.velocity) if alpha < 1.0 else ("pos", ex, ey, ez)
            else:
                self.output = ("pos", sx + alpha * (ex - sx), sy + alpha * (ey - sy), sz + alpha * (ez - sz))
            if alpha >= 1.0:
                px, py, pz = vs.position_enu_m
                if math.sqrt((px - ex) ** 2 + (py - ey) ** 2 + (pz - ez) ** 2) <= self.radius:
                    goal.status = SUCCEEDED
                    self.succeeded_at = now
        if self.running and not self._mav_ok:
            self._stop(vs)  # "Disarm detected!": the server stops until the UAV is armed in OFFBOARD again
            if goal is not None and goal.status == ACTIVE:
                goal.status = ABORTED
            self.running = False
        elif not self.running:
            self._stop(vs)


class AsRunExecutor(ActionExecutor):
    """The 2022 node's execution (see the module docstring); same public interface as :class:`ActionExecutor`."""

    def __init__(self, grid_map: GridMap, vehicle: Vehicle, config: NavigationConfig = NavigationConfig(),
                 emit: Optional[Callable[[Dict], None]] = None):
        super().__init__(grid_map, vehicle, config, emit)
        fg = config.flight_goals
        self.spar = SparModel(fg.velocity_horizontal_m_s, fg.position_radius_m, 1.0 / config.loop_rate_hz)
        self._queue: Deque[int] = deque()
        self._command_task: Optional[Iterator[None]] = None
        self._explore_task: Optional[Iterator[None]] = None
        self._exploring = False
        self._timer_last = 0.0      # rospy.Rate's last_time of the explore timer
        self._timer_idle_since = 0.0
        self._safe_landing_xy = cell_to_world(*grid_map.start_cell, cell_size_m=grid_map.cell_size_m,
                                              origin_cell=grid_map.start_cell)

    # --- public API -----------------------------------------------------------------------------------------
    def command(self, action: int, now_s: float) -> None:
        """A planner action arrived: it waits for the command thread (handled in arrival order)."""
        self._queue.append(self._receive(action, now_s))

    def update(self, now_s: float, vehicle_state: VehicleState) -> None:
        self._now = now_s
        self._vs = vehicle_state
        self._monitor(vehicle_state)
        self.spar.update(now_s, vehicle_state)
        self._step_command_thread()
        self._step_explore_thread()
        self._setpoint = self.spar.output
        self._stream_setpoint()

    def next_step_s(self) -> Optional[float]:
        """The earliest time of the next explore step, as far as the state tells it: the end of the running goal's
        line (its "Reached cell" or "Skipping command" line can come no earlier), else the explore timer's next
        call while exploring (a "Moving to" line); None when neither is pending. ``experiments replay`` uses it to
        release a command just before a step rather than just after it."""
        goal = self.spar.goal
        if self._explore_task is not None and goal is not None and goal.status == ACTIVE:
            return goal.start_time + goal.duration
        if self._explore_task is None and self._exploring:
            return self._timer_last + EXPLORE_TIMER_PERIOD_S
        return None

    # --- the two threads ------------------------------------------------------------------------------------
    def _step_command_thread(self) -> None:
        while True:
            if self._command_task is None:
                if not self._queue:
                    return
                action = self._queue.popleft()
                self._emit("command_started", action=action, name=action_label(action))
                self._command_task = self._handle(action)
            try:
                next(self._command_task)
                return
            except StopIteration:
                self._command_task = None

    def _step_explore_thread(self) -> None:
        for _ in range(2):  # a call that ended this tick is followed at once by the next (the timer is late)
            if self._explore_task is None:
                if self._now + 1e-9 < self._timer_last + EXPLORE_TIMER_PERIOD_S:
                    return
                # rospy.Rate.sleep: the schedule moves one period on, or to now if it fell two periods behind
                self._timer_last += EXPLORE_TIMER_PERIOD_S
                if self._timer_idle_since - self._timer_last > 2 * EXPLORE_TIMER_PERIOD_S:
                    self._timer_last = self._timer_idle_since
                if not self._exploring:
                    self._timer_idle_since = self._now
                    return
                self._explore_task = self._explore_call()
            try:
                next(self._explore_task)
                return
            except StopIteration:
                self._explore_task = None
                self._timer_idle_since = self._now

    # --- commands (the subscriber callback) -----------------------------------------------------------------
    def _handle(self, action: int) -> Iterator[None]:
        if action == Action.EXPLORE:
            self._exploring = True
            return
        if action == Action.STAY_ON_GROUND:
            self._cancel()
            self._emit("check_landed")
            if self._vs.position_enu_m[2] < self.config.altitudes.landed_below_m:
                self._set_state(LANDED)
                self._emit("landed", cell=list(self._cell_of(*self._vs.position_enu_m[:2])),
                           reason="stay_on_ground_check")
            else:
                yield  # the log line written before landing lets the explore thread see the abort
                yield from self._land_2022("stay_on_ground")
        elif action == Action.HOVER:
            if self.flight_state == LANDED:
                yield from self._takeoff_2022()
            self._cancel()
            self._set_state(HOVERING)
        elif action == Action.INSPECT:
            if self.flight_state == LANDED:
                yield from self._takeoff_2022()
            self._cancel()
            self._set_state(INSPECTING)
            x, y, _ = self._vs.position_enu_m
            self._send("goto", (x, y, self.config.altitudes.inspect_m))  # no pause: the explore thread waits on
            yield from self._wait()                                          # this goal instead of its move
        elif action == Action.LAND:
            yield from self._land_2022("land")

    def _cancel(self) -> None:
        """Cancel the current goal (three times, to no further effect) and stop exploring."""
        self.spar.cancel(self._vs)
        self._exploring = False

    def _send(self, kind: str, end: Tuple[float, float, float]) -> _Goal:
        return self.spar.send(_Goal(kind, end), self._now, self._vs)

    def _wait(self, timeout_s: float = ACTION_TIMEOUT_S) -> Iterator[None]:
        """``wait_for_result``: until the current goal (whichever it is by then) is done, or the timeout."""
        start = self._now
        while True:
            goal = self.spar.goal
            if goal is None or goal.status != ACTIVE or self._now - start >= timeout_s - 1e-9:
                return
            yield

    def _sleep(self, duration_s: float) -> Iterator[None]:
        end = self._now + duration_s
        while self._now < end - 1e-9:
            yield

    def _takeoff_2022(self) -> Iterator[None]:
        self.vehicle.request_mode(MODE_OFFBOARD)
        self.vehicle.request_arm(True)
        self._emit("takeoff_started")
        yield from self._sleep(TAKEOFF_SLEEP_S)
        self._emit("takeoff_in_progress")
        self._send("takeoff", (0.0, 0.0, self.config.altitudes.explore_m))
        yield from self._wait()
        if self.spar.goal is not None and self.spar.goal.status == SUCCEEDED:
            self.takeoffs += 1
            self._emit("takeoff_complete", takeoffs=self.takeoffs)
            self._set_state(HOVERING)

    def _land_2022(self, reason: str) -> Iterator[None]:
        self._cancel()
        self._set_state(LANDING)
        yield  # "Going to a safe zone... ": the abort reaches the explore thread before the next goal
        sx, sy = self._safe_landing_xy
        self._emit("going_to_safe_cell", cell=list(self.grid_map.start_cell), reason=reason)
        self._send("goto", (sx, sy, self.config.altitudes.explore_m))
        yield from self._wait()
        yield from self._wait()
        self._emit("landing", cell=list(self.grid_map.start_cell))
        self._send("goto", (sx, sy, 0.0))
        yield from self._wait()
        yield from self._wait()
        self.vehicle.request_arm(False)
        self._set_state(LANDED)
        self._last_goal_cell = self.grid_map.start_cell
        self._emit("landed", cell=list(self._cell_of(*self._vs.position_enu_m[:2])), reason=reason)

    # --- exploring (the 5 Hz timer callback) ----------------------------------------------------------------
    def _explore_call(self) -> Iterator[None]:
        if self.exploration.complete:
            self._emit("exploration_completed")
            if self.flight_state != LANDED:
                yield from self._land_2022("exploration_completed")
            return  # (the 2022 node went on to command one more move; the run ends here, see the docstring)
        if self.flight_state == LANDED:
            yield from self._takeoff_2022()
        self._set_state(EXPLORING)
        here = self._pose_cell()
        target = self.strategy.next_cell(self.exploration, here)
        self._emit("moving_to_cell", cell=list(target), explored_pct=round(100.0 * self.exploration.fraction, 2))
        x, y = self._centre_of(target)
        self._send("goto", (x, y, self.config.altitudes.explore_m))
        yield from self._wait()
        goal = self.spar.goal
        if goal.status == SUCCEEDED:  # (whichever goal was current by then: see the module docstring, 2)
            self._cell_reached(target, x, y)
        elif goal.status in (ABORTED, PREEMPTED):
            self._emit("goal_skipped", cell=list(target), status=goal.status)


def make_executor(grid_map: GridMap, vehicle: Vehicle, config: NavigationConfig = NavigationConfig(),
                  emit: Optional[Callable[[Dict], None]] = None) -> ActionExecutor:
    """The executor the settings ask for: ``execution: published`` (the default) or ``as_run`` (2022)."""
    cls = AsRunExecutor if config.execution == "as_run" else ActionExecutor
    return cls(grid_map, vehicle, config, emit=emit)
