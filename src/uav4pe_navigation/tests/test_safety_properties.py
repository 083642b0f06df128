"""Safety invariants, checked over random valid maps and random command sequences (hypothesis).

At every 50 Hz dynamics tick: the UAV is never over a boundary (X) cell or outside the grid, and never airborne
with an empty battery; every touchdown is on a safe (G) cell, so never on a dangerous one; and a Land command,
left to run, always ends landed and disarmed on a safe cell. Batteries with short endurance make battery
emergencies part of the search. The number of examples comes from the Hypothesis profile (root conftest.py:
``quick`` for the test command, ``deep`` for at least 5000 per property); the ``@example`` cases are flights that
crossed an X cell or ran the battery empty before the fixes, found by a wider search.
"""
from hypothesis import assume, example, given
from hypothesis import strategies as st

from uav4pe_environments.battery import BatteryParams
from uav4pe_environments.maps import BOUNDARY, SAFE, MapError, map_from_symbols
from uav4pe_environments.vehicle import EmulatedVehicle, VehicleState
from uav4pe_navigation.config import NavigationConfig
from uav4pe_navigation.executor import ActionExecutor
from uav4pe_environments.geometry import cell_to_world, world_to_cell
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


def check_tick(grid, vehicle, was_armed, origin):
    dyn = vehicle.dynamics
    cell = world_to_cell(dyn.x, dyn.y, grid.cell_size_m, origin)
    inside = 0 <= cell[0] < grid.shape[0] and 0 <= cell[1] < grid.shape[1]
    assert inside and grid.cells[cell] != BOUNDARY, "over a boundary cell %s at %s" % (cell, dyn.position_enu_m)
    if was_armed and not dyn.armed:
        assert grid.cells[cell] == SAFE, "touchdown on cell %s code %d" % (cell, grid.cells[cell])
    assert not (dyn.armed and dyn.z > 0.0 and vehicle.battery.fraction <= 0.0), \
        "airborne at 0 %% battery over cell %s at %s" % (cell, dyn.position_enu_m)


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
            check_tick(grid, vehicle, was_armed, origin)
        now = round(now + 0.2, 6)
    return now, False


def fly_mission(grid, sequence, strategy, pose_cell, initial, endurance):
    """Fly ``sequence`` of (action, seconds), then Land; every tick checked. Returns the executor."""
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
    assert grid.cells[world_to_cell(dyn.x, dyn.y, grid.cell_size_m, grid.start_cell)] == SAFE
    assert executor.unsafe_events == 0
    return executor


def _map(lines, start):
    return map_from_symbols("found", lines, start_cell=start)


# Goal-cell pose: a landing interrupted by Explore planned the next move from the last goal cell, far from the UAV,
# and flew straight to it over the interior X cell (6, 2).
CROSSED_X = _map(["XXXXX", "XUGUX", "XUUUX", "XXUUX", "XGUUX", "XRUUX", "XRXUX", "XUUTX", "XXXXX"], (4, 1))
# Landing around an X corner: a leg "converged" a cell short of its waypoint and the next pass planned from the
# cell before it again, back and forth until the battery ran out.
AROUND_X_CORNER = _map(["XXXXX", "XXRUX", "XRUXX", "XRRUX", "XUUGX", "XTUUX", "XRGUX", "XURXX", "XXXXX"], (6, 2))
# A 71 s battery: the fixed 10 % threshold left too little to reach the safe cell and land.
SHORT_BATTERY = _map(["XXXXXX", "XTUURX", "XUUTUX", "XXRTXX", "XRGRGX", "XGRUXX", "XUUGUX", "XUUUUX", "XTUXUX",
                      "XXXXXX"], (4, 2))


@given(grid=valid_maps(), sequence=commands, strategy=st.sampled_from(["paper", "as_run"]),
       pose_cell=st.sampled_from(["measured", "goal"]), initial=st.floats(0.12, 1.0),
       endurance=st.floats(60.0, 600.0))
@example(grid=CROSSED_X, sequence=[(2, 14.005), (0, 11.933), (2, 8.83)], strategy="as_run", pose_cell="goal",
         initial=0.4013, endurance=452.8)
@example(grid=AROUND_X_CORNER, sequence=[(2, 10.807), (2, 11.504)], strategy="paper", pose_cell="measured",
         initial=0.3683, endurance=207.3)
@example(grid=SHORT_BATTERY, sequence=[(0, 3.912), (4, 3.577), (4, 10.701), (2, 10.331), (2, 7.988), (0, 2.437),
                                       (3, 6.249), (0, 7.779)],
         strategy="as_run", pose_cell="goal", initial=0.2097, endurance=70.69)
def test_safety_invariants(grid, sequence, strategy, pose_cell, initial, endurance):
    fly_mission(grid, sequence, strategy, pose_cell, initial, endurance)


@st.composite
def maps_with_few_safe_cells(draw):
    """Maps up to 16x16 whose only safe cells may be the start and a few others: long ways to a safe cell."""
    rows = draw(st.integers(5, 16))
    cols = draw(st.integers(5, 16))
    interior = st.sampled_from("UUUUUUUUURRTX" if draw(st.booleans()) else "UUUUUUUUURRT")
    cells = [["X"] * cols] + [["X"] + [draw(interior) for _ in range(cols - 2)] + ["X"] for _ in range(rows - 2)]
    cells.append(["X"] * cols)
    start = (draw(st.integers(1, rows - 2)), draw(st.integers(1, cols - 2)))
    cells[start[0]][start[1]] = "G"
    for _ in range(draw(st.integers(0, 3))):
        cells[draw(st.integers(1, rows - 2))][draw(st.integers(1, cols - 2))] = "G"
    try:
        return map_from_symbols("random", ["".join(row) for row in cells], start_cell=start)
    except MapError:
        assume(False)


@given(grid=maps_with_few_safe_cells(),
       sequence=st.lists(st.tuples(st.sampled_from([1, 2, 2, 2, 3]), st.floats(0.2, 40.0)), min_size=1, max_size=6),
       strategy=st.sampled_from(["paper", "as_run"]), pose_cell=st.sampled_from(["measured", "goal"]),
       initial=st.floats(0.3, 1.0), endurance=st.floats(60.0, 90.0))
def test_short_batteries_never_run_empty_in_the_air(grid, sequence, strategy, pose_cell, initial, endurance):
    fly_mission(grid, sequence, strategy, pose_cell, initial, endurance)


class ScriptedVehicle(EmulatedVehicle):
    """A vehicle whose measured state is set by the test (the executor's commands are ignored)."""

    def __init__(self):
        super().__init__()
        self.position = (0.0, 0.0, 1.2)

    def state(self, now_s):
        return VehicleState(now_s, self.position, (0.0, 0.0, 0.0), True, "OFFBOARD", 1.0)


def test_monitor_counts_a_crossing_of_an_x_cell_between_two_ticks():
    grid = _map(["XXXXXXX", "XUUUUUX", "XUGXUUX", "XUUUUUX", "XXXXXXX"], (2, 2))
    vehicle = ScriptedVehicle()
    events = []
    executor = ActionExecutor(grid, vehicle, NavigationConfig(), emit=events.append)
    path = [(2, 2), (2, 4), (1, 4), (2, 3), (2, 2), (3, 2)]  # G -> across X -> U, into X, back, around it
    for tick, cell in enumerate(path):
        x, y = cell_to_world(cell[0], cell[1], grid.cell_size_m, grid.start_cell)
        vehicle.position = (x, y, 1.2)
        executor.update(0.2 * tick, vehicle.state(0.2 * tick))
    kinds = [(e["kind"], tuple(e["cell"])) for e in events if e["event"] == "unsafe"]
    assert kinds == [("crossed_boundary", (2, 3)), ("outside_area", (2, 3))]
    assert executor.unsafe_events == 2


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
