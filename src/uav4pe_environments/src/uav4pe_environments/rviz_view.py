"""The rviz mission view of any map: where the map, its status line and its legend go, and an rviz configuration
whose top-down camera frames them.

The harnesses put the world origin of the ``map`` frame at the map's own start cell (a row increase is -x, a
column increase is -y; ``geometry.cell_to_world``), so a map whose start is not cell (8, 8), or that is not
16x16, lies elsewhere around the origin. :func:`layout` says where everything is drawn (the navigation's rviz
markers use it) and :func:`view_config` writes the shipped ``rviz/uav4pe.rviz`` with the grid, the camera centre
and the zoom of that map, plus an Image display of the camera as the vision node annotates it
(``uav4pe_vision/image``, relative: in the mission's namespace; in every mode, the real camera's too).

    python -m uav4pe_environments.rviz_view --map MAP [--write FILE]    # write the view, else start rviz on it

In the launch files rviz is started through this module (``rviz:=true``), so the view always fits the mission's
map, 32x32 included.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import pathlib
import sys
from typing import Optional, Sequence, Tuple

import yaml

from uav4pe_environments import geometry, resources
from uav4pe_environments.maps import GridMap, MapError, load_map

#: the render area of the shipped window (1260 x 1000, less the left dock with the camera image), in pixels
VIEW_PX = (880, 860)
CAMERA_TOPIC = "uav4pe_vision/image"
LEGEND_ROWS = 7          # the legend's entries (the navigation's ros_conversions.LEGEND)
LEGEND_CHARS = 19        # its longest label, "target (once found)"
STATUS_LINES = 2
STATUS_CHARS = 56        # the longest status line
CHAR_WIDTH = 0.6         # text width per character, in text heights (rviz's default font)


@dataclasses.dataclass(frozen=True)
class Layout:
    """World (map frame) positions of the mission view of one map, in metres."""

    text_height_m: float
    status_xy: Tuple[float, float]         # centre of the status text, above the top row
    legend_xy: Tuple[float, float]         # first swatch of the legend, right of the last column
    centre_xy: Tuple[float, float]         # centre of everything drawn
    size_m: Tuple[float, float]            # extent of everything drawn: along x (screen up), along y (screen across)


def layout(grid: GridMap) -> Layout:
    rows, cols = grid.shape
    size = grid.cell_size_m

    def centre(row: float, col: float) -> Tuple[float, float]:
        return geometry.cell_to_world(row, col, cell_size_m=size, origin_cell=grid.start_cell)

    height = max(0.05, 0.03 * size * max(rows, cols))
    x_top = centre(0, 0)[0] + size / 2           # top edge of the map (screen up is +x)
    x_bottom = centre(rows - 1, 0)[0] - size / 2
    y_left = centre(0, 0)[1] + size / 2          # left edge (screen right is -y)
    y_right = centre(0, cols - 1)[1] - size / 2
    status = (x_top + (STATUS_LINES / 2.0 + 0.5) * height, (y_left + y_right) / 2)
    legend = (x_top - size / 2, y_right - 1.5 * height)
    legend_right = legend[1] - height - CHAR_WIDTH * height * LEGEND_CHARS
    status_half = CHAR_WIDTH * height * STATUS_CHARS / 2
    top = x_top + (STATUS_LINES + 1.0) * height
    left = max(y_left, status[1] + status_half)
    right = min(legend_right, status[1] - status_half)
    return Layout(height, status, legend, ((top + x_bottom) / 2, (left + right) / 2), (top - x_bottom, left - right))


def legend_entry_xy(grid_layout: Layout, index: int, label: str) -> Tuple[Tuple[float, float], Tuple[float, float]]:
    """(swatch centre, label centre) of the legend's entry ``index``: rviz centres a text on its position, so the
    label's centre is half its width right of the swatch."""
    x = grid_layout.legend_xy[0] - 1.6 * grid_layout.text_height_m * index
    return ((x, grid_layout.legend_xy[1]),
            (x, grid_layout.legend_xy[1] - grid_layout.text_height_m
             - CHAR_WIDTH * grid_layout.text_height_m * len(label) / 2))


def view_config(grid: GridMap, base: Optional[pathlib.Path] = None, view_px: Sequence[int] = VIEW_PX) -> str:
    """The rviz configuration (YAML text) of the shipped view, fitted to ``grid``."""
    base = base or resources.find("uav4pe_environments", "rviz", "uav4pe.rviz")
    config = yaml.safe_load(pathlib.Path(base).read_text(encoding="utf-8"))
    manager = config["Visualization Manager"]
    rows, cols = grid.shape
    view = layout(grid)
    centre_x, centre_y = geometry.cell_to_world((rows - 1) / 2.0, (cols - 1) / 2.0, cell_size_m=grid.cell_size_m,
                                                origin_cell=grid.start_cell)
    for display in manager["Displays"]:
        if display.get("Class") == "rviz/Grid":
            display["Cell Size"] = float(grid.cell_size_m)
            display["Plane Cell Count"] = int(max(rows, cols))
            display["Offset"] = {"X": float(centre_x), "Y": float(centre_y), "Z": -0.02}
    if not any(d.get("Class") == "rviz/Image" for d in manager["Displays"]):
        manager["Displays"].append({"Class": "rviz/Image", "Name": "Camera", "Enabled": True,
                                    "Image Topic": CAMERA_TOPIC, "Transport Hint": "raw", "Queue Size": 2,
                                    "Max Value": 1, "Min Value": 0, "Median window": 5, "Normalize Range": True,
                                    "Unreliable": False, "Value": True})
    current = manager["Views"]["Current"]
    current["X"], current["Y"] = float(view.centre_xy[0]), float(view.centre_xy[1])
    extent_up, extent_across = view.size_m
    current["Scale"] = float(round(0.92 * min(view_px[1] / extent_up, view_px[0] / extent_across), 2))
    return yaml.safe_dump(config, sort_keys=False)


def write_view(grid: GridMap, out: Optional[pathlib.Path] = None) -> pathlib.Path:
    """Write the map's view (default ``$ROS_HOME/rviz/<map>.rviz``, the folder made) and return its path."""
    if out is None:
        home = pathlib.Path(os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")))
        out = home / "rviz" / ("%s.rviz" % grid.name)
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name("." + out.name + ".tmp")
    tmp.write_text(view_config(grid), encoding="utf-8")
    os.replace(tmp, out)
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="rviz_view", description=__doc__.split("\n\n")[0])
    parser.add_argument("--map", default="map-16A", help="map name or .map file (map-16A)")
    parser.add_argument("--write", metavar="FILE", help="only write the configuration to FILE")
    args, rest = parser.parse_known_args(argv)   # roslaunch adds __name:= and __log:= arguments
    try:
        grid = load_map(args.map)
    except MapError as err:
        print("rviz_view: error: %s" % err, file=sys.stderr)
        return 2
    path = write_view(grid, pathlib.Path(args.write) if args.write else None)
    if args.write:
        print(path)
        return 0
    os.execvp("rviz", ["rviz", "-d", str(path)] + [a for a in rest if not a.startswith("__")])
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main())
