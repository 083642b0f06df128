"""Action execution on the emulated vehicle, stepped by a test clock (no ROS, no wall time)."""
import dataclasses

import pytest

from uav4pe_environments.battery import BatteryParams
from uav4pe_environments.maps import DANGEROUS, SAFE, load_map, map_from_symbols
from uav4pe_navigation.config import BatterySafety, NavigationConfig
from uav4pe_navigation.executor import ActionExecutor
from uav4pe_environments.geometry import world_to_cell
from uav4pe_environments.vehicle import EmulatedVehicle
from uav4pe_environments.vocabulary import Action, FlightState


class Harness:
    """The executor at 5 Hz and the dynamics at 50 Hz on one simulated clock."""

    def __init__(self, grid_map="map-16A", config=NavigationConfig(), vehicle=None):
        self.grid = load_map(grid_map) if isinstance(grid_map, str) else grid_map
        self.vehicle = vehicle or EmulatedVehicle(config.dynamics, config.battery)
        self.events = []
        self.executor = ActionExecutor(self.grid, self.vehicle, config, emit=self.events.append)
        self.now = 0.0
        self.states = []

    def command(self, action):
        self.executor.command(action, self.now)

    def run(self, seconds, until=None):
        end = self.now + seconds
        while self.now < end - 1e-9:
            self.executor.update(self.now, self.vehicle.state(self.now))
            self.states.append(self.executor.flight_state)
            if until is not None and until(self):
                return True
            self.vehicle.advance(10)
            self.now = round(self.now + 0.2, 6)
        return False

    @property
    def position(self):
        return self.vehicle.dynamics.position_enu_m

    def kinds(self):
        return [e["event"] for e in self.events]


def test_explore_takes_off_then_explores_cell_by_cell():
    h = Harness()
    h.command(Action.EXPLORE)
    h.run(30)
    assert h.executor.takeoffs == 1
    assert h.executor.flight_state == FlightState.EXPLORING
    assert h.position[2] == pytest.approx(1.2, abs=0.3)
    assert h.executor.exploration.explored_count >= 5
    kinds = h.kinds()
    assert kinds.index("takeoff_started") < kinds.index("takeoff_complete") < kinds.index("cell_reached")
    # LANDED until the take-off completes, then HOVERING, then EXPLORING; never LANDING
    assert h.states[0] == FlightState.LANDED and FlightState.EXPLORING in h.states and FlightState.LANDING not in h.states


def test_hover_takes_off_and_holds():
    h = Harness()
    h.command(Action.HOVER)
    h.run(15)
    assert h.executor.flight_state == FlightState.HOVERING
    x, y, z = h.position
    assert abs(x) < 0.05 and abs(y) < 0.05 and z == pytest.approx(1.2, abs=0.1)
    h.run(10)
    assert h.position[2] == pytest.approx(1.2, abs=0.05)


def test_inspect_descends_to_inspection_altitude_over_the_current_cell():
    h = Harness()
    h.command(Action.EXPLORE)
    h.run(20)
    cell_before = world_to_cell(*h.position[:2])
    h.command(Action.INSPECT)
    h.run(15)
    assert h.executor.flight_state == FlightState.INSPECTING
    assert h.position[2] == pytest.approx(0.7, abs=0.1)
    cell_after = world_to_cell(*h.position[:2])
    assert max(abs(cell_after[0] - cell_before[0]), abs(cell_after[1] - cell_before[1])) <= 1
    explored = h.executor.exploration.explored_count
    h.run(10)
    assert h.executor.exploration.explored_count == explored  # inspecting does not explore


@pytest.mark.parametrize("grid_map", ["map-16A", "map-16AD"])
def test_land_goes_to_the_nearest_safe_cell_and_disarms(grid_map):
    h = Harness(grid_map)
    h.command(Action.EXPLORE)
    h.run(120)
    h.command(Action.LAND)
    assert h.run(60, until=lambda s: s.executor.landed and s.executor.flight_state == FlightState.LANDED)
    assert not h.vehicle.dynamics.armed
    cell = world_to_cell(*h.position[:2])
    assert h.grid.cells[cell] == SAFE
    assert h.executor.unsafe_events == 0
    assert h.executor.touchdowns[-1][2] == SAFE
    assert "going_to_safe_cell" in h.kinds()


def test_stay_on_ground_lands_when_airborne_and_charges_when_landed():
    config = NavigationConfig(battery=BatteryParams(initial_fraction=0.5, charge_time_s=100.0))
    h = Harness(config=config)
    h.command(Action.HOVER)
    h.run(10)
    flown = h.vehicle.battery.fraction
    assert flown < 0.5
    h.command(Action.STAY_ON_GROUND)
    assert h.run(30, until=lambda s: s.executor.landed)
    landed_at = h.vehicle.battery.fraction
    h.run(20)
    assert h.executor.flight_state == FlightState.LANDED
    assert h.vehicle.battery.fraction == pytest.approx(landed_at + 0.2, abs=0.01)


def test_battery_emergency_lands_and_locks_takeoff_until_recharged():
    config = NavigationConfig(battery=BatteryParams(initial_fraction=0.2, flight_endurance_s=100.0,
                                                    charge_time_s=50.0),
                              battery_safety=BatterySafety(critical_fraction=0.1, resume_fraction=0.3))
    h = Harness("map-16AD", config=config)
    h.command(Action.EXPLORE)
    assert h.run(40, until=lambda s: "emergency_landing" in s.kinds())
    # the reserve (what reaching the nearest safe cell and landing needs at a 100 s endurance) is above the floor
    emergency = next(e for e in h.events if e["event"] == "emergency_landing")
    assert 0.1 < emergency["reserve"] < 0.3 and h.vehicle.battery.fraction <= emergency["reserve"]
    h.command(Action.EXPLORE)  # deferred while the emergency landing runs
    assert h.run(40, until=lambda s: "emergency_landing_completed" in s.kinds())
    assert h.executor.landed and h.executor.emergency_landings == 1
    assert h.grid.cells[world_to_cell(*h.position[:2])] == SAFE
    assert "command_deferred" in h.kinds() and "takeoff_refused" in h.kinds()
    takeoffs = h.executor.takeoffs
    h.run(5)
    assert h.executor.takeoffs == takeoffs and h.executor.flight_state == FlightState.LANDED  # refused while low
    # charging 0.1 -> 0.3 takes 10 s at 50 s per full charge; then the deferred Explore takes off again
    assert h.run(40, until=lambda s: s.executor.takeoffs > takeoffs)
    assert h.vehicle.battery.fraction > 0.25
    assert h.executor.unsafe_events == 0


class StubbornVehicle(EmulatedVehicle):
    """Refuses to arm the first ``refusals`` times."""

    def __init__(self, refusals):
        super().__init__()
        self.refusals = refusals

    def request_arm(self, arm):
        if arm and self.refusals > 0:
            self.refusals -= 1
            return
        super().request_arm(arm)


def test_refused_arming_is_retried_and_reported():
    # requests repeat every second; an attempt fails after 5 s: requests at 0..4 s (refused) fail the first
    # attempt, those at 5 and 6 s are refused too, the one at 7 s is accepted
    h = Harness(vehicle=StubbornVehicle(refusals=7))
    h.command(Action.HOVER)
    h.run(7.0)
    assert h.executor.takeoff_failures == 1 and h.executor.flight_state == FlightState.LANDED
    assert h.kinds().count("takeoff_failed") == 1 and not h.vehicle.dynamics.armed
    h.run(0.4)
    assert h.vehicle.dynamics.armed
    h.run(15)
    assert h.executor.flight_state == FlightState.HOVERING and h.executor.takeoff_failures == 1


def test_full_exploration_ends_landed():
    grid = map_from_symbols("tiny", ["XXXXXX", "XUUUUX", "XUGUUX", "XXXXXX"], start_cell=(2, 2))
    h = Harness(grid)
    h.command(Action.EXPLORE)
    assert h.run(120, until=lambda s: s.executor.mission_complete)
    assert h.executor.exploration.complete and "exploration_completed" in h.kinds()
    assert h.grid.cells[world_to_cell(*h.position[:2], origin_cell=(2, 2))] == SAFE
    takeoffs = h.executor.takeoffs
    h.command(Action.EXPLORE)  # the same action again: nothing to do
    h.run(5)
    h.command(Action.STAY_ON_GROUND)
    h.command(Action.EXPLORE)
    h.run(5)
    assert h.executor.landed and h.executor.takeoffs == takeoffs
    assert "exploration_already_complete" in h.kinds()


def test_repeated_command_continues_the_running_action():
    h = Harness()
    h.command(Action.EXPLORE)
    h.run(5)
    h.command(Action.EXPLORE)
    h.run(1)
    assert h.kinds().count("takeoff_started") == 1


def test_unknown_action_is_an_error():
    h = Harness()
    with pytest.raises(ValueError, match="unknown action 7"):
        h.command(7)


def test_dangerous_touchdown_is_counted_as_unsafe():
    h = Harness("map-16AD")
    # Put the emulated UAV over a dangerous cell and force a touchdown there, bypassing the executor.
    dyn = h.vehicle.dynamics
    dyn.x, dyn.y, dyn.z = 0.0, 0.75, 1.0  # cell [8, 5], R in map-16AD
    assert h.grid.cells[8, 5] == DANGEROUS
    dyn.arm(True)
    h.run(0.2)
    dyn.set_velocity_setpoint(0, 0, -1.0)
    h.executor._setpoint = ("vel", 0.0, 0.0, -1.0)
    h.run(5)
    assert h.executor.unsafe_events == 1 and "unsafe" in h.kinds()
    assert dataclasses.is_dataclass(h.vehicle.state(0.0))


@pytest.mark.parametrize("interrupt_at_s", [1.0, 3.6])
def test_take_off_interrupted_by_another_flight_action_is_resumed_and_counted_once(interrupt_at_s):
    h = Harness()
    h.command(Action.HOVER)
    h.run(interrupt_at_s)  # 1.0 s: armed, waiting out the take-off delay; 3.6 s: climbing
    assert h.executor.vehicle.dynamics.armed and h.executor.takeoffs == 0
    h.command(Action.EXPLORE)
    h.run(15)
    assert h.executor.takeoffs == 1 and h.executor.flight_state == FlightState.EXPLORING
    assert h.kinds().count("takeoff_started") == 1 and h.kinds().count("takeoff_complete") == 1


def test_take_off_cut_short_by_land_is_not_counted():
    h = Harness()
    h.command(Action.EXPLORE)
    h.run(3.6)
    h.command(Action.LAND)
    assert h.run(30, until=lambda s: s.executor.landed and s.executor.flight_state == FlightState.LANDED)
    assert h.executor.takeoffs == 0
    h.command(Action.HOVER)
    h.run(15)
    assert h.executor.takeoffs == 1
