"""The lock-step mission loop on a test clock (no ROS, no wall time): decision due times, the planner watchdog's
failsafe, camera frame selection, end conditions and settings checks."""
import dataclasses
import itertools
from types import SimpleNamespace

import pytest

from uav4pe_environments.geometry import world_to_cell
from uav4pe_environments.maps import SAFE, load_map
from uav4pe_environments.vehicle import EmulatedVehicle, VehicleState
from uav4pe_environments.vocabulary import Action, FlightState
from uav4pe_navigation.config import NavigationConfig
from uav4pe_navigation.executor import ActionExecutor
from uav4pe_navigation.mission import (EXPLORED_AND_LANDED, MAX_RUN_TIME, PLANNER_LOST, SILENT_PLANNER_WAIT_S,
                                       Decision, LoopSettings, MissionLoop, PolicyDecisions, VisionObservation)
from uav4pe_navigation.mission_setup import MissionSetupError
from uav4pe_navigation.recorder import MissionRecorder

STILL = VehicleState(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), False, "", 1.0)


class FakeExecutor:
    """Records what the loop asks of it, in order."""

    def __init__(self, target_detection="position", loop_rate_hz=5.0):
        self.config = SimpleNamespace(loop_rate_hz=loop_rate_hz, target_detection=target_detection)
        self.flight_state = int(FlightState.LANDED)
        self.landed = True
        self.mission_complete = False
        self.battery_emergency = False
        self.calls = []

    def command(self, action, now_s):
        self.calls.append(("command", round(now_s, 6), action))

    def observe_vision(self, now_s, surface_type, target_cell, target_position_m):
        self.calls.append(("vision", round(now_s, 6), surface_type, target_cell))

    def update(self, now_s, state):
        self.calls.append(("update", round(now_s, 6)))


class Answering:
    """A decision source that answers every due time with Explore (until `silent_from_s`) and records the asks."""

    def __init__(self, silent_from_s=float("inf")):
        self.silent_from_s = silent_from_s
        self.asks = []

    def take(self, now_s, due, observed_state, wait_s):
        if not due:
            return []
        self.asks.append((round(now_s, 6), observed_state, wait_s))
        return [] if now_s >= self.silent_from_s else [Decision(now_s, int(Action.EXPLORE), {"tree_queries": 7})]


class Camera:
    """A vision source that records the asks; `missing` frame times never complete (the source times out)."""

    def __init__(self, missing=()):
        self.missing = set(missing)
        self.asks = []

    def take(self, now_s, frame_s, wait_s):
        self.asks.append((round(now_s, 6), None if frame_s is None else round(frame_s, 6), wait_s))
        if frame_s is not None and round(frame_s, 6) in self.missing:
            return None
        return [VisionObservation(now_s if frame_s is None else frame_s, surface_type=0)]


def recorder(max_run_time_s=60.0, period_s=10.0):
    return MissionRecorder("conf-test", "map-test", 0, max_run_time_s, "paper", "draining", "navigation", period_s)


def run(loop, decisions, vision=None, state=STILL, ticks=10_000):
    """Tick the loop on its own tick times until it ends; (end reason, end time)."""
    for index in range(ticks):
        now = loop.tick_time_of(index)
        reason = loop.tick(now, state, decisions, vision)
        if reason is not None:
            return reason, now
    raise AssertionError("the mission did not end within %d ticks" % ticks)


def test_decisions_are_due_at_the_period_grid_from_the_first_time_up_to_the_limit():
    executor = FakeExecutor()
    settings = LoopSettings(planning_period_s=2.0, first_decision_s=1.0, planner_wait_s=4.0, first_planner_wait_s=9.0)
    loop = MissionLoop(executor, recorder(12.0, 2.0), 12.0, settings, max_decisions=3)
    source = Answering()
    assert run(loop, source) == (MAX_RUN_TIME, 12.0)
    # due at 1, 3, 5 s (the limit of 3); the first waits longest; the state observed is the executor's
    assert source.asks == [(1.0, 0, 9.0), (3.0, 0, 4.0), (5.0, 0, 4.0)]
    commands = [c for c in executor.calls if c[0] == "command"]
    assert commands == [("command", 1.0, 2), ("command", 3.0, 2), ("command", 5.0, 2)]
    # the decision of a tick is applied before the executor's step of that tick
    assert executor.calls.index(("command", 3.0, 2)) == executor.calls.index(("update", 3.0)) - 1
    assert [e["t"] for e in loop.recorder.log.events if e["event"] == "decision"] == [1.0, 3.0, 5.0]
    assert loop.recorder.tree_queries == 21 and loop.decisions == 3
    # past the last due time the planner is done: its last action stands and the watchdog stays quiet
    assert loop.planner_done(5.0) and not loop.planner_done(4.8)
    assert not any(e["event"] == "planner_failsafe" for e in loop.recorder.log.events)


def test_the_policy_source_observes_the_state_that_followed_its_last_action():
    class Policy:
        def __init__(self):
            self.seen = []

        def reset(self):
            self.seen.append("reset")

        def act(self):
            return Action.HOVER, None

        def observe(self, action, observation):
            self.seen.append((action, observation))

    policy = Policy()
    source = PolicyDecisions(policy, timer=itertools.count().__next__)
    assert source.take(0.0, False, 0, 1.0) == ()
    first = source.take(0.0, True, 0, 1.0)
    second = source.take(10.0, True, 1, 1.0)
    assert [d.stamp_s for d in first + second] == [0.0, 10.0] and first[0].action == 1
    assert policy.seen == ["reset", (1, 1)]
    assert source.planner_s == 2  # the injected timer: one unit per decision


def test_end_conditions():
    config = NavigationConfig()
    vehicle = EmulatedVehicle(config.dynamics, config.battery)
    rec = recorder(7.1)
    executor = ActionExecutor(load_map("map-16A"), vehicle, config, emit=rec.log)
    loop = MissionLoop(executor, rec, 7.1)
    reason, end = run(loop, Answering(), state=vehicle.state(0.0))
    assert reason == MAX_RUN_TIME and end == pytest.approx(7.2)   # the first tick at or after the run time
    result = loop.finish(end, reason, flight_time_s=0.0)
    assert result.missionTime_s == 7.1 and result.endReason == MAX_RUN_TIME
    assert [e["t"] for e in rec.log.events if e["event"] == "decision"] == [0.0]

    executor = FakeExecutor()
    finished = []
    rec = SimpleNamespace(sample=lambda position, battery, now_s=None: None,
                          finish=lambda *args, **options: finished.append(args + (options,)))
    loop = MissionLoop(executor, rec, 60.0)
    loop.apply_decision = lambda now_s, decision: None
    assert loop.tick(0.0, STILL, Answering()) is None
    executor.mission_complete = True
    assert loop.tick(0.2, STILL, Answering()) == EXPLORED_AND_LANDED
    assert executor.calls[-1] == ("update", 0.0)   # the ending tick does nothing more
    loop.finish(0.2, EXPLORED_AND_LANDED, 3.0)
    assert finished == [(0.2, EXPLORED_AND_LANDED, executor, 3.0, None, {"planner_lost_at_s": None})]


def test_silent_planner_makes_the_uav_hover_then_land_on_a_safe_cell():
    grid = load_map("map-16A")
    config = NavigationConfig()
    vehicle = EmulatedVehicle(config.dynamics, config.battery)
    rec = recorder(200.0)
    executor = ActionExecutor(grid, vehicle, config, emit=rec.log)
    settings = LoopSettings(planning_period_s=10.0, planner_timeout_periods=3.0, failsafe_hover_s=5.0)
    loop = MissionLoop(executor, rec, 200.0, settings, warn=[].append)
    source = Answering(silent_from_s=30.0)   # decisions at 0, 10, 20 s, then nothing
    reasons = []
    for index in itertools.count():
        now = loop.tick_time_of(index)
        assert now <= 120.0, "the mission did not end after the failsafe landing"
        reasons.append(loop.emergency_reason)
        end = loop.tick(now, vehicle.state(now), source)
        if end is not None:
            break
        vehicle.advance(10)
    # landed with the planner still silent: the mission ends, and the result says the planner was lost and when
    assert end == PLANNER_LOST and executor.landed and now < 120.0
    result = loop.finish(now, end, flight_time_s=vehicle.dynamics.armed_time_s)
    assert result.endReason == PLANNER_LOST and result.plannerLostAt_s == 50.2
    assert any(p.startswith("the planner was lost at 50.2 s") for p in result.problems)
    assert [e["found_at_s"] for e in rec.log.events if e["event"] == "planner_lost"] == [50.2]
    failsafes = [(e["t"], e["action"]) for e in rec.log.events if e["event"] == "planner_failsafe"]
    # 3 periods after the last decision (20 s): hover; 5 s later: land
    assert failsafes == [(50.2, Action.HOVER), (55.2, Action.LAND)]
    tripped = round(50.2 / 0.2)
    assert reasons[tripped] == "" and reasons[tripped + 1] == "planner silent"
    assert ("landed" in [e["event"] for e in rec.log.events]) and not vehicle.dynamics.armed
    x, y, _ = vehicle.dynamics.position_enu_m
    assert grid.cells[world_to_cell(x, y, grid.cell_size_m, grid.start_cell)] == SAFE
    # while the failsafe is active the loop does not hold the mission up waiting for the planner
    waits = [wait for t, _, wait in source.asks if t >= 60.0]
    assert waits and set(waits) == {SILENT_PLANNER_WAIT_S}
    # the failsafe commands are the navigation's own: not planner decisions
    assert rec.sequence == [2, 2, 2] and executor.commands_received == 5


def test_vision_frames_at_the_camera_rate_and_free_running_after_a_timeout():
    executor = FakeExecutor(target_detection="vision")
    settings = LoopSettings(vision_rate_hz=2.0, vision_wait_s=3.0, first_vision_wait_s=30.0)
    loop = MissionLoop(executor, recorder(), 60.0, settings, warn=[].append)
    camera = Camera(missing={2.5})
    for index in range(16):   # 0 .. 3.0 s
        loop.tick(loop.tick_time_of(index), STILL, Answering(), camera)
    # frames every 0.5 s on 0.2 s ticks: asked at the first tick at or after each frame time, for that frame
    assert camera.asks[:5] == [(0.0, 0.0, 30.0), (0.6, 0.5, 3.0), (1.0, 1.0, 3.0), (1.6, 1.5, 3.0), (2.0, 2.0, 3.0)]
    # frame 2.5 s never completes: warned, recorded, then results are taken as they come, every tick
    assert camera.asks[5:7] == [(2.6, 2.5, 3.0), (2.6, None, None)]
    assert [a[0] for a in camera.asks[7:]] == [2.8, 3.0] and all(a[1] is None for a in camera.asks[7:])
    assert [e["frame_s"] for e in loop.recorder.log.events if e["event"] == "vision_wait_timeout"] == [2.5]
    assert loop.frames is None
    # each result reaches the executor before that tick's step
    assert executor.calls.index(("vision", 0.6, 0, None)) == executor.calls.index(("update", 0.6)) - 1


def test_vision_is_not_paced_when_the_camera_does_not_find_the_target():
    executor = FakeExecutor(target_detection="position")
    loop = MissionLoop(executor, recorder(), 60.0, LoopSettings(vision_rate_hz=2.5))
    camera = Camera()
    for index in range(3):
        loop.tick(loop.tick_time_of(index), STILL, Answering(), camera)
    assert loop.frames is None and camera.asks == [(0.0, None, None), (0.2, None, None), (0.4, None, None)]


def test_the_mission_state_names_the_emergency():
    executor = FakeExecutor()
    loop = MissionLoop(executor, recorder(), 60.0)
    assert loop.emergency_reason == ""
    executor.battery_emergency = True
    assert loop.emergency_reason == "battery"


@pytest.mark.parametrize("change, message", [
    (dict(planning_period_s=0.0), "planning_period_s must be > 0"),
    (dict(vision_rate_hz=-1.0), "vision_rate_hz must be >= 0"),
    (dict(planner_wait_s=float("nan")), "planner_wait_s must be a finite number"),
    (dict(first_decision_s=-0.2), "first_decision_s must be >= 0"),
])
def test_bad_settings_are_named(change, message):
    with pytest.raises(MissionSetupError, match=message):
        dataclasses.replace(LoopSettings(), **change)


def test_settings_from_parameters_and_decisions_off_the_tick_grid():
    params = {"planning_period_s": "5", "vision_rate_hz": 2.5}
    settings = LoopSettings.from_lookup(lambda name, default: params.get(name, default))
    assert settings.planning_period_s == 5.0 and settings.vision_rate_hz == 2.5 and settings.planner_wait_s == 5.0
    with pytest.raises(MissionSetupError, match="failsafe_hover_s must be a number, got 'soon'"):
        LoopSettings.from_lookup(lambda name, default: "soon" if name == "failsafe_hover_s" else default)
    with pytest.raises(MissionSetupError, match="whole numbers of navigation ticks"):
        MissionLoop(FakeExecutor(), recorder(), 60.0, LoopSettings(planning_period_s=1.1))
    with pytest.raises(MissionSetupError, match="whole numbers of navigation ticks"):
        MissionLoop(FakeExecutor(), recorder(), 60.0, LoopSettings(first_decision_s=0.1))


def test_the_mission_clock_is_an_offset_from_the_first_tick_on_the_wall_clock():
    from uav4pe_navigation.mission import MissionClock
    wall = MissionClock(starts_at_first_tick=True)
    assert not wall.started and wall.mission_s(1_765_000_000_123_456_789) == 0.0
    first = 1_765_000_000_123_456_789       # a wall-clock stamp, nanoseconds (about 1.7e9 s)
    wall.start(first)
    wall.start(first + 10 ** 9)             # only the first start counts
    assert wall.origin_ns == first and wall.mission_s(first + 200_000_000) == pytest.approx(0.2, abs=1e-12)
    due = 123.4                              # a decision stamped with the ROS time of its due time maps back exactly
    assert wall.mission_s(wall.ros_ns(due)) == pytest.approx(due, abs=1e-9)
    assert wall.mission_s(first - 10 ** 9) == pytest.approx(-1.0)   # stamped before the mission started
    sim = MissionClock()                     # the emulated modes: /clock starts at 0 with the mission
    sim.start(5 * 10 ** 9)
    assert sim.origin_ns == 0 and sim.mission_s(5 * 10 ** 9) == 5.0


def test_no_tick_waits_for_a_decision_with_a_zero_planner_wait():
    settings = LoopSettings(planner_wait_s=0.0, first_planner_wait_s=0.0)
    assert settings.planner_wait_s == 0.0
    with pytest.raises(MissionSetupError, match="planner_wait_s must be >= 0"):
        LoopSettings(planner_wait_s=-1.0)


def test_a_planner_that_never_answers_ends_a_mission_that_never_flew():
    grid = load_map("map-16A")
    config = NavigationConfig()
    vehicle = EmulatedVehicle(config.dynamics, config.battery)
    rec = recorder(600.0)
    executor = ActionExecutor(grid, vehicle, config, emit=rec.log)
    loop = MissionLoop(executor, rec, 600.0, LoopSettings(), warn=[].append)
    end, now = run(loop, Answering(silent_from_s=0.0), state=vehicle.state(0.0))
    # on the ground the watchdog never trips; 3 silent periods later there is nothing more to wait for
    assert end == PLANNER_LOST and now == pytest.approx(30.2)
    result = loop.finish(now, end, flight_time_s=0.0)
    assert result.plannerLostAt_s == 30.0 and result.takeoffsCount == 0
    assert result.notFlownReason == "the planner never commanded a flight (Hover, Explore or Inspect)"
    assert result.to_record()["notFlownReason"] == result.notFlownReason
