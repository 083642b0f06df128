"""Calibrate the surface classifier's colour boxes: on the emulator's ground, or on a real camera's images.

    python -m uav4pe_vision.calibrate [--seed 0]                                  # the emulator's ground classes
    python -m uav4pe_vision.calibrate --images red='calib/red/*.png' --images green='calib/green/*.png' \\
        --images soil='calib/soil/*.png' --images floor='calib/floor/*.jpg' [--write surface.yaml]

A class is a name and the images of a camera view filled with it. `red` (dangerous ground) and `green` (safe ground)
get a box each; every other name is ground that both boxes must reject (floor, Mars-like soil, rocks, shadows).
For each class the tool prints the 1st..99th percentiles of hue, saturation and value, measured on the image the
classifier reads (uav4pe_vision.surface.analysis_hsv), proposes each box as those percentiles widened by
--margins (hue, saturation, value levels; value reaches 255 when the class's 99th percentile is within the margin
of it), and prints which fraction of every class each box accepts. The boxes separate the classes when each accepts
at least 99 % of its own class's pixels and less than 0.1 % of any other's; then --write stores them as the
`surface:` section of a vision settings file (load it after vision.yaml, `vision.launch surface:=FILE`). When they
do not separate, the tool says which class overlaps which and exits 1 without writing anything: take more varied
images, narrow the margins, or accept that these grounds cannot be told apart by colour.

Without --images it measures the emulator's ground (views of each class at 0.7 m and 1.2 m, brightness gains
0.4..1.6); that is how the defaults of uav4pe_vision.surface were set, and a test checks that the defaults equal
this proposal. Rerun it after changing the renderer's colours.
"""
import argparse
import glob
import os
import sys
from dataclasses import dataclass
from typing import Dict, List, Mapping, Sequence, Tuple

import cv2
import numpy as np
import yaml

from uav4pe_environments.camera import BOUNDARY, DANGEROUS, SAFE, UNEXPLORED, CameraConfig, DownwardCamera
from uav4pe_vision.surface import HsvBox, SurfaceConfig, analysis_hsv

OUTSIDE = None  # the surround beyond the map
CLASSES = (("red", DANGEROUS), ("green", SAFE), ("floor", UNEXPLORED), ("boundary", BOUNDARY), ("outside", OUTSIDE))
GAINS = (0.4, 0.7, 1.0, 1.3, 1.6)
ALTITUDES_M = (0.7, 1.2)
BOXED = ("red", "green")
DEFAULT_MARGINS = (2, 20, 15)  # hue, saturation, value levels added around the 1st..99th percentiles
OWN_MIN_ACCEPTED = 0.99
OTHER_MAX_ACCEPTED = 0.001


@dataclass(frozen=True)
class ColourStats:
    name: str
    gain: float
    hue_p1: float  # red's hue is measured shifted by +90 (mod 180) so that its wrap at 0 does not split it
    hue_p99: float
    saturation_p1: float
    saturation_p99: float
    value_p1: float
    value_p99: float
    red_accepted: float
    green_accepted: float


def _views(code, seed: int) -> List[np.ndarray]:
    """Frames whose whole view is one ground class."""
    size = 12
    cells = np.full((size, size), UNEXPLORED if code is None else code, dtype=np.int8)
    camera = DownwardCamera(cells, 0.25, (size // 2, size // 2), CameraConfig(), np.random.default_rng(seed))
    # The surround: look at the map from far beyond its edge (the map spans 3 m, the view about 1.6 m).
    x = 6.0 if code is None else 0.0
    return [camera.render(camera.pose(x, 0.0, z, yaw)) for z in ALTITUDES_M for yaw in (0.0, 0.7)]


def emulator_frames(seed: int = 0, gains: Sequence[float] = GAINS) -> Dict[str, List[np.ndarray]]:
    """The emulator's ground classes: name -> rgb8 frames filled with it, at every brightness gain."""
    frames = {}
    for name, code in CLASSES:
        views = _views(code, seed)
        frames[name] = [cv2.convertScaleAbs(view, alpha=gain, beta=0.0) for gain in gains for view in views]
    return frames


def class_pixels(frames: Sequence[np.ndarray], config: SurfaceConfig = SurfaceConfig()) -> np.ndarray:
    """(N, 3) uint8 HSV pixels of the frames, as the classifier reads them."""
    return np.concatenate([analysis_hsv(f, config.analysis_width_px).reshape(-1, 3) for f in frames])


def _accepted(box: HsvBox, hsv_pixels: np.ndarray) -> float:
    return float(np.mean(box.mask(hsv_pixels.reshape(-1, 1, 3)) > 0))


def _hue_shift(hue: np.ndarray) -> int:
    """The shift (mod 180) that puts the class's circular mean hue at 90, so its percentiles never straddle 0."""
    angle = hue.astype(np.float64) * (np.pi / 90.0)
    mean = np.arctan2(np.sin(angle).mean(), np.cos(angle).mean()) * (90.0 / np.pi)
    return int(round(90.0 - mean)) % 180


def propose_box(hsv_pixels: np.ndarray, margins: Tuple[int, int, int] = DEFAULT_MARGINS) -> HsvBox:
    """The class's 1st..99th percentiles on each axis, widened by the margins (hue wraps, the others clip)."""
    hue_margin, saturation_margin, value_margin = margins
    shift = _hue_shift(hsv_pixels[:, 0])
    hue = (hsv_pixels[:, 0].astype(np.int64) + shift) % 180
    low, high = np.percentile(hue, [1, 99])
    if high - low + 2 * hue_margin >= 179:
        hue_low, hue_high = 0, 179
    else:
        hue_low = int(np.floor(low) - hue_margin - shift) % 180
        hue_high = int(np.ceil(high) + hue_margin - shift) % 180
    limits = []
    for axis, margin in ((1, saturation_margin), (2, value_margin)):
        p1, p99 = np.percentile(hsv_pixels[:, axis], [1, 99])
        top = 255 if p99 + margin >= 255 else int(np.ceil(p99) + margin)
        limits.append((max(0, int(np.floor(p1)) - margin), top))
    (s_min, s_max), (v_min, v_max) = limits
    return HsvBox(hue_low, hue_high, s_min, v_min, s_max, v_max)


@dataclass(frozen=True)
class Calibration:
    """The proposed boxes, the fraction of each class each box accepts, and what keeps them from separating."""

    red: HsvBox
    green: HsvBox
    accepted: Dict[str, Dict[str, float]]  # box name -> class name -> fraction accepted
    problems: List[str]

    def surface_section(self) -> dict:
        return {"surface": {"red": self.red.to_mapping(), "green": self.green.to_mapping()}}


def calibrate(frames: Mapping[str, Sequence[np.ndarray]], margins: Tuple[int, int, int] = DEFAULT_MARGINS,
              config: SurfaceConfig = SurfaceConfig()) -> Calibration:
    """Boxes for `red` and `green` from labelled frames (name -> rgb8 frames); other names are negatives."""
    missing = [name for name in BOXED if not frames.get(name)]
    if missing:
        raise ValueError("calibration: no images of class %s (red and green are both needed)" % ", ".join(missing))
    pixels = {name: class_pixels(f, config) for name, f in frames.items()}
    boxes = {name: propose_box(pixels[name], margins) for name in BOXED}
    accepted = {box: {name: _accepted(boxes[box], p) for name, p in pixels.items()} for box in BOXED}
    problems = []
    for box in BOXED:
        for name, fraction in accepted[box].items():
            if name == box and fraction < OWN_MIN_ACCEPTED:
                problems.append("the %s box accepts only %.1f %% of the %s images" % (box, 100 * fraction, name))
            elif name != box and fraction >= OTHER_MAX_ACCEPTED:
                problems.append("the %s box accepts %.2f %% of the %s images" % (box, 100 * fraction, name))
    return Calibration(boxes["red"], boxes["green"], accepted, problems)


def measure(config: SurfaceConfig = SurfaceConfig(), gains: Sequence[float] = GAINS,
            seed: int = 0) -> List[ColourStats]:
    """HSV percentiles of each emulator class at each gain, and the fractions the boxes of `config` accept."""
    rows = []
    for name, code in CLASSES:
        views = _views(code, seed)
        for gain in gains:
            hsv = class_pixels([cv2.convertScaleAbs(v, alpha=gain, beta=0.0) for v in views], config)
            rows.append(_stats(name, gain, hsv, config))
    return rows


def _stats(name: str, gain: float, hsv: np.ndarray, config: SurfaceConfig) -> ColourStats:
    values = hsv.astype(np.float64)
    hue = (values[:, 0] + 90.0) % 180.0 if name == "red" else values[:, 0]
    p = lambda v, q: float(np.percentile(v, q))  # noqa: E731
    return ColourStats(name, gain, p(hue, 1), p(hue, 99), p(values[:, 1], 1), p(values[:, 1], 99),
                       p(values[:, 2], 1), p(values[:, 2], 99), _accepted(config.red, hsv),
                       _accepted(config.green, hsv))


def read_images(spec: str) -> Tuple[str, List[np.ndarray]]:
    """NAME=GLOB[,GLOB...] -> (name, rgb8 frames); ValueError naming the spec when it matches nothing usable."""
    name, sep, patterns = spec.partition("=")
    if not sep or not name or not patterns:
        raise ValueError("--images %r: expected NAME=GLOB (for example red='calib/red/*.png')" % spec)
    paths = sorted(p for pattern in patterns.split(",") for p in glob.glob(os.path.expanduser(pattern)))
    if not paths:
        raise ValueError("--images %s: no file matches %s" % (name, patterns))
    frames = []
    for path in paths:
        bgr = cv2.imread(path, cv2.IMREAD_COLOR)
        if bgr is None:
            raise ValueError("--images %s: %s is not an image OpenCV can read" % (name, path))
        frames.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
    return name, frames


def _print_class_table(frames: Mapping[str, Sequence[np.ndarray]], calibration: Calibration,
                       config: SurfaceConfig) -> None:
    print("%-10s %7s %14s %11s %11s %8s %8s" % ("class", "pixels", "hue p1..p99", "sat p1..p99", "val p1..p99",
                                               "red acc", "green acc"))
    for name, f in frames.items():
        hsv = class_pixels(f, config)
        shift = _hue_shift(hsv[:, 0])
        hue_low, hue_high = np.percentile((hsv[:, 0].astype(np.int64) + shift) % 180, [1, 99])
        s1, s99 = np.percentile(hsv[:, 1], [1, 99])
        v1, v99 = np.percentile(hsv[:, 2], [1, 99])
        print("%-10s %7d %6.0f..%-6.0f %5.0f..%-5.0f %5.0f..%-5.0f %8.4f %8.4f"
              % (name, len(hsv), (hue_low - shift) % 180, (hue_high - shift) % 180, s1, s99, v1, v99,
                 calibration.accepted["red"][name], calibration.accepted["green"][name]))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--images", action="append", default=[], metavar="NAME=GLOB",
                        help="a class and its images; red and green are boxed, any other name is rejected by both")
    parser.add_argument("--margins", type=int, nargs=3, default=list(DEFAULT_MARGINS), metavar=("HUE", "SAT", "VAL"),
                        help="levels added around the percentiles (default %d %d %d)" % DEFAULT_MARGINS)
    parser.add_argument("--write", metavar="FILE", help="write the boxes as a vision settings file (surface: ...)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the emulator's textures and noise")
    args = parser.parse_args(argv)
    if any(m < 0 for m in args.margins):
        parser.error("--margins must be >= 0")
    config = SurfaceConfig()
    try:
        frames = dict(read_images(spec) for spec in args.images) if args.images else emulator_frames(args.seed)
        calibration = calibrate(frames, tuple(args.margins), config)
    except ValueError as err:
        print("calibrate: error: %s" % err, file=sys.stderr)
        return 2
    print("source: %s" % ("images" if args.images else "emulator ground, seed %d, gains %s" % (args.seed, GAINS)))
    _print_class_table(frames, calibration, config)
    section = yaml.safe_dump(calibration.surface_section(), default_flow_style=None, sort_keys=False)
    print("proposed boxes:\n" + section.rstrip())
    if calibration.problems:
        print("calibrate: the boxes do not separate the classes: %s; nothing written"
              % "; ".join(calibration.problems), file=sys.stderr)
        return 1
    if args.write:
        tmp = args.write + ".tmp"
        with open(tmp, "w") as out:
            out.write("# surface colour boxes from: python -m uav4pe_vision.calibrate %s\n" % " ".join(
                "'%s'" % a if any(c in a for c in "*? ") else a for a in (argv if argv is not None else sys.argv[1:])))
            out.write(section)
        os.replace(tmp, args.write)
        print("written: %s" % args.write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
