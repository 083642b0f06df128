"""ArUco marker detection (OpenCV's `cv2.aruco.ArucoDetector`, OpenCV >= 4.7) and the marker's place on the map.

The target stands for a biosignature and is, as in the original Gazebo scene, a 5x5 ArUco marker with id 0 of about
0.2 m. Detection works on the grey image; the corners are refined to sub-pixel precision so that the ground
position is good to a few centimetres. The ground position comes from the pose and the camera model: the four
corners are cast onto the ground plane and averaged (the centre of a square is the mean of its corners on the
plane, whatever the perspective), and the cast square's side is checked against the known marker size to drop
false detections.
"""
from dataclasses import dataclass
from typing import List, Optional, Tuple

import cv2
import numpy as np

from uav4pe_environments.camera_model import CameraPose, PinholeCamera, pixels_to_ground
from uav4pe_environments.geometry import world_to_cell
from uav4pe_vision.image_codec import check_image

if not hasattr(cv2, "aruco") or not hasattr(cv2.aruco, "ArucoDetector"):
    raise ImportError("uav4pe_vision needs OpenCV >= 4.7 with the aruco module (cv2.aruco.ArucoDetector); found "
                      "cv2 %s at %s. Install the pinned opencv-python-headless from requirements.txt into the venv."
                      % (cv2.__version__, cv2.__file__))


@dataclass(frozen=True)
class MarkerConfig:
    """dictionary: OpenCV predefined dictionary name; target_id: the marker id that is the mission's target;
    marker_length_m: side of the black square; size_tolerance: accepted relative error of the ground side
    computed from the pose (0.5 accepts 0.1..0.3 m for a 0.2 m marker); subpixel: refine corners;
    min_perimeter_rate: smallest marker perimeter as a fraction of the larger image side (see MarkerDetector)."""

    dictionary: str = "DICT_5X5_250"
    target_id: int = 0
    marker_length_m: float = 0.2
    size_tolerance: float = 0.5
    subpixel: bool = True
    min_perimeter_rate: float = 0.1

    def __post_init__(self):
        if not self.dictionary.startswith("DICT_") or not hasattr(cv2.aruco, self.dictionary):
            raise ValueError("MarkerConfig: unknown ArUco dictionary %r (e.g. DICT_5X5_250)" % self.dictionary)
        if self.target_id < 0:
            raise ValueError("MarkerConfig: target_id must be >= 0, got %r" % self.target_id)
        if not self.marker_length_m > 0.0:
            raise ValueError("MarkerConfig: marker_length_m must be positive, got %r" % self.marker_length_m)
        if not 0.0 < self.min_perimeter_rate < 4.0:
            raise ValueError("MarkerConfig: min_perimeter_rate must be in (0, 4), got %r" % self.min_perimeter_rate)
        if not 0.0 < self.size_tolerance < 1.0:
            raise ValueError("MarkerConfig: size_tolerance must be in (0, 1), got %r" % self.size_tolerance)


@dataclass(frozen=True)
class MarkerDetection:
    """One detected marker: its id and its four corners in image pixels (x, y), in the marker's own order
    (top-left, top-right, bottom-right, bottom-left of the printed marker)."""

    marker_id: int
    corners_px: np.ndarray  # (4, 2) float

    @property
    def centre_px(self) -> Tuple[float, float]:
        c = self.corners_px.mean(axis=0)
        return float(c[0]), float(c[1])


@dataclass(frozen=True)
class MarkerFix:
    """A detected marker placed on the ground: world ENU position (metres), map cell, and the side of the marker
    as cast on the ground (metres; compare with the printed size)."""

    marker_id: int
    x_m: float
    y_m: float
    cell_row: int
    cell_col: int
    ground_side_m: float


class MarkerDetector:
    """Finds ArUco markers in rgb8 images (or mono8 (H, W) images)."""

    def __init__(self, config: MarkerConfig = MarkerConfig()):
        self.config = config
        dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, config.dictionary))
        parameters = cv2.aruco.DetectorParameters()
        # Tuned on the emulator's views (uav4pe_vision.evaluation), against OpenCV's defaults:
        # - thresholding windows 3 and 13 px instead of 3, 13 and 23: a 256x192 frame has no use for the largest
        #   window, and dropping it halves the time;
        # - candidates need a perimeter of 10 % of the larger image side (about 6 px of marker side at 256 px,
        #   i.e. a 0.2 m marker up to 6 m away) instead of 3 %: far fewer noise contours, three times faster;
        # - bits sampled with 10 px per cell instead of 4: under a 1.5 px blur at 1.2 m the rate goes from about
        #   0.85 to 1.0 for a tenth of a millisecond.
        parameters.adaptiveThreshWinSizeMin = 3
        parameters.adaptiveThreshWinSizeMax = 13
        parameters.adaptiveThreshWinSizeStep = 10
        parameters.minMarkerPerimeterRate = config.min_perimeter_rate
        parameters.perspectiveRemovePixelPerCell = 10
        if config.subpixel:
            parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        self._detector = cv2.aruco.ArucoDetector(dictionary, parameters)

    def detect(self, image: np.ndarray) -> List[MarkerDetection]:
        check_image(image, "MarkerDetector.detect", mono_ok=True)
        grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
        corners, ids, _rejected = self._detector.detectMarkers(grey)
        if ids is None:
            return []
        return [MarkerDetection(int(marker_id), np.asarray(c, dtype=np.float64).reshape(4, 2))
                for marker_id, c in zip(ids.flatten(), corners)]


def locate_marker(detection: MarkerDetection, camera: PinholeCamera, pose: CameraPose, ground_z_m: float = 0.0,
                  cell_size_m: float = 0.25, start_cell: Tuple[int, int] = (8, 8)) -> Optional[MarkerFix]:
    """The detection cast onto the ground plane, or None when a corner's ray misses the ground."""
    ground = pixels_to_ground(camera, pose, detection.corners_px, ground_z_m)
    if not np.all(np.isfinite(ground)):
        return None
    x, y = ground.mean(axis=0)
    side = float(np.mean(np.linalg.norm(ground - np.roll(ground, -1, axis=0), axis=1)))
    row, col = world_to_cell(float(x), float(y), cell_size_m=cell_size_m, origin_cell=start_cell)
    return MarkerFix(detection.marker_id, float(x), float(y), int(row), int(col), side)


def plausible_size(fix: MarkerFix, config: MarkerConfig) -> bool:
    """True when the cast marker side is within the tolerance of the printed size."""
    return abs(fix.ground_side_m - config.marker_length_m) <= config.size_tolerance * config.marker_length_m
