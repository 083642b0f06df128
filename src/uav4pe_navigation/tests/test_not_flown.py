"""A mission that never flew says why: OFFBOARD refused, arming refused, link lost, battery too low, or the planner
never asked for a flight; the result's notFlownReason and problems carry it."""
import pytest

from uav4pe_environments.battery import BatteryParams
from uav4pe_environments.maps import load_map
from uav4pe_environments.vehicle import EmulatedVehicle, VehicleState
from uav4pe_environments.vocabulary import Action
from uav4pe_navigation.config import NavigationConfig
from uav4pe_navigation.executor import ActionExecutor
from uav4pe_navigation.mission import MAX_RUN_TIME, LoopSettings, MissionLoop, PolicyDecisions
from uav4pe_navigation.recorder import MissionRecorder


class RefusesOffboard(EmulatedVehicle):
    """An autopilot that stays in AUTO.LOITER (PX4 without a setpoint stream it accepts)."""

    def __init__(self):
        super().__init__()
        self.dynamics.mode = "AUTO.LOITER"

    def request_mode(self, mode):
        self.refused_requests += 1

    def request_arm(self, arm):
        pass


class RefusesArming(EmulatedVehicle):
    def request_arm(self, arm):
        if not arm:
            super().request_arm(arm)


class LinkLost(RefusesOffboard):
    def state(self, now_s):
        s = super().state(now_s)
        return VehicleState(s.stamp_s, s.position_enu_m, s.velocity_enu_m_s, s.armed, s.mode, s.battery_fraction,
                            connected=False)


class Always:
    def __init__(self, action):
        self.action = action

    def reset(self):
        pass

    def act(self):
        return self.action, None

    def observe(self, action, observation):
        pass


def fly(vehicle, action=Action.EXPLORE, run_time_s=60.0, config=NavigationConfig()):
    rec = MissionRecorder("conf-test", "map-16A", 0, run_time_s, "paper", "draining", "navigation", 10.0)
    executor = ActionExecutor(load_map("map-16A"), vehicle, config, emit=rec.log)
    loop = MissionLoop(executor, rec, run_time_s, LoopSettings(), warn=[].append)
    source = PolicyDecisions(Always(action))
    for index in range(10_000):
        now = loop.tick_time_of(index)
        end = loop.tick(now, vehicle.state(now), source)
        if end is not None:
            return loop.finish(now, end, vehicle.dynamics.armed_time_s)
        vehicle.advance(10)
    raise AssertionError("no end")


@pytest.mark.parametrize("vehicle, reason", [
    (RefusesOffboard(), "offboard refused (mode stayed AUTO.LOITER) (11 failed take-off attempts)"),
    (RefusesArming(), "arming refused (11 failed take-off attempts)"),
    (LinkLost(), "link lost (11 failed take-off attempts)"),
])
def test_refused_take_offs_are_named(vehicle, reason):
    result = fly(vehicle)
    assert result.endReason == MAX_RUN_TIME and result.takeoffsCount == 0
    assert result.notFlownReason == reason
    assert result.problems == ["the UAV never flew: " + reason]
    assert "the UAV never flew: " + reason in result.summary()
    failed = [e for e in result.events if e["event"] == "takeoff_failed"]
    assert failed and all(e["problem"] == reason.split(" (11")[0] for e in failed)


def test_a_planner_that_never_asks_for_a_flight_and_a_flat_battery():
    stay = fly(EmulatedVehicle(), action=Action.STAY_ON_GROUND)
    assert stay.notFlownReason == "the planner never commanded a flight (Hover, Explore or Inspect)"
    flat = NavigationConfig(battery=BatteryParams(initial_fraction=0.05))
    low = fly(EmulatedVehicle(flat.dynamics, flat.battery), config=flat, run_time_s=20.0)
    assert low.notFlownReason == "battery too low to take off"


def test_a_flown_mission_has_no_reason_and_no_problems():
    result = fly(EmulatedVehicle(), run_time_s=30.0)
    assert result.takeoffsCount == 1 and result.notFlownReason is None and result.problems == []
    assert result.to_record()["notFlownReason"] is None
