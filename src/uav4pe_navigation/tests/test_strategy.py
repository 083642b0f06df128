"""The exploration strategy: the as-run 2022 check numbers, the intended-code numbers, the paper variant."""
import numpy as np
import pytest

from uav4pe_environments.maps import load_map, map_from_symbols
from uav4pe_navigation.strategy import (AS_RUN_DIRECTIONS, ExplorationMap, ExplorationStrategy, ideal_exploration,
                                        make_strategy, nearest_safe_path, shortest_path)

# original-framework.md 2.4: moves to 100 %, move on which T is reached, moves over R cells.
AS_RUN = {"map-16A": (175, 138), "map-16AD": (166, 101), "map-16B": (175, 170), "map-16BD": (166, 163)}
INTENDED = {"map-16A": (177, 136), "map-16AD": (161, 102), "map-16B": (177, 168), "map-16BD": (161, 158)}


@pytest.mark.parametrize("name", sorted(AS_RUN))
def test_as_run_strategy_reproduces_the_2022_check_numbers(name):
    run = ideal_exploration(load_map(name), make_strategy("as_run"))
    assert (run["moves"], run["target_move"]) == AS_RUN[name]
    assert run["moves_over_dangerous"] == 4
    assert run["path"][1] == (7, 7)  # the logs' first move: "Moving to un-explored cell: [7, 7]"


@pytest.mark.parametrize("name", sorted(INTENDED))
def test_intended_2022_code_with_n_cell_probing(name):
    run = ideal_exploration(load_map(name), ExplorationStrategy(AS_RUN_DIRECTIONS, ray_search=True))
    assert (run["moves"], run["target_move"]) == INTENDED[name]


def test_paper_strategy_explores_north_then_west_first():
    grid = load_map("map-16A")
    strategy = make_strategy("paper")
    exploration = ExplorationMap(grid)
    # From [8,8] no adjacent cell is explorable; at n = 2 north ([6,8]) is: one step north.
    assert strategy.next_cell(exploration, (8, 8)) == (7, 8)
    exploration.mark_reached((6, 8))
    exploration.mark_reached((7, 8))
    # north of [7,8] is explored now; west ([7,7]) is G; south is G; east [7,9] is G ... at n = 2 north is [5,8]
    assert strategy.next_cell(exploration, (7, 8)) == (6, 8)
    run = ideal_exploration(grid, strategy)
    assert run["moves"] < 175 and run["target_move"] < 138
    cells = grid.cells
    assert all(cells[c] != -2 for c in run["path"])


def test_every_move_is_one_cell_and_never_onto_a_boundary():
    for name in ("map-16A", "map-16BD"):
        grid = load_map(name)
        for variant in ("paper", "as_run"):
            path = ideal_exploration(grid, make_strategy(variant))["path"]
            for a, b in zip(path, path[1:]):
                assert max(abs(a[0] - b[0]), abs(a[1] - b[1])) == 1
                assert grid.cells[b] != -2


def test_blocked_diagonal_uses_a_path_around_interior_walls():
    grid = map_from_symbols("walls", ["XXXXXX", "XUUUUX", "XXXXUX", "XGUUUX", "XXXXXX"], start_cell=(3, 1))
    run = ideal_exploration(grid, make_strategy("as_run"))
    for a, b in zip(run["path"], run["path"][1:]):
        assert grid.cells[b] != -2
    assert run["moves"] >= grid.explorable_count


def test_marking_and_completion():
    grid = map_from_symbols("tiny", ["XXXX", "XGTX", "XXXX"], start_cell=(1, 1))
    exploration = ExplorationMap(grid)
    assert exploration.mark_reached((1, 1)) == (False, False)
    assert exploration.mark_reached((1, 2)) == (True, True)
    assert exploration.complete and exploration.target_found and exploration.fraction == 1.0
    assert exploration.mark_reached((1, 2)) == (False, False)
    assert exploration.log_text() == "XXXX\nXGxX\nXXXX"
    assert make_strategy("paper").next_cell(exploration, (1, 1)) == (1, 1)


def test_nearest_safe_path_prefers_fewest_moves():
    grid = load_map("map-16AD")
    path = nearest_safe_path(grid.cells, grid.cells == 0, (3, 3))
    assert path[0] == (3, 3) and path[-1] == (7, 7) and len(path) == 5
    assert shortest_path(grid.cells, (1, 1), [(1, 1)]) == [(1, 1)]


def test_unknown_variant_and_bad_position():
    with pytest.raises(ValueError, match="unknown strategy variant 'spiral'"):
        make_strategy("spiral")
    with pytest.raises(ValueError, match="not a valid cell"):
        make_strategy("paper").next_cell(ExplorationMap(load_map("map-16A")), (0, 0))
    assert np.count_nonzero(load_map("map-16A").cells > 0) == 164
