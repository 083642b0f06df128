"""Surface type under the UAV from the colour of the ground: red is dangerous, green is safe, anything else unknown.

The image is halved with area averaging (which also halves the pixel noise), converted to HSV (OpenCV ranges:
hue 0..179, saturation and value 0..255) and every pixel is tested against two colour boxes. The fractions are
taken over a central window of the image (the ground right under the UAV, `roi_fraction` of the width and height)
and over the whole view.

Calibration of the default thresholds (reproduce with `python -m uav4pe_vision.calibrate`): views filled with
each ground class of the emulator were rendered at 0.7 m and 1.2 m with the default pixel noise, at brightness gains
0.4..1.6, and their HSV values measured (1st..99th percentiles, seed 0):
- red carpet: hue 176..179 and 0..2, saturation 191..223, value 59..255;
- green carpet: hue 59..67, saturation 150..183, value 50..255;
- floor, boundary floor and the surround beyond the map: saturation 0..75 at any hue and value.
The boxes keep a wide margin around the carpets (hue +-10 and more, saturation down to 110 / 100, value down to 40)
so that real carpets, whose hue and saturation spread more, still fall inside, while every grey stays at least 35
saturation levels out. With them the red box accepts 100 % of red-carpet pixels and the green box 100 % of green,
and neither accepts any pixel of the other classes, at every gain. A real camera is re-calibrated by setting the box
limits as vision node parameters.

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

    roi_fraction: side of the central window as a fraction of the image width and height (0 < f <= 1);
    dangerous_min_fraction / safe_min_fraction: window fractions that declare DANGEROUS / SAFE.
    """

    red: HsvBox = HsvBox(hue_low=165, hue_high=10, saturation_min=110, value_min=40)
    green: HsvBox = HsvBox(hue_low=45, hue_high=85, saturation_min=100, value_min=40)
    roi_fraction: float = 0.3
    dangerous_min_fraction: float = 0.2
    safe_min_fraction: float = 0.6

    def __post_init__(self):
        if not 0.0 < self.roi_fraction <= 1.0:
            raise ValueError("SurfaceConfig: roi_fraction must be in (0, 1], got %r" % self.roi_fraction)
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


def classify_surface(image_rgb: np.ndarray, config: SurfaceConfig = SurfaceConfig()) -> SurfaceObservation:
    """Classify the ground in an rgb8 image (height, width, 3)."""
    check_image(image_rgb, "classify_surface")
    height, width = image_rgb.shape[:2]
    if width >= 64 and height >= 64:
        small = cv2.resize(image_rgb, (width // 2, height // 2), interpolation=cv2.INTER_AREA)
    else:
        small = image_rgb
    hsv = cv2.cvtColor(small, cv2.COLOR_RGB2HSV)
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
