"""Detection rates of the vision core on emulated camera views: the scenarios of the tests and of the benchmark.

A scenario places the UAV so that the target marker appears at a random place of the image (fully inside, or cut
by an image edge), at a random yaw and a small random tilt, renders the view with the emulator's camera, degrades
it (extra noise, Gaussian or motion blur, brightness) and runs the pipeline with the true pose. It counts the frames
where the target was found, the largest ground-position error of those fixes, and the fixes of any id that fall
outside the target's cell (false detections).

Blur is given as a fraction of the image width, so that a scenario means the same optical blur at every camera
resolution (a 0.8 % Gaussian blur is sigma 2 px at 256 px wide and 10 px at 1280). `OpenCvDefaultDetector` is the
reference the tuned detector is held against: OpenCV's ArUco detector with its default parameters.
"""
import math
from dataclasses import dataclass, replace
from typing import Iterator, List, Sequence, Tuple

import cv2
import numpy as np

from uav4pe_environments.camera import DownwardCamera, add_gaussian_noise
from uav4pe_environments.camera_model import CameraPose, pixels_to_ground
from uav4pe_vision.markers import MarkerDetection
from uav4pe_vision.pipeline import VisionPipeline


@dataclass(frozen=True)
class Scenario:
    """altitude_m: height of the UAV above the ground; placement: 'full' (marker wholly in view) or 'partial'
    (the marker centre within a quarter of its side of an image edge, so 25..75 % of it is in view);
    noise_std: extra Gaussian noise (8-bit units) on top of the camera's own; blur_sigma_rate: Gaussian blur,
    sigma as a fraction of the image width; motion_blur_rate: linear motion blur along a random direction, the
    length of the smear as a fraction of the image width; brightness_gain / brightness_offset:
    pixel' = gain * pixel + offset; max_tilt_rad: roll and pitch drawn uniformly in +-this."""

    name: str
    altitude_m: float
    placement: str = "full"
    noise_std: float = 0.0
    blur_sigma_rate: float = 0.0
    motion_blur_rate: float = 0.0
    brightness_gain: float = 1.0
    brightness_offset: float = 0.0
    max_tilt_rad: float = math.radians(3.0)

    def __post_init__(self):
        if self.placement not in ("full", "partial"):
            raise ValueError("Scenario %s: placement must be 'full' or 'partial', got %r" % (self.name, self.placement))
        if min(self.noise_std, self.blur_sigma_rate, self.motion_blur_rate) < 0.0 or not self.altitude_m > 0.0:
            raise ValueError("Scenario %s: noise, blur and motion blur must be >= 0 and the altitude positive"
                             % self.name)


@dataclass(frozen=True)
class ScenarioResult:
    scenario: Scenario
    frames: int
    detected: int
    false_fixes: int
    max_error_m: float  # NaN when nothing was detected

    @property
    def rate(self) -> float:
        return self.detected / self.frames if self.frames else float("nan")


def standard_scenarios() -> List[Scenario]:
    """The project's scenarios, at the exploring (1.2 m) and inspecting (0.7 m) altitudes: the marker in view and
    cut by the edge, heavy noise, a light blur (1.5 px at 256 px wide), the two blurs a real camera was found to
    need (Gaussian 0.8 % and motion 4 % of the width), a dark and an over-exposed view."""
    scenarios = []
    for altitude in (1.2, 0.7):
        tag = "%.1fm" % altitude
        scenarios += [
            Scenario("full %s" % tag, altitude),
            Scenario("partial %s" % tag, altitude, placement="partial"),
            Scenario("noise20 %s" % tag, altitude, noise_std=20.0),
            Scenario("blur0.6%% %s" % tag, altitude, blur_sigma_rate=1.5 / 256.0),
            Scenario("blur0.8%% %s" % tag, altitude, blur_sigma_rate=0.008),
            Scenario("motion4%% %s" % tag, altitude, motion_blur_rate=0.04),
            Scenario("dark0.4 %s" % tag, altitude, brightness_gain=0.4),
            Scenario("bright1.6 %s" % tag, altitude, brightness_gain=1.6, brightness_offset=20.0),
        ]
    return scenarios


def motion_blur(image: np.ndarray, length_px: float, angle_rad: float) -> np.ndarray:
    """A linear smear of `length_px` along `angle_rad` (image x towards y), as a camera moving during exposure."""
    size = max(3, 2 * int(length_px / 2.0) + 1)
    kernel = np.zeros((size, size), np.float32)
    centre, reach = (size - 1) / 2.0, (length_px - 1.0) / 2.0
    dx, dy = math.cos(angle_rad) * reach, math.sin(angle_rad) * reach
    # drawn with 8x sub-pixel precision (shift=3) so that short smears at any angle keep their length
    cv2.line(kernel, (int(round((centre - dx) * 8)), int(round((centre - dy) * 8))),
             (int(round((centre + dx) * 8)), int(round((centre + dy) * 8))), 1.0, 1, cv2.LINE_AA, 3)
    kernel /= kernel.sum()
    return cv2.filter2D(image, -1, kernel, borderType=cv2.BORDER_REPLICATE)


def degrade(image: np.ndarray, scenario: Scenario, rng: np.random.Generator) -> np.ndarray:
    """Apply the scenario's blur, brightness change and extra noise, in the order a camera would."""
    out = image
    width = image.shape[1]
    if scenario.blur_sigma_rate > 0.0:
        out = cv2.GaussianBlur(out, (0, 0), scenario.blur_sigma_rate * width)
    if scenario.motion_blur_rate > 0.0:
        out = motion_blur(out, scenario.motion_blur_rate * width, rng.uniform(0.0, math.pi))
    if scenario.brightness_gain != 1.0 or scenario.brightness_offset != 0.0:
        out = cv2.convertScaleAbs(out, alpha=scenario.brightness_gain, beta=scenario.brightness_offset)
    if scenario.noise_std > 0.0:
        out = add_gaussian_noise(out, scenario.noise_std, rng)
    return out


def _marker_pixel(scenario: Scenario, width: int, height: int, side_px: float,
                  rng: np.random.Generator) -> Tuple[float, float]:
    """Where the marker centre should appear in the image."""
    if scenario.placement == "full":
        margin = side_px * math.sqrt(0.5) + 3.0  # half diagonal: any yaw stays inside
        return rng.uniform(margin, width - 1 - margin), rng.uniform(margin, height - 1 - margin)
    offset = rng.uniform(-0.25, 0.25) * side_px
    edge = rng.integers(4)
    along_x = rng.uniform(side_px, width - 1 - side_px)
    along_y = rng.uniform(side_px, height - 1 - side_px)
    return [(offset, along_y), (width - 1 - offset, along_y), (along_x, offset), (along_x, height - 1 - offset)][edge]


def scenario_views(camera: DownwardCamera, target_xy_m: Tuple[float, float], scenario: Scenario, frames: int,
                   rng: np.random.Generator) -> Iterator[Tuple[np.ndarray, CameraPose]]:
    """`frames` degraded views (image, true pose) of the target at `target_xy_m` under one scenario."""
    model = camera.camera
    side_px = model.fx_px * camera.config.marker_length_m / scenario.altitude_m
    for _ in range(frames):
        yaw = rng.uniform(-math.pi, math.pi)
        roll, pitch = rng.uniform(-scenario.max_tilt_rad, scenario.max_tilt_rad, size=2)
        u, v = _marker_pixel(scenario, model.width_px, model.height_px, side_px, rng)
        # Where the chosen pixel looks at, relative to the UAV, at this attitude: shift the UAV to put the marker
        # there (exact, since the ground offset does not depend on the UAV's horizontal position).
        probe = camera.pose(0.0, 0.0, scenario.altitude_m, yaw, roll, pitch)
        offset = pixels_to_ground(model, probe, [(u, v)])[0]
        pose = replace(probe, x_m=target_xy_m[0] - offset[0], y_m=target_xy_m[1] - offset[1])
        yield degrade(camera.render(pose), scenario, rng), pose


class _Tally:
    def __init__(self):
        self.detected = self.false_fixes = 0
        self.max_error = float("nan")

    def add(self, result, target_xy_m, target_cell, target_id: int) -> None:
        for fix in result.fixes:
            if (fix.cell_row, fix.cell_col) != tuple(target_cell) or fix.marker_id != target_id:
                self.false_fixes += 1
        if result.target is not None and (result.target.cell_row, result.target.cell_col) == tuple(target_cell):
            self.detected += 1
            error = math.hypot(result.target.x_m - target_xy_m[0], result.target.y_m - target_xy_m[1])
            self.max_error = error if math.isnan(self.max_error) else max(self.max_error, error)


def compare_scenarios(camera: DownwardCamera, pipelines: Sequence[VisionPipeline], target_xy_m: Tuple[float, float],
                      target_cell: Tuple[int, int], scenarios: Sequence[Scenario], frames: int,
                      seed: int) -> List[List[ScenarioResult]]:
    """Every pipeline on the very same frames: results[p][s] for pipeline p and scenario s."""
    rng = np.random.default_rng(seed)
    results = [[] for _ in pipelines]
    for scenario in scenarios:
        tallies = [_Tally() for _ in pipelines]
        for image, pose in scenario_views(camera, target_xy_m, scenario, frames, rng):
            for pipeline, tally in zip(pipelines, tallies):
                tally.add(pipeline.process(image, pose), target_xy_m, target_cell, pipeline.config.markers.target_id)
        for out, tally in zip(results, tallies):
            out.append(ScenarioResult(scenario, frames, tally.detected, tally.false_fixes, tally.max_error))
    return results


def run_scenarios(camera: DownwardCamera, pipeline: VisionPipeline, target_xy_m: Tuple[float, float],
                  target_cell: Tuple[int, int], scenarios: Sequence[Scenario], frames: int,
                  seed: int) -> List[ScenarioResult]:
    """Evaluate the pipeline on `frames` random views of the target at `target_xy_m` (its cell centre) under each
    scenario."""
    return compare_scenarios(camera, [pipeline], target_xy_m, target_cell, scenarios, frames, seed)[0]


class OpenCvDefaultDetector:
    """OpenCV's ArUco detector with its default DetectorParameters: the reference of the detection rates."""

    def __init__(self, dictionary: str = "DICT_5X5_250"):
        self._detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, dictionary)),
                                                 cv2.aruco.DetectorParameters())

    def detect(self, image: np.ndarray) -> List[MarkerDetection]:
        grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
        corners, ids, _rejected = self._detector.detectMarkers(grey)
        if ids is None:
            return []
        return [MarkerDetection(int(i), np.asarray(c, dtype=np.float64).reshape(4, 2))
                for i, c in zip(ids.flatten(), corners)]


def format_results(results: Sequence[ScenarioResult]) -> str:
    lines = ["%-16s %6s %9s %7s %12s" % ("scenario", "frames", "detected", "rate", "max err (m)")]
    for r in results:
        lines.append("%-16s %6d %9d %7.2f %12.3f   false fixes: %d"
                     % (r.scenario.name, r.frames, r.detected, r.rate, r.max_error_m, r.false_fixes))
    return "\n".join(lines)


def format_comparison(ours: Sequence[ScenarioResult], reference: Sequence[ScenarioResult]) -> str:
    """The rates of two detectors on the same scenarios, side by side."""
    lines = ["%-16s %6s %8s %9s %12s %6s" % ("scenario", "frames", "rate", "defaults", "max err (m)", "false")]
    for a, b in zip(ours, reference):
        lines.append("%-16s %6d %8.2f %9.2f %12.3f %6d" % (a.scenario.name, a.frames, a.rate, b.rate, a.max_error_m,
                                                          a.false_fixes))
    return "\n".join(lines)
