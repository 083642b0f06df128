"""Measure the HSV colours of the emulator's ground and how the surface thresholds classify them.

    python -m uav4pe_vision.calibrate [--seed 0]

For each ground class (red carpet, green carpet, floor, boundary floor, surround beyond the map) it renders nadir
views filled with that class at 0.7 m and 1.2 m, applies brightness gains 0.4..1.6, and prints the 1st and 99th
percentiles of hue, saturation and value (after the classifier's own halving) and the fractions of pixels that
the red and the green boxes accept. This is how the defaults of uav4pe_vision.surface were chosen; run it after
changing the renderer's colours or the thresholds.
"""
import argparse
from dataclasses import dataclass
from typing import List, Sequence

import cv2
import numpy as np

from uav4pe_environments.camera import BOUNDARY, DANGEROUS, SAFE, UNEXPLORED, CameraConfig, DownwardCamera
from uav4pe_vision.surface import SurfaceConfig

OUTSIDE = None  # the surround beyond the map
CLASSES = (("red", DANGEROUS), ("green", SAFE), ("floor", UNEXPLORED), ("boundary", BOUNDARY), ("outside", OUTSIDE))
GAINS = (0.4, 0.7, 1.0, 1.3, 1.6)
ALTITUDES_M = (0.7, 1.2)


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


def measure(config: SurfaceConfig = SurfaceConfig(), gains: Sequence[float] = GAINS,
            seed: int = 0) -> List[ColourStats]:
    rows = []
    for name, code in CLASSES:
        frames = _views(code, seed)
        for gain in gains:
            hsv_all, red_all, green_all = [], [], []
            for frame in frames:
                adjusted = cv2.convertScaleAbs(frame, alpha=gain, beta=0.0)
                h, w = adjusted.shape[:2]
                small = cv2.resize(adjusted, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
                hsv = cv2.cvtColor(small, cv2.COLOR_RGB2HSV)
                hsv_all.append(hsv.reshape(-1, 3))
                red_all.append(config.red.mask(hsv).reshape(-1))
                green_all.append(config.green.mask(hsv).reshape(-1))
            hsv = np.concatenate(hsv_all).astype(np.float64)
            hue = (hsv[:, 0] + 90.0) % 180.0 if name == "red" else hsv[:, 0]
            p = lambda values, q: float(np.percentile(values, q))  # noqa: E731
            rows.append(ColourStats(name, gain, p(hue, 1), p(hue, 99), p(hsv[:, 1], 1), p(hsv[:, 1], 99),
                                    p(hsv[:, 2], 1), p(hsv[:, 2], 99),
                                    float(np.mean(np.concatenate(red_all) > 0)),
                                    float(np.mean(np.concatenate(green_all) > 0))))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=0, help="seed of the rendered textures and noise")
    args = parser.parse_args(argv)
    config = SurfaceConfig()
    print("red box: %r\ngreen box: %r" % (config.red, config.green))
    print("%-9s %4s %13s %11s %11s %8s %8s" % ("class", "gain", "hue p1..p99", "sat p1..p99", "val p1..p99",
                                                "red acc", "green acc"))
    for r in measure(config, seed=args.seed):
        hue = "%5.0f..%-5.0f" % (r.hue_p1, r.hue_p99) + ("(+90)" if r.name == "red" else "")
        print("%-9s %4.1f %13s %5.0f..%-5.0f %5.0f..%-5.0f %8.3f %8.3f"
              % (r.name, r.gain, hue, r.saturation_p1, r.saturation_p99, r.value_p1, r.value_p99, r.red_accepted,
                 r.green_accepted))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
