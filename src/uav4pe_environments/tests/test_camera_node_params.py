"""Parameters of the emulated camera node and its camera mount from tf2 (parsed without a ROS master)."""
import math

import pytest

from uav4pe_environments import frames, ros_frames
from uav4pe_environments.camera import CameraConfig
from uav4pe_environments.camera_model import mount_rotation
from uav4pe_environments.camera_node import camera_config_from_params, with_mount


def getter(values):
    return lambda name, default: values.get(name, default)


def test_defaults_and_overrides():
    assert camera_config_from_params(getter({})) == CameraConfig()
    config = camera_config_from_params(getter({"~width_px": 416, "~height_px": 416, "~rate_hz": 20}))
    assert (config.width_px, config.height_px, config.rate_hz) == (416, 416, 20.0)


def test_the_mount_comes_from_the_static_transform():
    mount = ros_frames.transform_stamped(None, "base_link", "camera_optical", (0.05, 0.0, -0.0425),
                                         frames.matrix_to_quaternion(mount_rotation(math.pi / 2)))
    config = with_mount(CameraConfig(), mount)
    assert config.camera_offset_body_m == pytest.approx((0.05, 0.0, -0.0425))
    assert config.camera_yaw_body_rad == pytest.approx(math.pi / 2)
    tilted = ros_frames.transform_stamped(None, "base_link", "camera_optical", (0, 0, 0),
                                          frames.euler_to_quaternion(0.0, 0.3, 0.0))
    with pytest.raises(ValueError, match="does not look straight down"):
        with_mount(CameraConfig(), tilted)


@pytest.mark.parametrize("values, message", [
    ({"~width_px": 256.5}, "~width_px: expected an integer"),
    ({"~rate_hz": "fast"}, "~rate_hz: expected a number"),
    ({"~noise_std": True}, "~noise_std: expected a number"),
    ({"~rate_hz": -1.0}, "rate_hz must be positive"),
])
def test_bad_parameters_are_named(values, message):
    with pytest.raises(ValueError, match=message):
        camera_config_from_params(getter(values))
