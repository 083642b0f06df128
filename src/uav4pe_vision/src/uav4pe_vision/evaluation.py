"""Detection rates of the vision core on emulated camera views: the scenarios of the tests and of the benchmark.

A scenario places the UAV so that the target marker appears at a random place of the image (fully inside, or cut
by an image edge), at a random yaw and a small random tilt, renders the view with the emulator's camera, degrades
it (extra noise, blur, brightness) and runs the pipeline with the true pose. It counts the frames where the target
was found, the largest ground-position error of those fixes, and the fixes of any id that fall outside the
target's cell (false detections).
"""
import math
from dataclasses import dataclass, replace
from typing import List, Sequence, Tuple

import cv2
import numpy as np

from uav4pe_environments.camera import DownwardCamera, add_gaussian_noise
from uav4pe_environments.camera_model import CameraPose, pixels_to_ground
from uav4pe_vision.pipeline import VisionPipeline


@dataclass(frozen=True)
class Scenario:
    """altitude_m: height of the UAV above the ground; placement: 'full' (marker wholly in view) or 'partial'
    (the marker centre within a quarter of its side of an image edge, so 25..75 % of it is in view);
    noise_std: extra Gaussian noise (8-bit units) on top of the camera's own; blur_sigma_px: Gaussian blur;
    brightness_gain / brightness_offset: pixel' = gain * pixel + offset; max_tilt_rad: roll and pitch drawn
    uniformly in +-this."""

    name: str
    altitude_m: float
    placement: str = "full"
    noise_std: float = 0.0
    blur_sigma_px: float = 0.0
    brightness_gain: float = 1.0
    brightness_offset: float = 0.0
    max_tilt_rad: float = math.radians(3.0)

    def __post_init__(self):
        if self.placement not in ("full", "partial"):
            raise ValueError("Scenario %s: placement must be 'full' or 'partial', got %r" % (self.name, self.placement))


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
    """The scenarios the issue asks about, at the exploring (1.2 m) and inspecting (0.7 m) altitudes."""
    scenarios = []
    for altitude in (1.2, 0.7):
        tag = "%.1fm" % altitude
        scenarios += [
            Scenario("full %s" % tag, altitude),
            Scenario("partial %s" % tag, altitude, placement="partial"),
            Scenario("noise20 %s" % tag, altitude, noise_std=20.0),
            Scenario("blur1.5 %s" % tag, altitude, blur_sigma_px=1.5),
            Scenario("dark0.4 %s" % tag, altitude, brightness_gain=0.4),
            Scenario("bright1.6 %s" % tag, altitude, brightness_gain=1.6, brightness_offset=20.0),
        ]
    return scenarios


def degrade(image: np.ndarray, scenario: Scenario, rng: np.random.Generator) -> np.ndarray:
    """Apply the scenario's blur, brightness change and extra noise, in the order a camera would."""
    out = image
    if scenario.blur_sigma_px > 0.0:
        out = cv2.GaussianBlur(out, (0, 0), scenario.blur_sigma_px)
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


def run_scenario(camera: DownwardCamera, pipeline: VisionPipeline, target_xy_m: Tuple[float, float],
                 target_cell: Tuple[int, int], scenario: Scenario, frames: int,
                 rng: np.random.Generator) -> ScenarioResult:
    """Evaluate one scenario on `frames` random views of the target at `target_xy_m` (its cell centre)."""
    model = camera.camera
    side_px = model.fx_px * camera.config.marker_length_m / scenario.altitude_m
    detected = false_fixes = 0
    max_error = float("nan")
    for _ in range(frames):
        yaw = rng.uniform(-math.pi, math.pi)
        roll, pitch = rng.uniform(-scenario.max_tilt_rad, scenario.max_tilt_rad, size=2)
        u, v = _marker_pixel(scenario, model.width_px, model.height_px, side_px, rng)
        # Where the chosen pixel looks at, relative to the UAV, at this attitude: shift the UAV to put the marker
        # there (exact, since the ground offset does not depend on the UAV's horizontal position).
        probe = camera.pose(0.0, 0.0, scenario.altitude_m, yaw, roll, pitch)
        offset = pixels_to_ground(model, probe, [(u, v)])[0]
        pose = replace(probe, x_m=target_xy_m[0] - offset[0], y_m=target_xy_m[1] - offset[1])
        image = degrade(camera.render(pose), scenario, rng)
        result = pipeline.process(image, pose)
        for fix in result.fixes:
            if (fix.cell_row, fix.cell_col) != tuple(target_cell) or fix.marker_id != pipeline.config.markers.target_id:
                false_fixes += 1
        if result.target is not None and (result.target.cell_row, result.target.cell_col) == tuple(target_cell):
            detected += 1
            error = math.hypot(result.target.x_m - target_xy_m[0], result.target.y_m - target_xy_m[1])
            max_error = error if math.isnan(max_error) else max(max_error, error)
    return ScenarioResult(scenario, frames, detected, false_fixes, max_error)


def run_scenarios(camera: DownwardCamera, pipeline: VisionPipeline, target_xy_m: Tuple[float, float],
                  target_cell: Tuple[int, int], scenarios: Sequence[Scenario], frames: int,
                  seed: int) -> List[ScenarioResult]:
    rng = np.random.default_rng(seed)
    return [run_scenario(camera, pipeline, target_xy_m, target_cell, s, frames, rng) for s in scenarios]


def format_results(results: Sequence[ScenarioResult]) -> str:
    lines = ["%-16s %6s %9s %7s %12s" % ("scenario", "frames", "detected", "rate", "max err (m)")]
    for r in results:
        lines.append("%-16s %6d %9d %7.2f %12.3f   false fixes: %d"
                     % (r.scenario.name, r.frames, r.detected, r.rate, r.max_error_m, r.false_fixes))
    return "\n".join(lines)
