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
                      "cv2 %s at %s. Install the pinned opencv-python-headless of requirements/runtime.txt into the venv (./setup.sh runtime)."
                      % (cv2.__version__, cv2.__file__))


@dataclass(frozen=True)
class MarkerConfig:
    """What to look for and how, in sizes relative to the image so that one setting serves every camera.

    dictionary: OpenCV predefined dictionary name; target_id: the marker id that is the mission's target;
    marker_length_m: side of the black square; size_tolerance: accepted relative error of the ground side
    computed from the pose (0.5 accepts 0.1..0.3 m for a 0.2 m marker); subpixel: refine corners.

    Detector parameters (see MarkerDetector for why these values):
    detection_width_px: candidates are searched in a copy of the image reduced to about this width (area
    averaging) when the image is wider; the corners are then refined on the full image. 0 searches the full image;
    threshold_window_min_rate / threshold_window_max_rate: smallest and largest adaptive-threshold window, as a
    fraction of the searched image's width (rounded to odd pixels, at least 3); threshold_window_count: windows
    tried from the smallest to the largest, evenly spaced;
    min_perimeter_rate: smallest marker perimeter as a fraction of the larger side of the searched image."""

    dictionary: str = "DICT_5X5_250"
    target_id: int = 0
    marker_length_m: float = 0.2
    size_tolerance: float = 0.5
    subpixel: bool = True
    min_perimeter_rate: float = 0.1
    detection_width_px: int = 320
    threshold_window_min_rate: float = 0.012
    threshold_window_max_rate: float = 0.09
    threshold_window_count: int = 3

    def __post_init__(self):
        if not self.dictionary.startswith("DICT_") or not hasattr(cv2.aruco, self.dictionary):
            raise ValueError("MarkerConfig: unknown ArUco dictionary %r (e.g. DICT_5X5_250)" % self.dictionary)
        checks = [
            (self.target_id >= 0, "target_id must be >= 0", self.target_id),
            (self.marker_length_m > 0.0, "marker_length_m must be positive", self.marker_length_m),
            (0.0 < self.min_perimeter_rate < 4.0, "min_perimeter_rate must be in (0, 4)", self.min_perimeter_rate),
            (0.0 < self.size_tolerance < 1.0, "size_tolerance must be in (0, 1)", self.size_tolerance),
            (self.detection_width_px == 0 or self.detection_width_px >= 64,
             "detection_width_px must be 0 (full image) or at least 64", self.detection_width_px),
            (0.0 < self.threshold_window_min_rate <= self.threshold_window_max_rate <= 0.5,
             "need 0 < threshold_window_min_rate <= threshold_window_max_rate <= 0.5",
             (self.threshold_window_min_rate, self.threshold_window_max_rate)),
            (1 <= self.threshold_window_count <= 10, "threshold_window_count must be in 1..10",
             self.threshold_window_count),
        ]
        for ok, message, value in checks:
            if not ok:
                raise ValueError("MarkerConfig: %s, got %r" % (message, value))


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


def threshold_windows_px(config: MarkerConfig, width_px: int) -> Tuple[int, int, int]:
    """(smallest, largest, step) adaptive-threshold window in pixels for a searched image `width_px` wide."""

    def odd(rate):
        return max(3, 2 * int(rate * width_px / 2.0) + 1)

    low, high = odd(config.threshold_window_min_rate), odd(config.threshold_window_max_rate)
    if config.threshold_window_count == 1 or high == low:
        return low, low, 1
    step = max(2, 2 * ((high - low) // (2 * (config.threshold_window_count - 1))))  # even: every window stays odd
    return low, high, step


class MarkerDetector:
    """Finds ArUco markers in rgb8 images (or mono8 (H, W) images) of any size.

    The defaults were tuned on the project's own scenarios (uav4pe_vision.evaluation) at 256x192, 640x480 and
    1280x720 against OpenCV's default DetectorParameters:
    - the search runs on the image reduced to about 320 px wide: blur, marker size and contour noise then measure
      the same in the searched image at every camera resolution, and a 1280x720 frame costs about what a 320x180
      one does (OpenCV's defaults take about a third of a second per noisy 1280x720 frame here, and fail on
      blurred 0.7 m views there whose 320-wide copy is sharp). A 0.2 m marker is still about 40 px wide at 1.2 m
      in the searched copy; the corners are refined on the full image, so the ground fix keeps its precision;
    - three thresholding windows from about 1.2 % to 9 % of the searched width (OpenCV's 3, 13 and 23 px at 256 px
      wide, 3, 15 and 27 px at 320) instead of OpenCV's fixed 3, 13 and 23 px at any size: windows fixed in pixels
      only see the edges of a large marker. The third window costs about 40 % more time but keeps motion-blurred
      markers (4 % of the width at 0.7 m: 0.87 with two windows, 1.0 with three, OpenCV's defaults 0.97..1.0);
    - candidates need a perimeter of 10 % of the larger side (about 6 px of marker side at 256 px, a 0.2 m marker
      up to 6 m away) instead of 3 %: far fewer noise contours, three times faster;
    - bits sampled with 10 px per cell instead of 4 (a property of the canonical marker image, not of the camera):
      under a 1.5 px blur at 1.2 m on 256x192 the rate goes from about 0.85 to 1.0 for a tenth of a millisecond.
    """

    def __init__(self, config: MarkerConfig = MarkerConfig()):
        self.config = config
        self._dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, config.dictionary))
        # (searched width, border) -> cv2.aruco.ArucoDetector: its windows depend on the width
        self._detectors = {}

    def _detector(self, width_px: int, min_distance_to_border_px: int):
        key = (width_px, min_distance_to_border_px)
        detector = self._detectors.get(key)
        if detector is None:
            parameters = cv2.aruco.DetectorParameters()
            # OpenCV drops candidates with a corner nearer the border than this (3 px by default): counted in
            # full-image pixels, or a marker that a full-size search keeps would be lost in the reduced copy
            parameters.minDistanceToBorder = min_distance_to_border_px
            low, high, step = threshold_windows_px(self.config, width_px)
            parameters.adaptiveThreshWinSizeMin = low
            parameters.adaptiveThreshWinSizeMax = high
            parameters.adaptiveThreshWinSizeStep = step
            parameters.minMarkerPerimeterRate = self.config.min_perimeter_rate
            parameters.perspectiveRemovePixelPerCell = 10
            if self.config.subpixel:
                parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
            detector = self._detectors[key] = cv2.aruco.ArucoDetector(self._dictionary, parameters)
        return detector

    def detect(self, image: np.ndarray) -> List[MarkerDetection]:
        check_image(image, "MarkerDetector.detect", mono_ok=True)
        grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
        height, width = grey.shape
        target_width = self.config.detection_width_px
        scale = width / float(target_width) if target_width and width > target_width else 1.0
        searched = grey
        if scale > 1.0:
            size = (max(1, int(round(width / scale))), max(1, int(round(height / scale))))
            searched = cv2.resize(grey, size, interpolation=cv2.INTER_AREA)
            scale = width / float(size[0])
        border_px = int(_MIN_DISTANCE_TO_BORDER_PX / scale)
        corners, ids, _rejected = self._detector(searched.shape[1], border_px).detectMarkers(searched)
        if ids is None:
            return []
        detections = []
        for marker_id, c in zip(ids.flatten(), corners):
            points = np.asarray(c, dtype=np.float32).reshape(4, 1, 2)
            if scale > 1.0:
                # corner (x, y) of a reduced pixel -> the full image's, pixel centres mapped onto each other
                points = (points + 0.5) * np.float32(scale) - 0.5
                if self.config.subpixel:
                    # the window OpenCV refines with in the searched copy (5 px each side), in full-image pixels
                    half = int(round(_SUBPIX_HALF_WINDOW_PX * scale))
                    cv2.cornerSubPix(grey, points, (half, half), (-1, -1), _SUBPIX_CRITERIA)
            detections.append(MarkerDetection(int(marker_id), points.reshape(4, 2).astype(np.float64)))
        return detections


_SUBPIX_HALF_WINDOW_PX = cv2.aruco.DetectorParameters().cornerRefinementWinSize
_MIN_DISTANCE_TO_BORDER_PX = cv2.aruco.DetectorParameters().minDistanceToBorder
_SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 30, 0.01)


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
