"""Parameters of the emulated camera node (parsed without a ROS master)."""
import pytest

from uav4pe_environments.camera import CameraConfig
from uav4pe_environments.camera_node import camera_config_from_params


def getter(values):
    return lambda name, default: values.get(name, default)


def test_defaults_and_overrides():
    assert camera_config_from_params(getter({})) == CameraConfig()
    config = camera_config_from_params(getter({"~width_px": 416, "~height_px": 416, "~rate_hz": 20,
                                               "~camera_offset_body_m": [0, 0, -0.0425]}))
    assert (config.width_px, config.height_px, config.rate_hz) == (416, 416, 20.0)
    assert config.camera_offset_body_m == (0.0, 0.0, -0.0425)


@pytest.mark.parametrize("values, message", [
    ({"~width_px": 256.5}, "~width_px: expected an integer"),
    ({"~rate_hz": "fast"}, "~rate_hz: expected a number"),
    ({"~noise_std": True}, "~noise_std: expected a number"),
    ({"~rate_hz": -1.0}, "rate_hz must be positive"),
    ({"~camera_offset_body_m": [0, 0]}, "~camera_offset_body_m: expected \\[x, y, z\\]"),
])
def test_bad_parameters_are_named(values, message):
    with pytest.raises(ValueError, match=message):
        camera_config_from_params(getter(values))
