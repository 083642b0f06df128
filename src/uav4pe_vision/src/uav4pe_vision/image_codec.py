"""sensor_msgs/Image and CompressedImage payloads <-> rgb8 numpy arrays, with the checks a node needs.

Written out here instead of using cv_bridge: cv_bridge's C++ part links Debian's OpenCV 4.6 while the vision core
needs the pinned opencv-python-headless (>= 4.7, for cv2.aruco.ArucoDetector); without cv_bridge a vision process
loads a single OpenCV. The conversions are a few lines of numpy, and every malformed message (unknown encoding,
size fields that disagree, truncated data, undecodable JPEG) raises ImageFormatError with a one-line reason.
"""
from typing import Dict, Tuple

import cv2
import numpy as np

# encoding -> (channels, conversion to RGB or None)
_ENCODINGS: Dict[str, Tuple[int, int]] = {
    "rgb8": (3, -1),
    "bgr8": (3, cv2.COLOR_BGR2RGB),
    "rgba8": (4, cv2.COLOR_RGBA2RGB),
    "bgra8": (4, cv2.COLOR_BGRA2RGB),
    "mono8": (1, cv2.COLOR_GRAY2RGB),
    "8UC3": (3, -1),  # as rgb8: generic 3-channel 8-bit images carry no channel order
}


class ImageFormatError(ValueError):
    """A message whose pixels cannot be used; the text says why."""


def check_image(image, where: str, mono_ok: bool = False) -> np.ndarray:
    """``image`` if it is a non-empty rgb8 array (H, W, 3) of uint8 (or mono8 (H, W) with ``mono_ok``), else a
    ValueError that names ``where``, the expected shape and dtype, and what came instead (``None`` is what
    ``cv2.imread`` returns for a file it cannot read)."""
    expected = "an rgb8 image: numpy uint8 array (H, W, 3)" + (" or mono8 (H, W)" if mono_ok else "")
    if not isinstance(image, np.ndarray):
        hint = " (cv2.imread returns None for a file it cannot read)" if image is None else ""
        raise ValueError("%s: expected %s, got %s%s" % (where, expected, type(image).__name__, hint))
    shape_ok = (image.ndim == 3 and image.shape[2] == 3) or (mono_ok and image.ndim == 2)
    if not shape_ok or image.dtype != np.uint8:
        raise ValueError("%s: expected %s, got %s array of shape %s" % (where, expected, image.dtype,
                                                                       tuple(image.shape)))
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise ValueError("%s: expected %s, got an empty image of shape %s" % (where, expected, tuple(image.shape)))
    return image


def image_from_raw(encoding: str, height: int, width: int, step: int, data: bytes) -> np.ndarray:
    """The pixels of a sensor_msgs/Image as an rgb8 array (height, width, 3); a copy, never a view of `data`."""
    if encoding not in _ENCODINGS:
        raise ImageFormatError("unsupported encoding '%s' (supported: %s)" % (encoding, ", ".join(sorted(_ENCODINGS))))
    channels, conversion = _ENCODINGS[encoding]
    if height <= 0 or width <= 0:
        raise ImageFormatError("image size %dx%d is empty" % (width, height))
    if step < width * channels:
        raise ImageFormatError("step %d is smaller than width %d x %d channels" % (step, width, channels))
    if len(data) < step * height:
        raise ImageFormatError("data has %d bytes, %d expected (step %d x height %d)"
                               % (len(data), step * height, step, height))
    rows = np.frombuffer(data, dtype=np.uint8, count=step * height).reshape(height, step)
    pixels = rows[:, :width * channels].reshape(height, width, channels) if channels > 1 else rows[:, :width]
    if conversion == -1:
        return np.ascontiguousarray(pixels).copy()
    return cv2.cvtColor(np.ascontiguousarray(pixels), conversion)


def image_from_compressed(data: bytes) -> np.ndarray:
    """A JPEG or PNG payload (sensor_msgs/CompressedImage.data) as an rgb8 array."""
    if not data:
        raise ImageFormatError("compressed image has no data")
    decoded = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_COLOR)
    if decoded is None:
        raise ImageFormatError("compressed image data (%d bytes) could not be decoded" % len(data))
    return cv2.cvtColor(decoded, cv2.COLOR_BGR2RGB)


def encode_jpeg(image_rgb: np.ndarray, quality: int = 80) -> bytes:
    """JPEG bytes of an rgb8 array (for sensor_msgs/CompressedImage with format 'jpeg')."""
    ok, buffer = cv2.imencode(".jpg", cv2.cvtColor(image_rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise ImageFormatError("JPEG encoding failed for an image of shape %r" % (image_rgb.shape,))
    return buffer.tobytes()
