"""Gazebo worlds of the UAV4PE maps, for users who run PX4 SITL with Gazebo (Classic, SDF 1.6).

One static model `uav4pe_floor` holds a 1 cm thick tile per map cell (visual `tile_<row>_<col>`, at the cell's
centre from `uav4pe_environments.geometry`), coloured by cell type: safe green, dangerous red, unexplored sand,
boundary dark grey, the target cell white. The model `aruco_target` lies on the target cell: the ArUco marker
(OpenCV `DICT_5X5_250` id 0 by default, the vision node's default; 0.2 m black square) built from 7 x 7 black and
white boxes, so the world needs no texture files. Marker image row 0 points to +x (the map's row -1 direction),
image column 0 to +y.

    python -m uav4pe_environments.gazebo_world --map map-16A --out map-16A.world
    python -m uav4pe_environments.gazebo_world --all --out-dir worlds/
    PX4: PX4_SITL_WORLD=$PWD/map-16A.world make px4_sitl gazebo   (then emulation.launch start_emulator:=false)
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ET
from typing import Dict, Optional, Tuple

import numpy as np

from uav4pe_environments.maps import (BOUNDARY, DANGEROUS, EXPLORED, PUBLISHED_MAPS, SAFE, TARGET, UNEXPLORED,
                                      GridMap, load_map)
from uav4pe_environments.geometry import cell_to_world

TILE_THICKNESS_M = 0.01
COLOURS: Dict[int, Tuple[float, float, float]] = {
    SAFE: (0.10, 0.55, 0.15), DANGEROUS: (0.70, 0.10, 0.10), UNEXPLORED: (0.76, 0.60, 0.42),
    EXPLORED: (0.76, 0.60, 0.42), BOUNDARY: (0.20, 0.20, 0.20), TARGET: (1.0, 1.0, 1.0),
}


def marker_bits(dictionary: str = "DICT_5X5_250", marker_id: int = 0) -> np.ndarray:
    """The marker as a (n+2) x (n+2) array of 1 (white) / 0 (black), border included (OpenCV's pattern)."""
    import cv2
    if not hasattr(cv2.aruco, dictionary):
        raise ValueError("unknown ArUco dictionary %r" % dictionary)
    aruco = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, dictionary))
    modules = aruco.markerSize + 2
    pixels_per_module = 10
    draw = getattr(cv2.aruco, "generateImageMarker", None) or cv2.aruco.drawMarker
    image = draw(aruco, marker_id, modules * pixels_per_module)
    centres = image[pixels_per_module // 2::pixels_per_module, pixels_per_module // 2::pixels_per_module]
    return (centres > 127).astype(np.uint8)


def _box_visual(parent, name, x, y, z, sx, sy, sz, rgb):
    visual = ET.SubElement(parent, "visual", name=name)
    ET.SubElement(visual, "pose").text = "%.4f %.4f %.4f 0 0 0" % (x, y, z)
    box = ET.SubElement(ET.SubElement(visual, "geometry"), "box")
    ET.SubElement(box, "size").text = "%.4f %.4f %.4f" % (sx, sy, sz)
    material = ET.SubElement(visual, "material")
    colour = "%.3f %.3f %.3f 1" % rgb
    for tag in ("ambient", "diffuse"):
        ET.SubElement(material, tag).text = colour
    ET.SubElement(material, "specular").text = "0.05 0.05 0.05 1"
    return visual


def world_sdf(grid: GridMap, dictionary: str = "DICT_5X5_250", marker_id: int = 0,
              marker_length_m: float = 0.2) -> str:
    """The SDF text of the map's world."""
    size = grid.cell_size_m
    if marker_length_m >= size:
        raise ValueError("marker_length_m (%.3f) must be smaller than the cell (%.3f m)" % (marker_length_m, size))
    sdf = ET.Element("sdf", version="1.6")
    world = ET.SubElement(sdf, "world", name="uav4pe_%s" % grid.name)
    for uri in ("model://sun", "model://ground_plane"):
        ET.SubElement(ET.SubElement(world, "include"), "uri").text = uri
    floor = ET.SubElement(world, "model", name="uav4pe_floor")
    ET.SubElement(floor, "static").text = "true"
    link = ET.SubElement(floor, "link", name="tiles")
    rows, cols = grid.cells.shape
    xs, ys = [], []
    for row in range(rows):
        for col in range(cols):
            x, y = cell_to_world(row, col, size, grid.start_cell)
            xs.append(x)
            ys.append(y)
            code = int(grid.cells[row, col])
            if code not in COLOURS:
                raise ValueError("map %s: cell [%d, %d] has unknown code %d" % (grid.name, row, col, code))
            _box_visual(link, "tile_%d_%d" % (row, col), x, y, TILE_THICKNESS_M / 2, size, size, TILE_THICKNESS_M,
                        COLOURS[code])
    collision = ET.SubElement(link, "collision", name="floor")
    ET.SubElement(collision, "pose").text = "%.4f %.4f %.4f 0 0 0" % ((max(xs) + min(xs)) / 2,
                                                                      (max(ys) + min(ys)) / 2, TILE_THICKNESS_M / 2)
    box = ET.SubElement(ET.SubElement(collision, "geometry"), "box")
    ET.SubElement(box, "size").text = "%.4f %.4f %.4f" % (max(xs) - min(xs) + size, max(ys) - min(ys) + size,
                                                          TILE_THICKNESS_M)
    targets = grid.target_cells()
    if targets:
        bits = marker_bits(dictionary, marker_id)
        modules = bits.shape[0]
        module_m = marker_length_m / modules
        tx, ty = cell_to_world(targets[0][0], targets[0][1], size, grid.start_cell)
        marker = ET.SubElement(world, "model", name="aruco_target")
        ET.SubElement(marker, "static").text = "true"
        ET.SubElement(marker, "pose").text = "%.4f %.4f %.4f 0 0 0" % (tx, ty, TILE_THICKNESS_M)
        mlink = ET.SubElement(marker, "link", name="marker")
        half = marker_length_m / 2
        for i in range(modules):
            for j in range(modules):
                rgb = (1.0, 1.0, 1.0) if bits[i, j] else (0.0, 0.0, 0.0)
                _box_visual(mlink, "module_%d_%d" % (i, j), half - (i + 0.5) * module_m, half - (j + 0.5) * module_m,
                            0.0005, module_m, module_m, 0.001, rgb)
    ET.indent(sdf, space="  ")
    return '<?xml version="1.0"?>\n<!-- generated by uav4pe_environments.gazebo_world from %s -->\n%s\n' % (
        grid.name, ET.tostring(sdf, encoding="unicode"))


def write_world(grid: GridMap, path: str, **options) -> None:
    """Write the world file atomically."""
    text = world_sdf(grid, **options)
    tmp = path + ".tmp"
    with open(tmp, "w") as handle:
        handle.write(text)
    os.replace(tmp, path)


def main(argv: Optional[list] = None) -> int:
    parser = argparse.ArgumentParser(prog="uav4pe-gazebo-world", description="Write Gazebo worlds of UAV4PE maps.")
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--map", help="map name or file")
    group.add_argument("--all", action="store_true", help="every published map (%s)" % ", ".join(PUBLISHED_MAPS))
    parser.add_argument("--out", default="", help="output file (with --map; default MAP.world)")
    parser.add_argument("--out-dir", default=".", help="output folder (with --all)")
    parser.add_argument("--dictionary", default="DICT_5X5_250")
    parser.add_argument("--marker-id", type=int, default=0)
    parser.add_argument("--marker-length", type=float, default=0.2, help="black square side, m")
    args = parser.parse_args(argv)
    options = dict(dictionary=args.dictionary, marker_id=args.marker_id, marker_length_m=args.marker_length)
    try:
        jobs = ([(name, os.path.join(args.out_dir, name + ".world")) for name in PUBLISHED_MAPS] if args.all else
                [(args.map, args.out or os.path.basename(str(args.map)).rsplit(".", 1)[0] + ".world")])
        for name, path in jobs:
            write_world(load_map(name), path, **options)
            print("wrote %s" % path)
    except (ValueError, OSError) as exc:
        print("uav4pe-gazebo-world: error: %s" % exc, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
