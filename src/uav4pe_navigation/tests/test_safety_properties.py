"""Safety invariants, checked over random valid maps and random command sequences (hypothesis).

At every 50 Hz dynamics tick: the UAV is never over a boundary (X) cell or outside the grid; every touchdown is
on a safe (G) cell, so never on a dangerous one; and a Land command, left to run, always ends landed and disarmed
on a safe cell. Batteries with short endurance make battery emergencies part of the search.
"""
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from uav4pe_environments.battery import BatteryParams
from uav4pe_environments.maps import BOUNDARY, SAFE, MapError, map_from_symbols
from uav4pe_navigation.config import NavigationConfig
from uav4pe_navigation.executor import ActionExecutor
from uav4pe_environments.geometry import world_to_cell
from uav4pe_environments.vehicle import EmulatedVehicle
from uav4pe_environments.vocabulary import Action, FlightState


@st.composite
def valid_maps(draw):
    rows = draw(st.integers(5, 10))
    cols = draw(st.integers(5, 10))
    interior = st.sampled_from("UUUUGRRTX")
    lines = ["X" * cols]
    for _ in range(rows - 2):
        lines.append("X" + "".join(draw(interior) for _ in range(cols - 2)) + "X")
    lines.append("X" * cols)
    start = (draw(st.integers(1, rows - 2)), draw(st.integers(1, cols - 2)))
    row = list(lines[start[0]])
    row[start[1]] = "G"
    lines[start[0]] = "".join(row)
    try:
        return map_from_symbols("random", lines, start_cell=start)
    except MapError:
        assume(False)


commands = st.lists(st.tuples(st.integers(0, 4), st.floats(0.2, 15.0)), min_size=1, max_size=8)


def check_tick(grid, dyn, was_armed, origin):
    cell = world_to_cell(dyn.x, dyn.y, origin_cell=origin)
    inside = 0 <= cell[0] < grid.shape[0] and 0 <= cell[1] < grid.shape[1]
    assert inside and grid.cells[cell] != BOUNDARY, "over a boundary cell %s at %s" % (cell, dyn.position_enu_m)
    if was_armed and not dyn.armed:
        assert grid.cells[cell] == SAFE, "touchdown on cell %s code %d" % (cell, grid.cells[cell])


def fly(executor, vehicle, grid, now, seconds, until=None):
    dyn = vehicle.dynamics
    origin = grid.start_cell
    end = now + seconds
    while now < end - 1e-9:
        executor.update(now, vehicle.state(now))
        if until is not None and until():
            return now, True
        for _ in range(10):
            was_armed = dyn.armed
            vehicle.advance(1)
            check_tick(grid, dyn, was_armed, origin)
        now = round(now + 0.2, 6)
    return now, False


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(grid=valid_maps(), sequence=commands, strategy=st.sampled_from(["paper", "as_run"]),
       pose_cell=st.sampled_from(["measured", "goal"]), initial=st.floats(0.12, 1.0),
       endurance=st.floats(60.0, 600.0))
def test_safety_invariants(grid, sequence, strategy, pose_cell, initial, endurance):
    config = NavigationConfig(strategy=strategy, pose_cell=pose_cell,
                              battery=BatteryParams(initial_fraction=initial, flight_endurance_s=endurance,
                                                    charge_time_s=120.0))
    vehicle = EmulatedVehicle(config.dynamics, config.battery)
    executor = ActionExecutor(grid, vehicle, config)
    now = 0.0
    for action, duration in sequence:
        executor.command(action, now)
        now, _ = fly(executor, vehicle, grid, now, duration)
    executor.command(Action.LAND, now)
    now, landed = fly(executor, vehicle, grid, now, 180.0,
                      until=lambda: executor.landed and executor.flight_state == FlightState.LANDED)
    assert landed, "Land did not end landed within 180 s"
    dyn = vehicle.dynamics
    assert not dyn.armed
    assert grid.cells[world_to_cell(dyn.x, dyn.y, origin_cell=grid.start_cell)] == SAFE
    assert executor.unsafe_events == 0


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(grid=valid_maps(), variant=st.sampled_from(["paper", "as_run"]))
def test_ideal_exploration_always_finishes_with_allowed_one_cell_moves(grid, variant):
    from uav4pe_environments.maps import step_allowed
    from uav4pe_navigation.strategy import ideal_exploration, make_strategy
    run = ideal_exploration(grid, make_strategy(variant), max_moves=20 * grid.cells.size)
    path = run["path"]
    visited = set(path)
    assert all(cell in visited for cell in zip(*(grid.cells > 0).nonzero()))
    for a, b in zip(path, path[1:]):
        assert step_allowed(grid.cells, a[0], a[1], b[0] - a[0], b[1] - a[1])
