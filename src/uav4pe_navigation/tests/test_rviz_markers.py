"""The rviz view's markers: cells at the map's own start cell, a legend, the status with action and belief."""
import pytest
import yaml

from uav4pe_environments import rviz_view
from uav4pe_environments.maps import load_map, map_from_symbols
from uav4pe_navigation import ros_conversions as conv

WIDE = map_from_symbols("wide", ["XXXXXXXXXX", "XUUUUUUUUX", "XUGGGUUUTX", "XUGGGUUUUX", "XUGGGUURRX", "XXXXXXXXXX"],
                        start_cell=(3, 3))


def _cells(markers):
    return next(m for m in markers.markers if m.ns == "cells")


@pytest.mark.parametrize("grid", [load_map("map-16A"), WIDE], ids=["map-16A", "wide"])
def test_cells_are_drawn_around_the_maps_own_start_cell(grid):
    markers = conv.mission_markers(grid, grid.target_cells()[0], False, (0.0, 0.0, 1.2), "status", None)
    cells = _cells(markers)
    rows, cols = grid.shape
    start = cells.points[grid.start_cell[0] * cols + grid.start_cell[1]]
    assert (start.x, start.y) == (0.0, 0.0)   # where the UAV starts in every harness
    corner = cells.points[0]
    assert (corner.x, corner.y) == pytest.approx((grid.cell_size_m * grid.start_cell[0],
                                                  grid.cell_size_m * grid.start_cell[1]))
    message = conv.map_message(grid, None)
    assert (message.origin.position.x, message.origin.position.y) == (corner.x, corner.y)
    legend = [m for m in markers.markers if m.ns == "legend"]
    assert [m.text for m in legend if m.text] == [label for _rgb, label in conv.LEGEND]
    right_edge = min(p.y for p in cells.points)
    assert all(m.pose.position.y < right_edge for m in legend)   # beside the map, not over it


def test_status_names_the_action_and_the_most_likely_state():
    text = conv.status_text(2, 0.421, 0.87, True, action=3, belief=[0.1, 0.05, 0.15, 0.6, 0.1])
    assert text == ("EXPLORING | action Inspect | belief Inspecting 0.60\n"
                    "explored 42.1 % | battery 87 % | target found")
    assert conv.status_text(0, 0.0, 1.0, False) == "LANDED\nexplored 0.0 % | battery 100 % | target not found"


def test_the_view_config_fits_the_map_and_shows_the_camera():
    for grid in (load_map("map-16A"), WIDE):
        config = yaml.safe_load(rviz_view.view_config(grid))["Visualization Manager"]
        view = config["Views"]["Current"]
        layout = rviz_view.layout(grid)
        assert (view["X"], view["Y"]) == pytest.approx(layout.centre_xy)
        up, across = layout.size_m
        assert view["Scale"] * up <= rviz_view.VIEW_PX[1] and view["Scale"] * across <= rviz_view.VIEW_PX[0]
        grid_display = next(d for d in config["Displays"] if d["Class"] == "rviz/Grid")
        assert grid_display["Plane Cell Count"] == max(grid.shape)
        assert any(d["Class"] == "rviz/Image" and d["Image Topic"] == rviz_view.CAMERA_TOPIC for d in config["Displays"])
