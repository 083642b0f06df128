"""Benchmark of the camera renderer and the vision core at several image sizes, plus detection rates.

    python -m uav4pe_vision.bench [--map map-16A] [--sizes 256x192 640x480 1280x720] [--frames 200] [--rates]
                                  [--rate-frames 30] [--seed 0] [--threads N | --cpu]

The views follow a lawn-mower sweep of the map at the exploring altitude (1.2 m) and a descent over the target to
the inspecting altitude (0.7 m), at changing yaw. For each image size (the emulated camera keeps its field of view)
it prints the per-frame time of rendering (the emulator's camera, with its pixel noise), of detection (the whole
`VisionPipeline.process`: surface type, ArUco, ground fixes), of its two parts, and of OpenCV's ArUco detector with
its default parameters on the same frames, as mean, median and 95th percentile in milliseconds (wall time, or with
--cpu the CPU time of one OpenCV thread, which other load on a shared machine does not inflate). With --rates it
also prints the detection rates of uav4pe_vision.evaluation's standard scenarios at each size, beside those of
OpenCV's default detector.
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
from uav4pe_vision.evaluation import OpenCvDefaultDetector, compare_scenarios, format_comparison, standard_scenarios
from uav4pe_vision.markers import MarkerDetector
from uav4pe_vision.pipeline import VisionPipeline
from uav4pe_vision.surface import classify_surface

DEFAULT_SIZES = ("256x192", "640x480", "1280x720")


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


def time_per_frame(function: Callable, items: Sequence, clock: Callable[[], float] = time.perf_counter) -> np.ndarray:
    """Milliseconds of `function(item)` for each item, on `clock` (wall time by default)."""
    times = np.empty(len(items))
    for i, item in enumerate(items):
        start = clock()
        function(item)
        times[i] = (clock() - start) * 1e3
    return times


def _line(name: str, times_ms: np.ndarray) -> str:
    return "%-24s mean %6.3f  median %6.3f  p95 %6.3f ms/frame" % (
        name, times_ms.mean(), np.median(times_ms), np.percentile(times_ms, 95))


def parse_size(text: str):
    """'640x480' -> (640, 480); ValueError otherwise."""
    width, sep, height = text.lower().partition("x")
    if not sep or not width.isdigit() or not height.isdigit() or int(width) < 16 or int(height) < 16:
        raise ValueError("image size %r: expected WIDTHxHEIGHT, both at least 16 (for example 640x480)" % text)
    return int(width), int(height)


def bench_size(grid_map, width: int, height: int, frames: int, seed: int,
               clock: Callable[[], float] = time.perf_counter) -> dict:
    """Time rendering and detection of `frames` sweep views at one image size; the timings in ms per frame."""
    config = CameraConfig(width_px=width, height_px=height)
    start = time.perf_counter()
    camera = DownwardCamera.from_grid_map(grid_map, config, np.random.default_rng(seed))
    build_s = time.perf_counter() - start
    pipeline = VisionPipeline(camera.camera)
    detector = MarkerDetector(pipeline.config.markers)
    reference = OpenCvDefaultDetector(pipeline.config.markers.dictionary)
    poses = sweep_poses(camera, grid_map, frames)
    for pose in poses[:10]:  # warm-up: first calls allocate
        pipeline.process(camera.render(pose), pose)
    render_ms = time_per_frame(camera.render, poses, clock)
    images = [camera.render(p) for p in poses]
    return {"camera": camera, "pipeline": pipeline, "build_s": build_s, "render": render_ms,
            "detect": time_per_frame(lambda i: pipeline.process(images[i], poses[i]), range(len(poses)), clock),
            "surface": time_per_frame(classify_surface, images, clock),
            "aruco": time_per_frame(detector.detect, images, clock),
            "aruco_defaults": time_per_frame(reference.detect, images, clock),
            "found": sum(pipeline.process(f, p).target is not None for f, p in zip(images, poses))}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--map", default="map-16A", help="map name or .map file (default map-16A)")
    parser.add_argument("--sizes", nargs="+", default=list(DEFAULT_SIZES), metavar="WxH",
                        help="image sizes (default %s)" % " ".join(DEFAULT_SIZES))
    parser.add_argument("--frames", type=int, default=200, help="frames to time per size (default 200)")
    parser.add_argument("--rates", action="store_true",
                        help="also print the detection rates of the scenarios, against OpenCV's default detector")
    parser.add_argument("--rate-frames", type=int, default=30, help="frames per scenario for --rates (default 30)")
    parser.add_argument("--seed", type=int, default=0, help="seed of textures, noise and scenario poses")
    parser.add_argument("--threads", type=int, default=0,
                        help="OpenCV worker threads (cv2.setNumThreads); 0 keeps OpenCV's default")
    parser.add_argument("--cpu", action="store_true",
                        help="time on this thread's CPU clock with one OpenCV thread, so that other load on the "
                             "machine does not count (the default is wall time)")
    args = parser.parse_args(argv)
    if args.cpu:
        if args.threads not in (0, 1):
            parser.error("--cpu runs OpenCV on one thread; leave --threads out")
        args.threads = 1
    if args.frames < 10 or args.rate_frames < 1 or args.threads < 0:
        parser.error("--frames must be >= 10, --rate-frames >= 1 and --threads >= 0")
    try:
        sizes = [parse_size(text) for text in args.sizes]
        grid_map = load_map(args.map)
    except (ValueError, MapError) as err:
        parser.error(str(err))
    if args.rates and not grid_map.target_cells():
        parser.error("map %s has no target cell; --rates needs one" % grid_map.name)
    if args.threads:
        cv2.setNumThreads(args.threads)
    clock = time.thread_time if args.cpu else time.perf_counter
    print("map %s, hfov %.3f rad, OpenCV %s (%d threads), %d frames per size, %s time"
          % (grid_map.name, CameraConfig().hfov_rad, cv2.__version__, cv2.getNumThreads(), args.frames,
             "CPU" if args.cpu else "wall"))
    for width, height in sizes:
        timing = bench_size(grid_map, width, height, args.frames, args.seed, clock)
        print("\n== %dx%d (texture built in %.2f s)" % (width, height, timing["build_s"]))
        print(_line("render", timing["render"]))
        print(_line("detect (whole pipeline)", timing["detect"]))
        print(_line("  surface type", timing["surface"]))
        print(_line("  aruco", timing["aruco"]))
        print(_line("aruco, OpenCV defaults", timing["aruco_defaults"]))
        print("%d frames; target found in %d of them" % (args.frames, timing["found"]))
        if args.rates:
            (row, col) = grid_map.target_cells()[0]
            xy = cell_to_world(row, col, grid_map.cell_size_m, tuple(grid_map.start_cell))
            camera, pipeline = timing["camera"], timing["pipeline"]
            reference = VisionPipeline(camera.camera, pipeline.config,
                                       OpenCvDefaultDetector(pipeline.config.markers.dictionary))
            ours, defaults = compare_scenarios(camera, [pipeline, reference], xy, (row, col), standard_scenarios(),
                                               args.rate_frames, args.seed)
            print(format_comparison(ours, defaults))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
