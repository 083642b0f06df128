"""Surface type under the UAV from the colour of the ground: the calibrated red is dangerous, the calibrated green is
safe, and every other colour is unknown.

The image is reduced to about `analysis_width_px` (area averaging, an integer factor: 256 px wide frames are halved,
1280 px ones divided by 10; this also averages the pixel noise), converted to HSV (OpenCV ranges: hue 0..179,
saturation and value 0..255) and every pixel is tested against two colour boxes, each bounded on all three axes.
The fractions are taken over a central window of the image (the ground right under the UAV, `roi_fraction` of the
width and height) and over the whole view.

The boxes are the calibrated ranges of the two carpets and nothing more: a colour the calibration did not see
inside a box (a reddish-brown, Mars-like soil such as RGB 150,75,45 at hue 9, an orange, a yellow-green, a grey)
falls in neither and reads UNKNOWN, which the navigation treats as "not known to be safe". The defaults are what
`python -m uav4pe_vision.calibrate` proposes for the emulator's ground (seed 0; views filled with each ground class
at 0.7 m and 1.2 m, brightness gains 0.4..1.6 pooled, the 1st..99th percentiles of each axis widened by hue 2,
saturation 20 and value 15 levels):
- red carpet: hue 176..179 and 0..1, saturation 195..222, value 63..255 -> box hue 174..3, saturation 175..242,
  value 48..255;
- green carpet: hue 59..67, saturation 151..183, value 53..254 -> box hue 57..69, saturation 131..203, value 38..255;
- floor, boundary floor and the surround beyond the map: saturation 0..74 at any hue and value, in neither box.
A real camera sees other hues and saturations: calibrate it on its own images (see the package README); the tool
writes the `surface:` boxes for vision.yaml and refuses boxes that do not separate the classes it was given.

The decision is conservative for landing: DANGEROUS as soon as `dangerous_min_fraction` of the window is red; SAFE
only when at least `safe_min_fraction` is green and less than `dangerous_min_fraction` is red; otherwise UNKNOWN.
"""
import enum
from dataclasses import dataclass
from typing import Tuple

import cv2
import numpy as np

from uav4pe_vision.image_codec import check_image


class SurfaceType(enum.IntEnum):
    """Surface classes, numbered as the map cell codes (and the original vision node's surface_type Int8)."""

    SAFE = 0
    UNKNOWN = 1
    DANGEROUS = -3


@dataclass(frozen=True)
class HsvBox:
    """An HSV colour box in OpenCV ranges. Hue may wrap: hue_low > hue_high means [hue_low, 179] + [0, hue_high]."""

    hue_low: int
    hue_high: int
    saturation_min: int
    value_min: int
    saturation_max: int = 255
    value_max: int = 255

    def __post_init__(self):
        if not (0 <= self.hue_low <= 179 and 0 <= self.hue_high <= 179):
            raise ValueError("HsvBox: hue limits must be in 0..179, got %d..%d" % (self.hue_low, self.hue_high))
        for name in ("saturation_min", "value_min", "saturation_max", "value_max"):
            if not 0 <= getattr(self, name) <= 255:
                raise ValueError("HsvBox: %s must be in 0..255, got %r" % (name, getattr(self, name)))
        if self.saturation_min > self.saturation_max or self.value_min > self.value_max:
            raise ValueError("HsvBox: a minimum is above its maximum in %r" % (self,))

    @classmethod
    def from_mapping(cls, value, where: str = "box") -> "HsvBox":
        """From the YAML form {hue: [low, high], saturation: [min, max], value: [min, max]}; ValueError naming
        `where` and the key otherwise."""
        keys = ("hue", "saturation", "value")
        if not isinstance(value, dict) or set(value) != set(keys):
            raise ValueError("%s: expected {hue: [low, high], saturation: [min, max], value: [min, max]}, got %r"
                             % (where, value))
        limits = []
        for key in keys:
            pair = value[key]
            if (not isinstance(pair, (list, tuple)) or len(pair) != 2
                    or not all(isinstance(v, int) and not isinstance(v, bool) for v in pair)):
                raise ValueError("%s.%s: expected two integers [low, high], got %r" % (where, key, pair))
            limits.append(pair)
        (hue_low, hue_high), (s_min, s_max), (v_min, v_max) = limits
        try:
            return cls(hue_low, hue_high, s_min, v_min, s_max, v_max)
        except ValueError as err:
            raise ValueError("%s: %s" % (where, err)) from None

    def to_mapping(self) -> dict:
        return {"hue": [self.hue_low, self.hue_high], "saturation": [self.saturation_min, self.saturation_max],
                "value": [self.value_min, self.value_max]}

    def mask(self, hsv: np.ndarray) -> np.ndarray:
        """uint8 mask (255 inside the box) of an HSV image."""
        if self.hue_low <= self.hue_high:
            return cv2.inRange(hsv, (self.hue_low, self.saturation_min, self.value_min),
                               (self.hue_high, self.saturation_max, self.value_max))
        upper = cv2.inRange(hsv, (self.hue_low, self.saturation_min, self.value_min),
                            (179, self.saturation_max, self.value_max))
        lower = cv2.inRange(hsv, (0, self.saturation_min, self.value_min),
                            (self.hue_high, self.saturation_max, self.value_max))
        return cv2.bitwise_or(upper, lower)


@dataclass(frozen=True)
class SurfaceConfig:
    """Thresholds of the surface classifier (see the module docstring for how the defaults were calibrated).

    red / green: the calibrated colour boxes of dangerous and safe ground;
    roi_fraction: side of the central window as a fraction of the image width and height (0 < f <= 1);
    dangerous_min_fraction / safe_min_fraction: window fractions that declare DANGEROUS / SAFE;
    analysis_width_px: the image is reduced by an integer factor to about this width before the colours are read.
    """

    red: HsvBox = HsvBox(hue_low=174, hue_high=3, saturation_min=175, saturation_max=242, value_min=48, value_max=255)
    green: HsvBox = HsvBox(hue_low=57, hue_high=69, saturation_min=131, saturation_max=203, value_min=38,
                           value_max=255)
    roi_fraction: float = 0.3
    dangerous_min_fraction: float = 0.2
    safe_min_fraction: float = 0.6
    analysis_width_px: int = 128

    def __post_init__(self):
        if not 0.0 < self.roi_fraction <= 1.0:
            raise ValueError("SurfaceConfig: roi_fraction must be in (0, 1], got %r" % self.roi_fraction)
        if not (isinstance(self.analysis_width_px, int) and self.analysis_width_px >= 16):
            raise ValueError("SurfaceConfig: analysis_width_px must be an integer >= 16, got %r"
                             % (self.analysis_width_px,))
        for name in ("dangerous_min_fraction", "safe_min_fraction"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ValueError("SurfaceConfig: %s must be in (0, 1], got %r" % (name, getattr(self, name)))


@dataclass(frozen=True)
class SurfaceObservation:
    """What the classifier saw. Fractions are of pixels, 0..1; `roi_*` over the central window, `view_*` over
    the whole image; roi_box_px is (left, top, right, bottom) of the window in image pixels (right/bottom
    exclusive)."""

    surface_type: SurfaceType
    roi_safe_fraction: float
    roi_dangerous_fraction: float
    view_safe_fraction: float
    view_dangerous_fraction: float
    roi_box_px: Tuple[int, int, int, int]


def roi_box(width_px: int, height_px: int, roi_fraction: float) -> Tuple[int, int, int, int]:
    """The central window (left, top, right, bottom), at least one pixel."""
    w = max(1, int(round(width_px * roi_fraction)))
    h = max(1, int(round(height_px * roi_fraction)))
    left = (width_px - w) // 2
    top = (height_px - h) // 2
    return left, top, left + w, top + h


def analysis_hsv(image_rgb: np.ndarray, analysis_width_px: int) -> np.ndarray:
    """The HSV image the classifier reads: `image_rgb` reduced by the integer factor that brings its width nearest
    to `analysis_width_px` (area averaging), then converted. The calibration measures the same image."""
    check_image(image_rgb, "classify_surface")
    height, width = image_rgb.shape[:2]
    factor = max(1, min(int(round(width / float(analysis_width_px))), height))
    if factor > 1:
        image_rgb = cv2.resize(image_rgb, (width // factor, height // factor), interpolation=cv2.INTER_AREA)
    return cv2.cvtColor(image_rgb, cv2.COLOR_RGB2HSV)


def classify_surface(image_rgb: np.ndarray, config: SurfaceConfig = SurfaceConfig()) -> SurfaceObservation:
    """Classify the ground in an rgb8 image (height, width, 3)."""
    check_image(image_rgb, "classify_surface")
    height, width = image_rgb.shape[:2]
    hsv = analysis_hsv(image_rgb, config.analysis_width_px)
    red = config.red.mask(hsv)
    green = config.green.mask(hsv)
    sh, sw = hsv.shape[:2]
    left, top, right, bottom = roi_box(sw, sh, config.roi_fraction)
    roi_pixels = float((right - left) * (bottom - top))
    roi_red = cv2.countNonZero(red[top:bottom, left:right]) / roi_pixels
    roi_green = cv2.countNonZero(green[top:bottom, left:right]) / roi_pixels
    view_pixels = float(sh * sw)
    view_red = cv2.countNonZero(red) / view_pixels
    view_green = cv2.countNonZero(green) / view_pixels
    if roi_red >= config.dangerous_min_fraction:
        surface = SurfaceType.DANGEROUS
    elif roi_green >= config.safe_min_fraction:
        surface = SurfaceType.SAFE
    else:
        surface = SurfaceType.UNKNOWN
    return SurfaceObservation(surface, roi_green, roi_red, view_green, view_red,
                              roi_box(width, height, config.roi_fraction))
