"""One frame through the vision core: surface type, ArUco detections and their ground fixes, and an annotated view.

`VisionPipeline.process(image, pose)` is what the vision node and the headless simulator both call; the pose is
optional (without it, e.g. before the first pose message, there are detections but no fixes).
"""
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import cv2
import numpy as np

from uav4pe_environments.camera_model import CameraPose, PinholeCamera
from uav4pe_vision.image_codec import check_image
from uav4pe_vision.markers import (MarkerConfig, MarkerDetection, MarkerDetector, MarkerFix, locate_marker,
                                   plausible_size)
from uav4pe_vision.surface import SurfaceConfig, SurfaceObservation, SurfaceType, classify_surface


@dataclass(frozen=True)
class VisionConfig:
    """surface / markers: the two classifiers' settings; ground_z_m: height of the ground plane in the world;
    cell_size_m / start_cell: the map grid the fixes are expressed in (the published maps: 0.25 m, (8, 8))."""

    surface: SurfaceConfig = field(default_factory=SurfaceConfig)
    markers: MarkerConfig = field(default_factory=MarkerConfig)
    ground_z_m: float = 0.0
    cell_size_m: float = 0.25
    start_cell: Tuple[int, int] = (8, 8)


@dataclass(frozen=True)
class VisionResult:
    """surface: the surface observation; detections: every marker found (any id); fixes: detections placed on
    the ground whose cast size is plausible (empty without a pose); target: the fix of the target id, if any."""

    surface: SurfaceObservation
    detections: List[MarkerDetection]
    fixes: List[MarkerFix]
    target: Optional[MarkerFix]


class VisionPipeline:
    """detector: anything with `detect(image) -> List[MarkerDetection]`; by default the MarkerDetector of
    config.markers (the evaluation passes OpenCV's default detector to compare the two)."""

    def __init__(self, camera: PinholeCamera, config: VisionConfig = VisionConfig(), detector=None):
        self.camera = camera
        self.config = config
        self._detector = detector if detector is not None else MarkerDetector(config.markers)

    def process(self, image_rgb: np.ndarray, pose: Optional[CameraPose] = None) -> VisionResult:
        check_image(image_rgb, "VisionPipeline.process")
        if image_rgb.shape[:2] != (self.camera.height_px, self.camera.width_px):
            raise ValueError("VisionPipeline: image is %dx%d but the camera model is %dx%d"
                             % (image_rgb.shape[1], image_rgb.shape[0], self.camera.width_px, self.camera.height_px))
        surface = classify_surface(image_rgb, self.config.surface)
        detections = self._detector.detect(image_rgb)
        fixes: List[MarkerFix] = []
        if pose is not None:
            for detection in detections:
                fix = locate_marker(detection, self.camera, pose, self.config.ground_z_m, self.config.cell_size_m,
                                    self.config.start_cell)
                if fix is not None and plausible_size(fix, self.config.markers):
                    fixes.append(fix)
        target = next((f for f in fixes if f.marker_id == self.config.markers.target_id), None)
        return VisionResult(surface, detections, fixes, target)


_SURFACE_COLOURS = {SurfaceType.SAFE: (0, 220, 0), SurfaceType.DANGEROUS: (230, 0, 0),
                    SurfaceType.UNKNOWN: (240, 240, 240)}


def annotate(image_rgb: np.ndarray, result: VisionResult) -> np.ndarray:
    """A copy of the frame with the surface window, its class and fractions, and the detected markers drawn."""
    out = image_rgb.copy()
    surface = result.surface
    colour = _SURFACE_COLOURS[surface.surface_type]
    left, top, right, bottom = surface.roi_box_px
    cv2.rectangle(out, (left, top), (right - 1, bottom - 1), colour, 1)
    label = "%s safe %.2f danger %.2f" % (surface.surface_type.name, surface.roi_safe_fraction,
                                          surface.roi_dangerous_fraction)
    cv2.putText(out, label, (3, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 0, 0), 2, cv2.LINE_AA)
    cv2.putText(out, label, (3, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.35, colour, 1, cv2.LINE_AA)
    fixes = {f.marker_id: f for f in result.fixes}
    for detection in result.detections:
        polygon = np.rint(detection.corners_px).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(out, [polygon], True, (255, 200, 0), 2)
        x, y = detection.centre_px
        text = "id %d" % detection.marker_id
        fix = fixes.get(detection.marker_id)
        if fix is not None:
            text += " [%d,%d]" % (fix.cell_row, fix.cell_col)
        cv2.putText(out, text, (int(x) - 20, int(y) - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (255, 200, 0), 1,
                    cv2.LINE_AA)
    return out
