"""Map files: the four published maps cell for cell, the format round trip, and every validation error."""
import numpy as np
import pytest

from uav4pe_environments import maps
from uav4pe_environments.maps import (BOUNDARY, DANGEROUS, SAFE, TARGET, UNEXPLORED, MapError, format_map,
                                      load_map, map_from_symbols, parse_map)

# The published maps as described in the paper / original navigation code: 16x16, frame of X, G block rows 7-10 x
# cols 7-10, R block rows 7-10 x cols 1-4 (1-6 for the D maps), target at [3,3] (A) or [13,3] (B).
EXPECTED = {"map-16A": ((3, 3), 4, 164), "map-16AD": ((3, 3), 6, 156), "map-16B": ((13, 3), 4, 164),
            "map-16BD": ((13, 3), 6, 156)}


def expected_cells(target, danger_last_col):
    cells = np.full((16, 16), UNEXPLORED, dtype=np.int8)
    cells[0, :] = cells[-1, :] = cells[:, 0] = cells[:, -1] = BOUNDARY
    cells[7:11, 7:11] = SAFE
    cells[7:11, 1:danger_last_col + 1] = DANGEROUS
    cells[target] = TARGET
    return cells


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_published_maps_cell_for_cell(name):
    target, danger_last_col, explorable = EXPECTED[name]
    grid = load_map(name)
    assert grid.name == name and grid.cell_size_m == 0.25 and grid.start_cell == (8, 8)
    assert grid.cells.dtype == np.int8
    np.testing.assert_array_equal(grid.cells, expected_cells(target, danger_last_col))
    assert grid.explorable_count == explorable
    assert grid.count(BOUNDARY) == 60
    assert grid.target_cells() == [target]


def test_available_maps_lists_the_four():
    assert maps.available_maps() == ["map-16A", "map-16AD", "map-16B", "map-16BD"]


def test_format_round_trip(tmp_path):
    grid = load_map("map-16BD")
    path = tmp_path / "copy.map"
    path.write_text(format_map(grid))
    again = load_map(str(path))
    np.testing.assert_array_equal(again.cells, grid.cells)
    assert (again.name, again.start_cell, again.cell_size_m) == (grid.name, grid.start_cell, grid.cell_size_m)


def text(grid_lines, header="name: t\ncell_size_m: 0.25\nstart_cell: 1 1\n"):
    return header + "grid:\n" + "\n".join(grid_lines) + "\n"


GOOD = ["XXXX", "XGUX", "XUUX", "XXXX"]


def test_small_valid_map():
    grid = parse_map(text(GOOD), "t.map")
    assert grid.shape == (4, 4) and grid.explorable_count == 3


@pytest.mark.parametrize("lines, header, message", [
    (["XXXX", "XGUX", "XUUXX", "XXXX"], None, "t.map:7:5: grid row has 5 cells"),
    (["XXXX", "XGQX", "XUUX", "XXXX"], None, "t.map:6:3: unknown cell symbol 'Q'"),
    (["XXXX", "XGUX", "XUUU", "XXXX"], None, "t.map:7:4: the boundary is not closed"),
    (["XXXX", "XUUX", "XUUX", "XXXX"], None, "start_cell [1, 1] is 'U', it must be a safe cell"),
    (["XXXX", "XGGX", "XGRX", "XXXX"], None, "no explorable cell"),
    (["XXXXX", "XGXUX", "XXXUX", "XXXXX"], None, "explorable cell [1, 3] cannot be reached"),
    (GOOD, "name: t\ncell_size_m: -1\nstart_cell: 1 1\n", "t.map:2:1: cell_size_m -1 is out of range [0.1, 2] m"),
    # cells a UAV cannot fly between on one battery, or smaller than the UAV: documented range 0.1 .. 2 m
    (GOOD, "name: t\ncell_size_m: 25\nstart_cell: 1 1\n", "t.map:2:1: cell_size_m 25 is out of range [0.1, 2] m"),
    (GOOD, "name: t\ncell_size_m: 1e308\nstart_cell: 1 1\n", "t.map:2:1: cell_size_m 1e308 is out of range"),
    (GOOD, "name: t\ncell_size_m: 0.05\nstart_cell: 1 1\n", "t.map:2:1: cell_size_m 0.05 is out of range"),
    (GOOD, "name: t\ncell_size_m: nan\nstart_cell: 1 1\n", "t.map:2:1: cell_size_m nan is out of range"),
    (["X" * 101] + ["XG" + "U" * 98 + "X"] + ["X" * 101], None, "the grid is 3x101, more than 100x100 cells"),
    (GOOD, "name: t\ncell_size_m: 0.25\nstart_cell: 9 9\n", "start_cell [9, 9] is outside"),
    (GOOD, "name: t\ncell_size_m: 0.25\nstart_cell: a\n", "t.map:3:1: start_cell must be two integers"),
    (GOOD, "name: t\ncell_size_m: 0.25\n", "missing key 'start_cell'"),
    (GOOD, "name: t\ncolour: red\ncell_size_m: 0.25\nstart_cell: 1 1\n", "t.map:2:1: unknown key 'colour'"),
])
def test_validation_errors_name_line_and_column(lines, header, message):
    with pytest.raises(MapError) as err:
        parse_map(text(lines) if header is None else text(lines, header), "t.map")
    assert message in str(err.value)


def test_no_safe_cell_is_rejected():
    # the start cell must be G, so a map without G fails on the start cell check
    with pytest.raises(MapError, match="must be a safe cell"):
        map_from_symbols("t", ["XXXX", "XUUX", "XUUX", "XXXX"], start_cell=(1, 1))


def test_missing_grid_and_unknown_name(tmp_path):
    with pytest.raises(MapError, match="missing 'grid:'"):
        parse_map("name: a\ncell_size_m: 0.25\nstart_cell: 1 1\n", "a.map")
    with pytest.raises(MapError, match="unknown map 'map-99'.*map-16A"):
        load_map("map-99")
    with pytest.raises(MapError, match="map file not found"):
        load_map(str(tmp_path / "nothing.map"))
