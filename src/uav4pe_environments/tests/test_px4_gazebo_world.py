"""The Gazebo world generator, checked structurally: valid XML, one tile per cell with its type's colour, and
the ArUco marker (the right pattern) on the target cell."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from uav4pe_environments.gazebo_world import COLOURS, main, marker_bits, world_sdf
from uav4pe_environments.maps import PUBLISHED_MAPS, load_map
from uav4pe_environments.geometry import cell_to_world


def _pose(element):
    return [float(v) for v in element.find("pose").text.split()]


@pytest.mark.parametrize("name", PUBLISHED_MAPS)
def test_world_has_a_tile_per_cell_and_the_marker_on_the_target(name):
    grid = load_map(name)
    root = ET.fromstring(world_sdf(grid))
    assert root.tag == "sdf" and root.get("version") == "1.6"
    tiles = root.findall("./world/model[@name='uav4pe_floor']/link/visual")
    assert len(tiles) == grid.cells.size
    for tile in tiles:
        _, row, col = tile.get("name").split("_")
        row, col = int(row), int(col)
        x, y, z = _pose(tile)[:3]
        assert (x, y) == pytest.approx(cell_to_world(row, col, grid.cell_size_m, grid.start_cell))
        rgb = [float(v) for v in tile.find("material/diffuse").text.split()[:3]]
        assert rgb == pytest.approx(COLOURS[int(grid.cells[row, col])], abs=1e-3)
    (target,) = grid.target_cells()
    marker = root.find("./world/model[@name='aruco_target']")
    assert _pose(marker)[:2] == pytest.approx(cell_to_world(*target, grid.cell_size_m, grid.start_cell))
    modules = marker.findall("link/visual")
    bits = marker_bits()
    assert len(modules) == bits.size == 49
    pattern = np.zeros_like(bits)
    for module in modules:
        _, i, j = module.get("name").split("_")
        pattern[int(i), int(j)] = float(module.find("material/diffuse").text.split()[0]) > 0.5
    assert (pattern == bits).all()
    assert not bits[0].any() and not bits[:, 0].any()          # black border
    xs = [_pose(m)[0] for m in modules]
    assert max(xs) - min(xs) == pytest.approx(0.2 * 6 / 7, abs=1e-3)   # a 0.2 m square of 7 modules


def test_command_line_writes_files_and_rejects_a_bad_map(tmp_path, capsys):
    assert main(["--all", "--out-dir", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.glob("*.world")) == sorted(n + ".world" for n in PUBLISHED_MAPS)
    ET.parse(tmp_path / "map-16B.world")
    assert main(["--map", "no-such-map", "--out", str(tmp_path / "x.world")]) == 2
    assert "unknown map" in capsys.readouterr().err and not (tmp_path / "x.world").exists()
