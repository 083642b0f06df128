"""Benchmark of the camera renderer and the vision core at the default image size, plus detection rates.

    python -m uav4pe_vision.bench [--map map-16A] [--frames 400] [--rates] [--rate-frames 100] [--seed 0]
                                  [--threads N]

The views follow a lawn-mower sweep of the map at the exploring altitude (1.2 m) and a descent over the target to
the inspecting altitude (0.7 m), at changing yaw. It prints the per-frame time of rendering (the emulator's
camera, with its pixel noise) and of detection (the whole `VisionPipeline.process`: surface type, ArUco, ground
fixes) and of its two parts, as mean, median and 95th percentile in milliseconds. The goal is under 5 ms each.
With --rates it also prints the detection rates of uav4pe_vision.evaluation's standard scenarios.
"""
import argparse
import math
import time
from typing import Callable, List, Sequence

import cv2
import numpy as np

from uav4pe_environments.camera import CameraConfig, DownwardCamera
from uav4pe_environments.camera_model import CameraPose
from uav4pe_environments.maps import MapError, load_map
from uav4pe_environments.geometry import cell_to_world
from uav4pe_vision.evaluation import format_results, run_scenarios, standard_scenarios
from uav4pe_vision.markers import MarkerDetector
from uav4pe_vision.pipeline import VisionPipeline
from uav4pe_vision.surface import classify_surface


def sweep_poses(camera: DownwardCamera, grid_map, frames: int) -> List[CameraPose]:
    """`frames` poses: three quarters over a lawn-mower sweep at 1.2 m, a quarter descending over the target."""
    rows, cols = grid_map.shape
    waypoints = []
    for i, row in enumerate(range(1, rows - 1)):
        line = range(1, cols - 1) if i % 2 == 0 else range(cols - 2, 0, -1)
        waypoints += [cell_to_world(row, col, grid_map.cell_size_m, tuple(grid_map.start_cell)) for col in line]
    sweep = int(frames * 0.75)
    poses = []
    for k in range(sweep):
        x, y = waypoints[int(k * len(waypoints) / max(1, sweep))]
        poses.append(camera.pose(x, y, 1.2, yaw_rad=0.05 * k))
    targets = grid_map.target_cells() or [tuple(grid_map.start_cell)]
    tx, ty = cell_to_world(targets[0][0], targets[0][1], grid_map.cell_size_m, tuple(grid_map.start_cell))
    descent = frames - sweep
    for k in range(descent):
        z = 1.2 - 0.5 * k / max(1, descent - 1)
        poses.append(camera.pose(tx + 0.1 * math.sin(0.3 * k), ty + 0.1 * math.cos(0.2 * k), z, yaw_rad=0.1 * k))
    return poses


def time_per_frame(function: Callable, items: Sequence) -> np.ndarray:
    """Milliseconds of `function(item)` for each item."""
    times = np.empty(len(items))
    for i, item in enumerate(items):
        start = time.perf_counter()
        function(item)
        times[i] = (time.perf_counter() - start) * 1e3
    return times


def _line(name: str, times_ms: np.ndarray) -> str:
    return "%-24s mean %6.3f  median %6.3f  p95 %6.3f ms/frame" % (
        name, times_ms.mean(), np.median(times_ms), np.percentile(times_ms, 95))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--map", default="map-16A", help="map name or .map file (default map-16A)")
    parser.add_argument("--frames", type=int, default=400, help="frames to time (default 400)")
    parser.add_argument("--rates", action="store_true", help="also print the detection rates of the scenarios")
    parser.add_argument("--rate-frames", type=int, default=100, help="frames per scenario for --rates")
    parser.add_argument("--seed", type=int, default=0, help="seed of textures, noise and scenario poses")
    parser.add_argument("--threads", type=int, default=0,
                        help="OpenCV worker threads (cv2.setNumThreads); 0 keeps OpenCV's default")
    args = parser.parse_args(argv)
    if args.frames < 10 or args.rate_frames < 1 or args.threads < 0:
        parser.error("--frames must be >= 10, --rate-frames >= 1 and --threads >= 0")
    if args.threads:
        cv2.setNumThreads(args.threads)
    try:
        grid_map = load_map(args.map)
    except MapError as err:
        parser.error(str(err))

    config = CameraConfig()
    start = time.perf_counter()
    camera = DownwardCamera.from_grid_map(grid_map, config, np.random.default_rng(args.seed))
    build_s = time.perf_counter() - start
    pipeline = VisionPipeline(camera.camera)
    detector = MarkerDetector(pipeline.config.markers)
    poses = sweep_poses(camera, grid_map, args.frames)
    print("map %s, image %dx%d, hfov %.3f rad, OpenCV %s (%d threads); texture built in %.2f s"
          % (grid_map.name, config.width_px, config.height_px, config.hfov_rad, cv2.__version__,
             cv2.getNumThreads(), build_s))
    for pose in poses[:10]:  # warm-up: first calls allocate
        pipeline.process(camera.render(pose), pose)
    render_ms = time_per_frame(camera.render, poses)
    frames = [camera.render(p) for p in poses]
    detect_ms = time_per_frame(lambda i: pipeline.process(frames[i], poses[i]), range(len(poses)))
    surface_ms = time_per_frame(classify_surface, frames)
    aruco_ms = time_per_frame(detector.detect, frames)
    found = sum(pipeline.process(f, p).target is not None for f, p in zip(frames, poses))
    print(_line("render", render_ms))
    print(_line("detect (whole pipeline)", detect_ms))
    print(_line("  surface type", surface_ms))
    print(_line("  aruco", aruco_ms))
    print("%d frames; target found in %d of them" % (len(poses), found))
    if args.rates:
        targets = grid_map.target_cells()
        if not targets:
            parser.error("map %s has no target cell; --rates needs one" % grid_map.name)
        row, col = targets[0]
        xy = cell_to_world(row, col, grid_map.cell_size_m, tuple(grid_map.start_cell))
        results = run_scenarios(camera, pipeline, xy, (row, col), standard_scenarios(), args.rate_frames, args.seed)
        print(format_results(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
