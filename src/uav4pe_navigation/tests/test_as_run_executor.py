"""The 2022 execution (execution: as_run): the behaviours the 2022 logs show, on the emulated vehicle and a test
clock at the preset's 50 Hz (no ROS, no wall time)."""
import dataclasses
import math

import pytest

from uav4pe_environments.maps import load_map
from uav4pe_environments.vehicle import EmulatedVehicle
from uav4pe_environments.vocabulary import Action, FlightState
from uav4pe_navigation.as_run_executor import AsRunExecutor, make_executor
from uav4pe_navigation.config import ConfigError, NavigationConfig, load_navigation_config, parse_navigation_config
from uav4pe_navigation.executor import ActionExecutor

AS_RUN = load_navigation_config("navigation_as_run")


class Harness:
    def __init__(self, config=AS_RUN, grid_map="map-16A"):
        self.grid = load_map(grid_map)
        self.vehicle = EmulatedVehicle(config.dynamics, config.battery)
        self.events = []
        self.executor = make_executor(self.grid, self.vehicle, config, emit=self.events.append)
        self.dt = 1.0 / config.loop_rate_hz
        self.steps = int(round(config.dynamics.rate_hz / config.loop_rate_hz))
        self.tick = 0

    @property
    def now(self):
        return round(self.tick * self.dt, 6)

    def command(self, action):
        self.executor.command(action, self.now)

    def run(self, seconds, until=None):
        end = self.tick + int(round(seconds / self.dt))
        while self.tick < end:
            self.executor.update(self.now, self.vehicle.state(self.now))
            if until is not None and until(self):
                return True
            self.vehicle.advance(self.steps)
            self.tick += 1
        return False

    def kinds(self):
        return [e["event"] for e in self.events]

    def last(self, kind):
        return [e for e in self.events if e["event"] == kind][-1]

    @property
    def position(self):
        return self.vehicle.dynamics.position_enu_m


def moving(h):
    """A move to an unexplored cell is under way (its goal sent, not yet reached)."""
    if not h.events or h.events[-1]["event"] != "moving_to_cell" or h.executor.exploration.explored_count < 3:
        return False
    return h.executor.exploration.code(tuple(h.events[-1]["cell"])) > 0


def test_settings_choose_the_executor():
    grid = load_map("map-16A")
    assert type(make_executor(grid, EmulatedVehicle(), NavigationConfig())) is ActionExecutor
    assert isinstance(make_executor(grid, EmulatedVehicle(), AS_RUN), AsRunExecutor)
    assert NavigationConfig().execution == "published" and AS_RUN.execution == "as_run"
    assert AS_RUN.command_timing.start_s > 0 and 0 < AS_RUN.command_timing.first_delay_s < 10
    with pytest.raises(ConfigError, match="execution must be one of published, as_run"):
        parse_navigation_config({"execution": "threads"}, "nav.yaml")
    with pytest.raises(ConfigError, match=r"nav.yaml: command_timing.start_s = -1.0 is out of range \[0, 3600\]"):
        parse_navigation_config({"command_timing": {"start_s": -1.0}}, "nav.yaml")


def test_explore_takes_off_after_three_seconds_and_recommands_a_cell_until_the_pose_is_in_it():
    h = Harness()
    h.command(Action.EXPLORE)
    h.run(12)
    kinds = h.kinds()
    started = h.last("takeoff_started")["t"]
    assert h.last("takeoff_in_progress")["t"] == pytest.approx(started + 3.0, abs=0.05)
    assert kinds.count("takeoff_complete") == 1 and h.executor.takeoffs == 1
    moves = [tuple(e["cell"]) for e in h.events if e["event"] == "moving_to_cell"]
    # every 2022 conf0 run starts like this: [7, 7] (a safe cell) commanded until the measured cell is [7, 7]
    assert moves[:2] == [(7, 7), (7, 7)] and moves.count((7, 7)) >= 3 and (6, 7) in moves
    assert h.executor.flight_state == FlightState.EXPLORING


def test_inspect_during_a_move_counts_the_move_as_reached_and_descends_where_the_uav_is():
    h = Harness()
    h.command(Action.EXPLORE)
    assert h.run(40, until=moving)
    target = tuple(h.last("moving_to_cell")["cell"])
    explored = h.executor.exploration.explored_count
    h.command(Action.INSPECT)
    h.run(3)
    reached = h.last("cell_reached")
    assert tuple(reached["cell"]) == target and reached["newly_explored"]
    assert h.executor.exploration.explored_count == explored + 1
    assert h.executor.flight_state == FlightState.INSPECTING
    assert h.position[2] == pytest.approx(AS_RUN.altitudes.inspect_m, abs=0.25)
    assert "goal_skipped" not in h.kinds()


@pytest.mark.parametrize("action", [Action.HOVER, Action.LAND, Action.STAY_ON_GROUND])
def test_hover_land_and_stay_during_a_move_skip_it(action):
    h = Harness()
    h.command(Action.EXPLORE)
    assert h.run(40, until=moving)
    target = tuple(h.last("moving_to_cell")["cell"])
    explored = h.executor.exploration.explored_count
    h.command(action)
    h.run(0.5)
    assert h.last("goal_skipped")["cell"] == list(target)
    assert h.executor.exploration.explored_count == explored


def test_land_flies_to_the_origin_and_later_commands_wait_for_it():
    h = Harness()
    h.command(Action.EXPLORE)
    h.run(60)
    assert abs(h.position[0]) + abs(h.position[1]) > 1.0   # far from the origin, near other safe cells
    h.command(Action.LAND)
    h.command(Action.EXPLORE)
    h.run(30, until=lambda h: "landed" in h.kinds())
    landed = h.last("landed")
    assert landed["cell"] == [8, 8] and h.last("going_to_safe_cell")["cell"] == [8, 8]
    starts = [e for e in h.events if e["event"] == "command_started"]
    # the Explore that arrived with the Land is handled only once the UAV has landed (and disarmed)
    assert starts[-1]["name"] == "Explore" and starts[-1]["t"] >= landed["t"]
    assert not h.vehicle.dynamics.armed and h.position[2] < 0.3
    h.run(10)
    assert h.executor.takeoffs == 2 and h.executor.flight_state == FlightState.EXPLORING


def test_stay_on_ground_when_low_only_checks_and_hover_from_the_ground_takes_off():
    h = Harness()
    h.command(Action.STAY_ON_GROUND)
    h.run(0.1)
    assert h.kinds()[-3:] == ["command_started", "check_landed", "landed"]
    assert h.executor.flight_state == FlightState.LANDED and h.executor.takeoffs == 0
    h.command(Action.HOVER)
    h.run(8)
    assert h.executor.takeoffs == 1 and h.executor.flight_state == FlightState.HOVERING
    assert h.position[2] == pytest.approx(1.2, abs=0.3)


def test_a_cancel_after_the_goal_finished_leaves_the_setpoint_where_the_goal_ended():
    # actionlib passes a cancel to spar only for an active goal: the take-off converges 0.25 m under the take-off
    # height, and the Hover's cancel after it does not stop the climb (2022: the Explore after such a Hover commands
    # its first cell 4 times, as a run's first Explore does, in 449 of 485 simulation logs)
    h = Harness()
    h.command(Action.HOVER)
    assert h.run(10, until=lambda h: "takeoff_complete" in h.kinds())
    assert h.position[2] < AS_RUN.altitudes.explore_m - 0.1   # converged, still climbing
    h.run(8)
    assert h.executor.flight_state == FlightState.HOVERING
    assert h.position[2] == pytest.approx(AS_RUN.altitudes.explore_m, abs=0.02)
    # Hover after Inspect's descent (it converges 0.25 m above the inspect height) goes on down to it: "Hover after
    # Inspect stays at 0.7 m"
    h.command(Action.INSPECT)
    h.run(0.1)
    assert h.run(10, until=lambda h: h.executor.spar.goal.status == "succeeded")
    assert h.position[2] > AS_RUN.altitudes.inspect_m + 0.1
    h.command(Action.HOVER)
    h.run(8)
    assert h.position[2] == pytest.approx(AS_RUN.altitudes.inspect_m, abs=0.02)
    # a cancel while a goal is active stops the UAV where it is (the move is skipped, as before)
    h.command(Action.EXPLORE)
    assert h.run(10, until=lambda h: h.events[-1]["event"] == "moving_to_cell")
    h.run(0.4)
    h.command(Action.HOVER)
    h.run(0.1)
    stopped = h.position
    h.run(8)
    assert h.last("goal_skipped") and math.dist(h.position, stopped) < 0.1


def test_hover_during_the_explore_take_off_takes_off_a_second_time():
    # "Take-off complete!" twice in a row in the 2022 logs: the recorded state was still LANDED
    h = Harness()
    h.command(Action.EXPLORE)
    h.run(1.0)
    h.command(Action.HOVER)
    h.run(12)
    assert h.kinds().count("takeoff_complete") == 2 and h.executor.takeoffs == 2


def test_the_published_execution_is_unchanged_by_the_as_run_options():
    published = dataclasses.replace(AS_RUN, execution="published")
    h = Harness(published)
    assert type(h.executor) is ActionExecutor
    h.command(Action.EXPLORE)
    h.run(12)
    assert "command_started" not in h.kinds() and h.executor.takeoffs == 1


def test_the_next_step_is_no_earlier_than_the_running_moves_line_end_or_the_next_timer_call():
    h = Harness()
    assert h.executor.next_step_s() is None            # not exploring: no step pending
    h.command(Action.EXPLORE)
    assert h.run(40, until=moving)
    goal = h.executor.spar.goal
    expected = h.executor.next_step_s()
    assert expected == pytest.approx(goal.start_time + goal.duration) and expected > h.now
    def ends(h):
        return [e for e in h.events if e["event"] in ("cell_reached", "goal_skipped")]
    before = len(ends(h))
    # the move's reached (or skipped) line comes at that time or later, never before
    assert h.run(10, until=lambda h: len(ends(h)) > before)
    assert ends(h)[-1]["t"] >= expected - 1e-9
    h.command(Action.HOVER)
    h.run(1)
    assert h.executor.next_step_s() is None             # hovering: nothing pending


def test_spar_calls_come_at_their_own_times_and_a_reply_leaves_when_spar_reports_success():
    # spar's 20 Hz timer is not the emulator's 50 Hz: each call is taken in the tick it falls in, at its own time
    # (calls rounded to the ticks left every move's setpoint line behind, and a cell was commanded 9 or 10 times in
    # a row far more often than in 2022)
    from uav4pe_environments.vehicle import VehicleState
    from uav4pe_navigation import as_run_executor as asr
    spar = asr.SparModel(1.0, 0.25, tick_s=0.02, phase_s=0.01)
    state = VehicleState(stamp_s=0.0, position_enu_m=(0.0, 0.0, 1.2), velocity_enu_m_s=(0.0, 0.0, 0.0),
                         armed=True, mode="OFFBOARD", battery_fraction=0.58)
    calls = []
    for tick in range(10):
        now = round(tick * 0.02, 6)
        before = spar._next_update
        spar.update(now, state)
        if spar._next_update != before:
            calls.append(round(before, 6))
    assert calls == [0.01, 0.06, 0.11, 0.16]   # every 50 ms from the phase, not on the 20 ms ticks
    # a goal sent at 0.20 s: its line starts 8 ms later; the call at 0.21 s puts the setpoint 2 ms along it
    goal = spar.send(asr._Goal("goto", (0.1, 0.0, 1.2)), 0.20, state)
    assert goal.start_time == pytest.approx(0.20 + asr.GOAL_LATENCY_S) and goal.duration == pytest.approx(0.1)
    spar.update(0.20, state)
    assert spar.output[1] == pytest.approx(0.1 * (0.21 - goal.start_time) / 0.1)
    # the UAV is within 0.25 m of the end: the call at 0.31 s (line done) reports success, and the goal sent in
    # reply in that tick leaves from then, not from the tick's start
    for now in (0.22, 0.24, 0.26, 0.28, 0.30):
        spar.update(now, state)
    assert goal.status == asr.SUCCEEDED and spar.succeeded_at == pytest.approx(0.31)
    reply = spar.send(asr._Goal("goto", (0.2, 0.0, 1.2)), 0.30, state)
    assert reply.start_time == pytest.approx(0.31 + asr.GOAL_LATENCY_S)
    later = spar.send(asr._Goal("goto", (0.2, 0.0, 1.2)), 0.40, state)   # any other goal: from its tick
    assert later.start_time == pytest.approx(0.40 + asr.GOAL_LATENCY_S)
    with pytest.raises(ValueError, match="phase"):
        spar.set_phase(0.05)
    # an ensemble member's latencies, drawn goal by goal (the 2022 wall-clock delays, which the logs do not record)
    drawn = iter([0.002, 0.013, -0.001])
    spar.draw_latencies(lambda: next(drawn))
    assert spar.send(asr._Goal("goto", (0.2, 0.0, 1.2)), 0.5, state).start_time == pytest.approx(0.502)
    assert spar.send(asr._Goal("goto", (0.2, 0.0, 1.2)), 0.5, state).start_time == pytest.approx(0.513)
    with pytest.raises(ValueError, match="latency"):
        spar.send(asr._Goal("goto", (0.2, 0.0, 1.2)), 0.5, state)
    spar.draw_latencies(None)
    assert spar.send(asr._Goal("goto", (0.2, 0.0, 1.2)), 0.5, state).start_time == pytest.approx(
        0.5 + asr.GOAL_LATENCY_S)
