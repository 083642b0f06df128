"""The vision node's settings: one loader from a parameter mapping (ROS private parameters or a YAML file) to
typed records, with errors that name the source and the key.

Keys (all optional; the defaults are the emulator's camera and the calibrated thresholds):

    transport: raw | compressed        the type of the `image` topic (sensor_msgs/Image or CompressedImage)
    max_frame_age_s: 0.5               frames older than this (ROS time - image stamp) are dropped, not processed
    tf_wait_s: 0.2                     wall seconds a frame waits for tf2 to have the camera's pose at its stamp
    camera_frame: ""                   the camera's tf frame; "" takes each image's frame_id
    map_frame: map                     the frame of the marker positions (the mission map)
    annotated_rate_hz: 5.0             most annotated images per second (only while someone subscribes)
    jpeg_quality: 80                   of the annotated image
    use_camera_info: true              take the camera model from the `camera_info` topic once it arrives
    width_px: 256, height_px: 192, hfov_rad: 1.166746   the camera model until (or without) camera_info
    ground_z_m: 0.0, cell_size_m: 0.25, start_cell: [8, 8]   the ground plane and the map grid of the fixes
(The camera's place on the UAV is no setting here: it is the static base_link -> camera_optical transform of the
hardware manifest, which tf2 gives together with the UAV's pose.)
    surface: {roi_fraction, dangerous_min_fraction, safe_min_fraction, analysis_width_px,
              red: {hue: [low, high], saturation: [min, max], value: [min, max]}, green: {...}}
    markers: {dictionary, target_id, marker_length_m, size_tolerance, subpixel, min_perimeter_rate,
              detection_width_px, threshold_window_min_rate, threshold_window_max_rate, threshold_window_count}
(uav4pe_vision.surface.SurfaceConfig and uav4pe_vision.markers.MarkerConfig say what each one means.)
"""
from dataclasses import dataclass, fields
from typing import Any, Mapping, Tuple

from uav4pe_environments.camera_model import PinholeCamera
from uav4pe_vision.markers import MarkerConfig
from uav4pe_vision.pipeline import VisionConfig
from uav4pe_vision.surface import HsvBox, SurfaceConfig


class VisionConfigError(ValueError):
    """A setting that cannot be used; the message names the source and the key."""


@dataclass(frozen=True)
class NodeSettings:
    transport: str = "raw"
    max_frame_age_s: float = 0.5
    tf_wait_s: float = 0.2
    camera_frame: str = ""
    map_frame: str = "map"
    annotated_rate_hz: float = 5.0
    jpeg_quality: int = 80
    use_camera_info: bool = True
    width_px: int = 256
    height_px: int = 192
    hfov_rad: float = 1.166746

    def camera(self) -> PinholeCamera:
        return PinholeCamera.from_horizontal_fov(self.width_px, self.height_px, self.hfov_rad)


_NODE_KEYS = {f.name for f in fields(NodeSettings)}
_VISION_KEYS = {"ground_z_m", "cell_size_m", "start_cell", "surface", "markers"}


def _number(value: Any, where: str, kind=float):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (kind is int and not isinstance(value, int)):
        raise VisionConfigError("%s: expected %s, got %r" % (where, "an integer" if kind is int else "a number", value))
    return kind(value)


def _mapping(value: Any, where: str) -> Mapping:
    if not isinstance(value, Mapping):
        raise VisionConfigError("%s: expected a mapping of keys, got %r" % (where, value))
    return value


def _box(value: Any, where: str) -> HsvBox:
    try:
        return HsvBox.from_mapping(value, where)
    except ValueError as err:
        raise VisionConfigError(str(err)) from None


def load_settings(params: Mapping, source: str = "parameters") -> Tuple[NodeSettings, VisionConfig]:
    """Parse a mapping of the keys above; unknown keys and bad values raise VisionConfigError."""
    params = _mapping(params, source)
    unknown = sorted(set(params) - _NODE_KEYS - _VISION_KEYS)
    if unknown:
        raise VisionConfigError("%s: unknown key(s) %s (known: %s)"
                                % (source, ", ".join(unknown), ", ".join(sorted(_NODE_KEYS | _VISION_KEYS))))
    node = {}
    for key in _NODE_KEYS & set(params):
        value, where = params[key], "%s: %s" % (source, key)
        if key == "transport":
            if value not in ("raw", "compressed"):
                raise VisionConfigError("%s: expected 'raw' or 'compressed', got %r" % (where, value))
        elif key == "use_camera_info":
            if not isinstance(value, bool):
                raise VisionConfigError("%s: expected true or false, got %r" % (where, value))
        elif key in ("camera_frame", "map_frame"):
            if not isinstance(value, str) or (key == "map_frame" and not value):
                raise VisionConfigError("%s: expected a frame name, got %r" % (where, value))
        elif key in ("width_px", "height_px", "jpeg_quality"):
            value = _number(value, where, int)
        else:
            value = _number(value, where)
        node[key] = value
    settings = NodeSettings(**node)
    checks = [("max_frame_age_s", settings.max_frame_age_s > 0.0), ("tf_wait_s", settings.tf_wait_s >= 0.0),
              ("annotated_rate_hz", settings.annotated_rate_hz >= 0.0),
              ("jpeg_quality", 1 <= settings.jpeg_quality <= 100),
              ("width_px", settings.width_px > 0), ("height_px", settings.height_px > 0),
              ("hfov_rad", 0.0 < settings.hfov_rad < 3.14159)]
    for key, ok in checks:
        if not ok:
            raise VisionConfigError("%s: %s: value %r out of range" % (source, key, getattr(settings, key)))

    surface_params = _mapping(params.get("surface", {}), "%s: surface" % source)
    surface_kwargs = {}
    for key, value in surface_params.items():
        where = "%s: surface.%s" % (source, key)
        if key in ("red", "green"):
            surface_kwargs[key] = _box(value, where)
        elif key in ("roi_fraction", "dangerous_min_fraction", "safe_min_fraction"):
            surface_kwargs[key] = _number(value, where)
        elif key == "analysis_width_px":
            surface_kwargs[key] = _number(value, where, int)
        else:
            raise VisionConfigError("%s: unknown key (known: analysis_width_px, dangerous_min_fraction, green, red, "
                                    "roi_fraction, safe_min_fraction)" % where)
    marker_params = _mapping(params.get("markers", {}), "%s: markers" % source)
    marker_kwargs = {}
    kinds = {"dictionary": str, "target_id": int, "marker_length_m": float, "size_tolerance": float,
             "min_perimeter_rate": float, "subpixel": bool, "detection_width_px": int,
             "threshold_window_min_rate": float, "threshold_window_max_rate": float, "threshold_window_count": int}
    for key, value in marker_params.items():
        where = "%s: markers.%s" % (source, key)
        if key not in kinds:
            raise VisionConfigError("%s: unknown key (known: %s)" % (where, ", ".join(sorted(kinds))))
        if kinds[key] in (str, bool):
            if not isinstance(value, kinds[key]):
                raise VisionConfigError("%s: expected a %s, got %r" % (where, kinds[key].__name__, value))
        else:
            value = _number(value, where, kinds[key])
        marker_kwargs[key] = value
    start_cell = params.get("start_cell", [8, 8])
    if not isinstance(start_cell, (list, tuple)) or len(start_cell) != 2:
        raise VisionConfigError("%s: start_cell: expected [row, col], got %r" % (source, start_cell))
    try:
        vision = VisionConfig(surface=SurfaceConfig(**surface_kwargs), markers=MarkerConfig(**marker_kwargs),
                              ground_z_m=_number(params.get("ground_z_m", 0.0), "%s: ground_z_m" % source),
                              cell_size_m=_number(params.get("cell_size_m", 0.25), "%s: cell_size_m" % source),
                              start_cell=tuple(_number(v, "%s: start_cell" % source, int) for v in start_cell))
    except VisionConfigError:
        raise
    except ValueError as err:
        raise VisionConfigError("%s: %s" % (source, err)) from None
    if not vision.cell_size_m > 0.0:
        raise VisionConfigError("%s: cell_size_m: must be positive, got %r" % (source, vision.cell_size_m))
    return settings, vision
