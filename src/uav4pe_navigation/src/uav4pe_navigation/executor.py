"""Action execution: the planner's five actions turned into flight goals, plus the safety monitor and the battery
emergency. ROS-free and non-blocking: call :meth:`ActionExecutor.command` when an action arrives and
:meth:`ActionExecutor.update` from the navigation loop (5 Hz); every call returns at once.

Actions (paper section 3.1.3, original-framework.md 2.5):

* 0 Stay on ground: land first if airborne (as Land); landed and disarmed, the battery may charge.
* 1 Hover: take off to the exploring altitude if landed, else hold the current position (altitude unchanged).
* 2 Explore: take off if landed, then fly cell by cell along the exploration strategy at the exploring altitude
  until the next command; each cell whose goal converges and that was unexplored or the target becomes explored
  (reaching the target cell finds the target). With the map fully explored the UAV lands.
* 3 Inspect: take off if landed, then descend to the inspecting altitude over the current position.
* 4 Land: fly at the exploring altitude to the closest reachable safe cell, align over its centre, descend, and
  wait for the touchdown disarm.

Flight goals follow the original's spar flight actions: a straight-line setpoint from the start position at the
horizontal / vertical speed, success when the line is done and the UAV is within the convergence radius, a
per-goal timeout. Take-off: arm in OFFBOARD (refusals are retried), wait ``takeoff_delay_s``, climb at the vertical
speed, hold until converged. Flight states reported (the planner's observation): 0 LANDED, 1 HOVERING,
2 EXPLORING, 3 INSPECTING, 4 LANDING.

Battery: at or below the landing reserve while armed the executor aborts the current action and lands on the
nearest safe cell (an emergency landing; commands arriving meanwhile are deferred until it ends). The reserve is
what the flight to the nearest safe cell and the descent need (:mod:`uav4pe_navigation.reserve`), never less than
``critical_fraction``. Take-off is refused (the UAV stays landed, charging) until the battery is above
``resume_fraction``.

Safety monitor: counts an unsafe event when the UAV is over a boundary cell or outside the grid (also when it
crossed one between two ticks: the segment between the two measured positions is checked), or touches down anywhere
but a safe cell. Flight never cuts across an X cell: a goal whose straight line is not clear of X cells is flown as a
shortest path of allowed one-cell moves from the cell the UAV is actually in (:meth:`ActionExecutor._safe_goto`).
Every decision is reported to the ``emit`` callable as one event dict.

Not thread-safe by itself: a ROS node that calls :meth:`command` from a subscriber thread and :meth:`update` from
a timer must hold one lock around both (each call is short, so the lock is never held long).
"""
from __future__ import annotations

import math
import numbers
from typing import Callable, Dict, Generator, Iterator, List, Optional, Tuple

import numpy as np

from uav4pe_environments.geometry import cell_to_world, world_to_cell
from uav4pe_environments.maps import BOUNDARY, DANGEROUS, SAFE, GridMap
from uav4pe_environments.vehicle import Vehicle, VehicleState
from uav4pe_environments.vocabulary import FLIGHT_STATE_LABELS, MODE_OFFBOARD, Action, FlightState, action_label

from uav4pe_navigation.config import NavigationConfig
from uav4pe_navigation.reserve import LandingReserve
from uav4pe_navigation.strategy import ExplorationMap, make_strategy, nearest_safe_path, shortest_path

Task = Generator[None, None, object]
REQUEST_PERIOD_S = 1.0  # how often an unanswered arm / OFFBOARD request is repeated during a take-off attempt
LEAD_FRACTION = 0.5  # a setpoint held for one tick aims at the flight line's point at mid-tick


class ActionExecutor:
    """Executes planner actions on a :class:`Vehicle`; see the module docstring."""

    def __init__(self, grid_map: GridMap, vehicle: Vehicle, config: NavigationConfig = NavigationConfig(),
                 emit: Optional[Callable[[Dict], None]] = None):
        self.grid_map = grid_map
        self.vehicle = vehicle
        self.config = config
        self.exploration = ExplorationMap(grid_map)
        self.exploration.find_target_on_reach = config.target_detection == "position"
        self.strategy = make_strategy(config.strategy)
        self.landing_reserve = LandingReserve(grid_map, config)
        self._emit_fn = emit
        self._cell_size = grid_map.cell_size_m
        self._origin = grid_map.start_cell
        self._safe_mask = grid_map.cells == SAFE
        # With X cells only on the outer frame the area is a rectangle: every straight line inside it is clear.
        self._rectangular_area = not (grid_map.cells[1:-1, 1:-1] == BOUNDARY).any()
        self.flight_state = int(FlightState.LANDED)
        self.current_action: Optional[int] = None
        self._task: Optional[Task] = None
        self._task_action: Optional[int] = None
        self._now = 0.0
        self._vs: Optional[VehicleState] = None
        self._setpoint: Optional[Tuple[str, float, float, float]] = None
        self._setpoint_lead_s = LEAD_FRACTION / config.loop_rate_hz
        self._last_goal_cell = grid_map.start_cell
        self._was_armed = False
        self._outside = False
        self._last_xy: Optional[Tuple[float, float]] = None
        self._emergency = False
        self._deferred: Optional[int] = None
        self.takeoff_locked = False
        self._takeoff_climbing = False
        # counters and times the metrics read
        self.takeoffs = 0
        self.takeoff_failures = 0
        self.takeoff_problems: Dict[str, int] = {}   # why take-off attempts failed (see _takeoff_problem)
        self.flight_commanded = False                # a Hover, Explore or Inspect arrived
        self.emergency_landings = 0
        self.unsafe_events = 0
        self.touchdowns: List[Tuple[float, Tuple[int, int], int]] = []
        self.target_found_time_s: Optional[float] = None
        self.target_found_cell: Optional[Tuple[int, int]] = None
        self.target_found_position_m: Optional[Tuple[float, float]] = None
        self.surface_type: Optional[int] = None  # last surface under the UAV seen by the camera (observe_vision)
        self.full_exploration_time_s: Optional[float] = None
        self.full_exploration_action_index: Optional[int] = None
        self.commands_received = 0

    # --- public API -----------------------------------------------------------------------------------------
    def command(self, action: int, now_s: float) -> None:
        """A planner action arrived; it takes over from the next :meth:`update` (the current one is dropped)."""
        action = self._receive(action, now_s)
        if self._emergency:
            self._deferred = action
            self._emit("command_deferred", action=action, reason="battery emergency landing in progress")
            return
        if action == self._task_action and self._task is not None:
            return  # the same action again: carry on (the original did not restart a running action)
        self._task = self._task_for(action)
        self._task_action = action

    def _receive(self, action: int, now_s: float) -> int:
        """Check, count and log an arriving command; returns it as an int."""
        if isinstance(action, numbers.Integral) and not isinstance(action, bool):
            action = int(action)
        name = action_label(action)  # (an error naming the actions for anything else)
        self._now = now_s
        self.commands_received += 1
        self.current_action = action
        self.flight_commanded = self.flight_commanded or action in (Action.HOVER, Action.EXPLORE, Action.INSPECT)
        self._emit("command", action=action, name=name)
        return action

    def update(self, now_s: float, vehicle_state: VehicleState) -> None:
        """One navigation tick: safety checks, then the current action's next step, then the setpoint."""
        self._now = now_s
        self._vs = vehicle_state
        self._monitor(vehicle_state)
        if self._task is not None:
            try:
                next(self._task)
            except StopIteration:
                self._task = None
                self._task_action = None
        self._stream_setpoint()

    def observe_vision(self, now_s: float, surface_type: Optional[int] = None,
                       target_cell: Optional[Tuple[int, int]] = None,
                       target_position_m: Optional[Tuple[float, float]] = None) -> None:
        """What the camera saw (uav4pe_vision): the surface type under the UAV (map codes: 0 safe, -3 dangerous,
        1 unknown) and, when the target marker was located, its map cell and ground position (ENU, metres).
        With ``target_detection: vision`` the first located target marker finds the target; with ``position``
        markers are only recorded by the caller, and reaching the target cell finds it."""
        if surface_type is not None:
            self.surface_type = int(surface_type)
        if target_cell is None or self.exploration.find_target_on_reach or self.exploration.target_found:
            return
        self._now = now_s
        self.exploration.target_found = True
        self.target_found_time_s = now_s
        self.target_found_cell = (int(target_cell[0]), int(target_cell[1]))
        if target_position_m is not None:
            self.target_found_position_m = (float(target_position_m[0]), float(target_position_m[1]))
        position = self.target_found_position_m if target_position_m is not None else None
        self._emit("target_found", cell=list(self.target_found_cell), source="vision",
                   position_m=None if position is None else [round(v, 3) for v in position])

    @property
    def battery_emergency(self) -> bool:
        """A battery emergency landing is in progress (planner commands are deferred until it ends)."""
        return self._emergency

    @property
    def landed(self) -> bool:
        vs = self._vs
        return vs is not None and not vs.armed and vs.position_enu_m[2] < self.config.altitudes.landed_below_m

    @property
    def mission_complete(self) -> bool:
        """The map is fully explored and the UAV is landed."""
        return self.exploration.complete and self.flight_state == FlightState.LANDED and self.landed

    # --- internals: events, state, setpoints ----------------------------------------------------------------
    def _emit(self, event: str, **fields) -> None:
        if self._emit_fn is not None:
            record = {"t": round(self._now, 3), "event": event}
            record.update(fields)
            self._emit_fn(record)

    def _set_state(self, state: int) -> None:
        state = int(state)
        if state != self.flight_state:
            self._emit("state", state=state, name=FLIGHT_STATE_LABELS[state],
                       previous=FLIGHT_STATE_LABELS[self.flight_state])
            self.flight_state = state

    def _stream_setpoint(self) -> None:
        sp = self._setpoint
        if sp is None or self._vs is None:
            return  # (streamed while disarmed too: PX4 accepts OFFBOARD only with setpoints already streaming)
        if sp[0] == "pos":
            self.vehicle.send_position_target(sp[1], sp[2], sp[3])
        else:
            self.vehicle.send_velocity_target(sp[1], sp[2], sp[3])

    def _cell_of(self, x: float, y: float) -> Tuple[int, int]:
        return world_to_cell(x, y, self._cell_size, self._origin)

    def _centre_of(self, cell: Tuple[int, int]) -> Tuple[float, float]:
        return cell_to_world(cell[0], cell[1], self._cell_size, self._origin)

    def _code_at(self, cell: Tuple[int, int]) -> int:
        rows, cols = self.grid_map.shape
        if not (0 <= cell[0] < rows and 0 <= cell[1] < cols):
            return BOUNDARY
        return int(self.grid_map.cells[cell])

    def _airborne(self) -> bool:
        vs = self._vs
        return vs.armed and vs.position_enu_m[2] >= self.config.altitudes.landed_below_m

    def _monitor(self, vs: VehicleState) -> None:
        x, y, z = vs.position_enu_m
        cell = self._cell_of(x, y)
        code = self._code_at(cell)
        outside = code == BOUNDARY
        if outside and not self._outside:
            self.unsafe_events += 1
            self._emit("unsafe", kind="outside_area", cell=list(cell))
        elif not outside and not self._outside and self._last_xy is not None:
            # Between two ticks the UAV moves up to a few centimetres: a crossing of an X corner that starts and
            # ends between them is seen on the straight segment joining the two positions.
            crossed = self._boundary_cell_on_segment(self._last_xy, (x, y))
            if crossed is not None:
                self.unsafe_events += 1
                self._emit("unsafe", kind="crossed_boundary", cell=list(crossed))
        self._outside = outside
        self._last_xy = (x, y)
        if self._was_armed and not vs.armed and z < self.config.altitudes.landed_below_m:
            self.touchdowns.append((self._now, cell, code))
            self._emit("touchdown", cell=list(cell), code=code)
            if code != SAFE:
                self.unsafe_events += 1
                self._emit("unsafe", kind="landed_on_dangerous_cell" if code == DANGEROUS else "landed_off_safe_cell",
                           cell=list(cell), code=code)
        self._was_armed = vs.armed
        safety = self.config.battery_safety
        battery = vs.battery_fraction
        reserve = safety.critical_fraction
        if vs.armed:
            under = self._flyable_cell_under() if outside else cell
            ux, uy = self._centre_of(under)
            reserve = self.landing_reserve.fraction(under, math.hypot(x - ux, y - uy), z)
        if battery <= reserve:
            if not self.takeoff_locked:
                self.takeoff_locked = True
                self._emit("takeoff_locked", battery=round(battery, 4))
            if vs.armed and not self._emergency:
                self._emergency = True
                self.emergency_landings += 1
                self._emit("emergency_landing", battery=round(battery, 4), reserve=round(reserve, 4))
                self._task = self._emergency_task()
                self._task_action = None
        elif self.takeoff_locked and battery > safety.resume_fraction:
            self.takeoff_locked = False
            self._emit("takeoff_unlocked", battery=round(battery, 4))

    # --- tasks (generators: each ``yield`` waits for the next tick) -----------------------------------------
    def _task_for(self, action: int) -> Task:
        return {Action.STAY_ON_GROUND: self._stay, Action.HOVER: self._hover, Action.EXPLORE: self._explore,
                Action.INSPECT: self._inspect, Action.LAND: self._land_action}[action]()

    def _emergency_task(self) -> Task:
        yield from self._land("battery_emergency")
        self._emergency = False
        self._emit("emergency_landing_completed")
        if self._deferred is not None:
            action, self._deferred = self._deferred, None
            yield from self._task_for(action)

    def _idle(self) -> Task:
        while True:
            yield

    def _stay(self) -> Task:
        if self.landed:
            self._set_state(FlightState.LANDED)
        else:
            yield from self._land("stay_on_ground")
        yield from self._idle()

    def _land_action(self) -> Task:
        yield from self._land("land")
        yield from self._idle()

    def _hover(self) -> Task:
        if self._needs_takeoff():
            if not (yield from self._takeoff()):
                return
        else:
            x, y, z = self._vs.position_enu_m
            self._setpoint = ("pos", x, y, z)
        self._set_state(FlightState.HOVERING)
        yield from self._idle()

    def _inspect(self) -> Task:
        if self._needs_takeoff():
            if not (yield from self._takeoff()):
                return
        self._set_state(FlightState.INSPECTING)
        x, y, _ = self._vs.position_enu_m
        while not (yield from self._goto(x, y, self.config.altitudes.inspect_m)):
            pass
        yield from self._idle()

    def _explore(self) -> Task:
        if self.exploration.complete:
            if self.landed:
                self._emit("exploration_already_complete")
                self._set_state(FlightState.LANDED)
            else:
                self._emit("exploration_completed")
                yield from self._land("exploration_completed")
            yield from self._idle()
        if self._needs_takeoff():
            if not (yield from self._takeoff()):
                return
        altitude = self.config.altitudes.explore_m
        while True:
            if self.exploration.complete:
                self._emit("exploration_completed")
                yield from self._land("exploration_completed")
                yield from self._idle()
            self._set_state(FlightState.EXPLORING)
            here = self._pose_cell()
            target = self.strategy.next_cell(self.exploration, here)
            self._emit("moving_to_cell", cell=list(target), explored_pct=round(100.0 * self.exploration.fraction, 2))
            x, y = self._centre_of(target)
            if (yield from self._safe_goto(target, altitude)):
                self._cell_reached(target, x, y)

    def _cell_reached(self, target: Tuple[int, int], x: float, y: float) -> None:
        """The goal to ``target`` (centre x, y) converged: mark the cell explored, find the target on it."""
        self._last_goal_cell = target
        newly, is_target = self.exploration.mark_reached(target)
        self._emit("cell_reached", cell=list(target), newly_explored=newly,
                   explored_pct=round(100.0 * self.exploration.fraction, 2))
        if is_target and self.exploration.find_target_on_reach:
            self.target_found_time_s = self._now
            self.target_found_cell = tuple(target)
            self.target_found_position_m = (x, y)
            self._emit("target_found", cell=list(target))
        if newly and self.exploration.complete:
            self.full_exploration_time_s = self._now
            self.full_exploration_action_index = self.commands_received

    def _pose_cell(self) -> Tuple[int, int]:
        if self.config.pose_cell == "goal":
            return self._last_goal_cell
        x, y, _ = self._vs.position_enu_m
        cell = self._cell_of(x, y)
        return cell if self._code_at(cell) != BOUNDARY else self._last_goal_cell

    def _needs_takeoff(self) -> bool:
        """Landed, or a take-off that another action interrupted (it is resumed, then counted once)."""
        return self._takeoff_climbing or not self._airborne()

    def _takeoff(self) -> Iterator[None]:
        """Arm and climb to the exploring altitude; returns True once airborne and converged."""
        if self.takeoff_locked:
            self._emit("takeoff_refused", battery=round(self._vs.battery_fraction, 4),
                       resume_above=self.config.battery_safety.resume_fraction)
            self._set_state(FlightState.LANDED)
            while self.takeoff_locked:
                yield
        fg = self.config.flight_goals
        altitude = self.config.altitudes.explore_m
        was_armed = self._vs.armed
        attempt_start = None
        last_request = None
        while not (self._vs.armed and self._vs.mode == MODE_OFFBOARD):
            if attempt_start is None or self._now - attempt_start >= fg.arm_timeout_s:
                if attempt_start is not None:
                    self.takeoff_failures += 1
                    problem = self._takeoff_problem()
                    self.takeoff_problems[problem] = self.takeoff_problems.get(problem, 0) + 1
                    self._emit("takeoff_failed", reason="not armed in OFFBOARD after %.1f s" % fg.arm_timeout_s,
                               problem=problem, armed=self._vs.armed, mode=self._vs.mode)
                attempt_start = self._now
                x, y, z = self._vs.position_enu_m
                self._setpoint = ("pos", x, y, z)  # streamed from now on: PX4 wants setpoints before OFFBOARD
                self._stream_setpoint_now()
            if last_request is None or self._now - last_request >= REQUEST_PERIOD_S:
                last_request = self._now  # (re-)request about once a second until accepted
                if self._vs.mode != MODE_OFFBOARD:
                    self.vehicle.request_mode(MODE_OFFBOARD)
                if not self._vs.armed:
                    self.vehicle.request_arm(True)
            yield
            if self.takeoff_locked:
                return False
        resuming = self._takeoff_climbing
        self._takeoff_climbing = True
        if not resuming:
            self._emit("takeoff_started")
        x0, y0, z0 = self._vs.position_enu_m
        self._setpoint = ("pos", x0, y0, z0)
        if not was_armed:
            delay_end = self._now + fg.takeoff_delay_s
            while self._now < delay_end - 1e-9:
                yield
        x0, y0, z0 = self._vs.position_enu_m
        climb_end = self._now + max(0.0, altitude - z0) / fg.velocity_vertical_m_s
        self._setpoint = ("vel", 0.0, 0.0, fg.velocity_vertical_m_s)
        while self._now < climb_end - 1e-9:
            yield
        self._setpoint = ("pos", x0, y0, altitude)
        start = self._now
        while self._distance_to(x0, y0, altitude) > fg.position_radius_m:
            if self._now - start >= fg.goal_timeout_s:
                self._emit("goal_timeout", goal="takeoff")
                start = self._now
            yield
        self.takeoffs += 1
        self._takeoff_climbing = False
        self._emit("takeoff_complete", takeoffs=self.takeoffs)
        self._set_state(FlightState.HOVERING)
        return True

    def _takeoff_problem(self) -> str:
        """Why a take-off attempt did not get the UAV armed in OFFBOARD, from what the vehicle reports."""
        vs = self._vs
        if not vs.connected:
            return "link lost"
        if vs.mode != MODE_OFFBOARD:
            return "offboard refused (mode stayed %s)" % (vs.mode or "unknown")
        return "arming refused"

    @property
    def not_flown_reason(self) -> Optional[str]:
        """None once a take-off completed; else why the UAV never flew: the planner never asked for a flight, the
        take-offs failed (link lost, OFFBOARD refused, arming refused: the most frequent problem), the battery was
        too low, or the mission ended during the first take-off."""
        if self.takeoffs:
            return None
        if not self.flight_commanded:
            return "the planner never commanded a flight (Hover, Explore or Inspect)"
        if self.takeoff_problems:
            problem, count = max(self.takeoff_problems.items(), key=lambda item: item[1])
            return "%s (%d failed take-off attempt%s)" % (problem, self.takeoff_failures,
                                                          "" if self.takeoff_failures == 1 else "s")
        if self.takeoff_locked:
            return "battery too low to take off"
        return "the mission ended before the first take-off completed"

    def _stream_setpoint_now(self) -> None:
        sp = self._setpoint
        if sp is not None:
            self.vehicle.send_position_target(sp[1], sp[2], sp[3])

    def _distance_to(self, x: float, y: float, z: float) -> float:
        px, py, pz = self._vs.position_enu_m
        return math.sqrt((px - x) ** 2 + (py - y) ** 2 + (pz - z) ** 2)

    def _goto(self, x: float, y: float, z: float) -> Iterator[None]:
        """A straight-line flight goal; returns True when converged, False on timeout."""
        fg = self.config.flight_goals
        sx, sy, sz = self._vs.position_enu_m
        horizontal = math.hypot(x - sx, y - sy)
        duration = max(horizontal / fg.velocity_horizontal_m_s, abs(z - sz) / fg.velocity_vertical_m_s, 1e-6)
        start = self._now
        lead = self._setpoint_lead_s
        while True:
            elapsed = self._now - start
            if elapsed >= duration and self._distance_to(x, y, z) <= fg.position_radius_m:
                return True
            # The setpoint holds until the next tick: aim at the line's point ``lead`` seconds ahead.
            alpha = (elapsed + lead) / duration
            if alpha >= 1.0:
                self._setpoint = ("pos", x, y, z)
            else:
                self._setpoint = ("pos", sx + alpha * (x - sx), sy + alpha * (y - sy), sz + alpha * (z - sz))
            if elapsed >= fg.goal_timeout_s:
                self._emit("goal_timeout", goal=[round(x, 3), round(y, 3), round(z, 3)])
                return False
            yield

    def _safe_goto(self, cell: Tuple[int, int], z: float) -> Iterator[None]:
        """Fly to the centre of ``cell`` at altitude ``z`` without ever cutting across an X cell; returns True when
        converged, False on a timeout or when no path exists.

        Where the straight line from the current position is clear of X cells (with a margin) it is flown
        directly. Otherwise the UAV first settles over the centre of the cell it is in (a cell is convex, so that
        short move stays inside it), then flies a shortest path of allowed moves to ``cell``, as straight legs
        between the cells where the line of sight turns, re-checking from where it actually is before each leg.
        The cell the move was planned from is not used: with ``pose_cell: goal``, or after an interrupted
        action, the UAV may be far from it."""
        tx, ty = self._centre_of(cell)
        for _leg in range(self.grid_map.cells.size + 1):
            px, py, pz = self._vs.position_enu_m
            if self._clear_line((px, py), (tx, ty)):
                return (yield from self._goto(tx, ty, z))
            here = self._flyable_cell_under()
            path = shortest_path(self.grid_map.cells, here, [cell])
            if path is None:
                self._emit("no_path", cell=list(cell), start=list(here))
                return False
            if not (yield from self._settle_over(here, pz)):
                return False
            waypoint = self._line_of_sight_waypoints(path)[0]
            wx, wy = self._centre_of(waypoint)
            if waypoint == tuple(cell):
                return (yield from self._goto(wx, wy, z))
            # A goal converges within position_radius_m (as much as a cell): settle over the turn's centre so the
            # next leg starts inside the waypoint cell, and the next pass plans from there.
            if not ((yield from self._goto(wx, wy, z)) and (yield from self._settle_over(waypoint, z))):
                return False
        self._emit("no_path", cell=list(cell), start=list(self._flyable_cell_under()), reason="too many legs")
        return False

    def _flyable_cell_under(self) -> Tuple[int, int]:
        """The cell under the UAV; over an X cell or outside the grid (which the monitor counts as unsafe), the
        nearest non-X cell, so that the way back can be planned."""
        x, y, _ = self._vs.position_enu_m
        cell = self._cell_of(x, y)
        if self._code_at(cell) != BOUNDARY:
            return cell
        flyable = np.argwhere(self.grid_map.cells != BOUNDARY)
        centres = [self._centre_of((int(r), int(c))) for r, c in flyable]
        best = min(range(len(flyable)), key=lambda i: (centres[i][0] - x) ** 2 + (centres[i][1] - y) ** 2)
        return (int(flyable[best][0]), int(flyable[best][1]))

    def _settle_over(self, cell: Tuple[int, int], z: float) -> Iterator[None]:
        """Hold over the centre of ``cell`` until within the alignment radius and nearly still."""
        fg = self.config.flight_goals
        cx, cy = self._centre_of(cell)
        self._setpoint = ("pos", cx, cy, z)
        start = self._now
        while True:
            px, py, _ = self._vs.position_enu_m
            vx, vy, _ = self._vs.velocity_enu_m_s
            if math.hypot(px - cx, py - cy) <= fg.land_alignment_radius_m and math.hypot(vx, vy) < 0.1:
                return True
            if self._now - start >= fg.goal_timeout_s:
                self._emit("goal_timeout", goal="settle over %s" % (list(cell),))
                return False
            yield

    def _land(self, reason: str) -> Iterator[None]:
        """Fly to the closest reachable safe cell, align, descend and wait for the touchdown disarm."""
        self._takeoff_climbing = False  # a take-off cut short by a landing is not counted
        self._set_state(FlightState.LANDING)
        if self.landed:
            self._set_state(FlightState.LANDED)
            return
        fg = self.config.flight_goals
        altitude = self.config.altitudes.explore_m
        x, y, z = self._vs.position_enu_m
        here = self._flyable_cell_under()
        path = nearest_safe_path(self.grid_map.cells, self._safe_mask, here)
        if path is None:  # cannot happen on a validated map (the start cell is safe and reachable)
            path = [self._last_goal_cell]
        safe_cell = path[-1]
        self._emit("going_to_safe_cell", cell=list(safe_cell), reason=reason)
        cx, cy = self._centre_of(safe_cell)
        if math.hypot(x - cx, y - cy) > fg.position_radius_m:
            while not (yield from self._safe_goto(safe_cell, altitude)):
                pass
        # Align over the cell centre before descending, so the touchdown is inside the safe cell.
        z_hold = max(self._vs.position_enu_m[2], self.config.altitudes.landed_below_m)
        while not (yield from self._settle_over(safe_cell, z_hold)):
            pass
        self._emit("landing", cell=list(safe_cell))
        start = self._now
        z0 = self._vs.position_enu_m[2]
        target_z = -0.2  # below the ground so the tracker presses down until the touchdown disarm
        duration = (z0 - target_z) / fg.velocity_vertical_m_s
        while self._vs.armed:
            elapsed = self._now - start
            alpha = min(1.0, elapsed / duration)
            self._setpoint = ("pos", cx, cy, z0 + alpha * (target_z - z0))
            if elapsed >= fg.touchdown_timeout_s and self._vs.position_enu_m[2] < 0.05:
                self.vehicle.request_arm(False)
            yield
        self._setpoint = None
        self._last_goal_cell = safe_cell
        self._set_state(FlightState.LANDED)
        self._emit("landed", cell=list(self._cell_of(*self._vs.position_enu_m[:2])), reason=reason)

    def _line_of_sight_waypoints(self, path: List[Tuple[int, int]]) -> List[Tuple[int, int]]:
        """Reduce a cell path to the cells where the straight flight line must turn to avoid X cells."""
        waypoints = []
        x, y, _ = self._vs.position_enu_m
        i = 0
        while i < len(path) - 1:
            j = len(path) - 1
            while j > i + 1 and not self._clear_line((x, y), self._centre_of(path[j])):
                j -= 1
            waypoints.append(path[j])
            x, y = self._centre_of(path[j])
            i = j
        return waypoints or [path[-1]]

    def _boundary_cell_on_segment(self, a: Tuple[float, float], b: Tuple[float, float]) -> Optional[Tuple[int, int]]:
        """The first X cell (or cell outside the grid) that the segment a-b passes over, or None.

        Sampled every 2 % of a cell, finer than any corner a 50 Hz flight could cut without being seen."""
        if self._rectangular_area:
            return None  # both ends are inside the area (checked by the caller) and the area is convex
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        n = int(length / (0.02 * self._cell_size)) + 1
        for k in range(1, n):
            t = k / n
            cell = self._cell_of(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
            if self._code_at(cell) == BOUNDARY:
                return cell
        return None

    def _clear_line(self, a: Tuple[float, float], b: Tuple[float, float]) -> bool:
        if self._rectangular_area and self._code_at(self._cell_of(*a)) != BOUNDARY \
                and self._code_at(self._cell_of(*b)) != BOUNDARY:
            return True
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        n = max(2, int(length / (0.1 * self._cell_size)) + 1)
        margin = 0.3 * self._cell_size
        for k in range(n + 1):
            t = k / n
            px, py = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
            for ox, oy in ((0.0, 0.0), (margin, margin), (margin, -margin), (-margin, margin), (-margin, -margin)):
                if self._code_at(self._cell_of(px + ox, py + oy)) == BOUNDARY:
                    return False
        return True
