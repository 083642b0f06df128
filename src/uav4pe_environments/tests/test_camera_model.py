"""The pinhole model of the downward camera: projection, back-projection and the image orientation."""
import math

import numpy as np
import pytest

from uav4pe_environments.camera_model import (CameraPose, PinholeCamera, ground_to_image_homography,
                                              pixels_to_ground)

CAMERA = PinholeCamera.from_horizontal_fov(256, 192, 1.166746)


def project(camera, pose, xy):
    h = ground_to_image_homography(camera, pose)
    p = h @ np.array([xy[0], xy[1], 1.0])
    return p[:2] / p[2]


def test_focal_length_from_the_field_of_view_matches_the_original_gazebo_camera():
    assert CAMERA.fx_px == pytest.approx(193.94, abs=0.05)  # oak_d_RGB: focal length 193.9393 px
    assert CAMERA.hfov_rad == pytest.approx(1.166746)
    assert (CAMERA.cx_px, CAMERA.cy_px) == (127.5, 95.5)
    width, height = CAMERA.footprint_m(1.2)
    assert width == pytest.approx(2 * 1.2 * math.tan(1.166746 / 2), rel=1e-9)
    assert height == pytest.approx(width * 192 / 256)


def test_point_below_the_camera_projects_to_the_principal_point():
    pose = CameraPose(0.4, -0.3, 1.2, yaw_rad=0.9)
    assert project(CAMERA, pose, (0.4, -0.3)) == pytest.approx([127.5, 95.5])


def test_image_top_is_forward_and_image_left_is_the_body_left():
    pose = CameraPose(0.0, 0.0, 1.0)  # yaw 0: forward is +x (east), left is +y
    u, v = project(CAMERA, pose, (0.2, 0.0))
    assert u == pytest.approx(127.5) and v == pytest.approx(95.5 - CAMERA.fy_px * 0.2)
    u, v = project(CAMERA, pose, (0.0, 0.2))
    assert u == pytest.approx(127.5 - CAMERA.fx_px * 0.2) and v == pytest.approx(95.5)
    # Yawed by +90 degrees (forward = +y), the +y point moves to the top of the image.
    u, v = project(CAMERA, CameraPose(0.0, 0.0, 1.0, yaw_rad=math.pi / 2), (0.0, 0.2))
    assert u == pytest.approx(127.5) and v == pytest.approx(95.5 - CAMERA.fy_px * 0.2)


@pytest.mark.parametrize("roll, pitch, yaw", [(0.0, 0.0, 0.0), (0.05, -0.08, 2.0), (-0.1, 0.1, -1.3)])
def test_back_projection_inverts_the_projection_at_any_attitude(roll, pitch, yaw):
    pose = CameraPose(1.0, 0.5, 0.9, yaw, roll, pitch, camera_offset_body_m=(0.01, 0.0, -0.0425))
    rng = np.random.default_rng(4)
    pixels = np.column_stack([rng.uniform(0, 255, 20), rng.uniform(0, 191, 20)])
    ground = pixels_to_ground(CAMERA, pose, pixels)
    again = np.array([project(CAMERA, pose, g) for g in ground])
    assert again == pytest.approx(pixels, abs=1e-6)


def test_a_higher_camera_sees_a_smaller_marker():
    near = project(CAMERA, CameraPose(0, 0, 0.7), (0.1, 0.0)) - project(CAMERA, CameraPose(0, 0, 0.7), (-0.1, 0.0))
    far = project(CAMERA, CameraPose(0, 0, 1.2), (0.1, 0.0)) - project(CAMERA, CameraPose(0, 0, 1.2), (-0.1, 0.0))
    assert abs(near[1]) / abs(far[1]) == pytest.approx(1.2 / 0.7)


def test_rays_above_the_horizon_give_nan_and_a_camera_below_ground_is_an_error():
    tilted = CameraPose(0.0, 0.0, 1.0, pitch_rad=math.radians(80))  # looking almost forward
    ground = pixels_to_ground(CAMERA, tilted, [(127.5, 0.0), (127.5, 191.0)])
    assert np.isnan(ground[0]).all() != np.isnan(ground[1]).all()
    with pytest.raises(ValueError, match="not above the ground"):
        ground_to_image_homography(CAMERA, CameraPose(0.0, 0.0, -0.1))


def test_distortion_is_removed_before_casting_rays():
    distorted = PinholeCamera(256, 192, 193.9, 193.9, 127.5, 95.5, (-0.108, 0.128, 0.0, 0.0, -0.042))
    pose = CameraPose(0.0, 0.0, 1.0)
    centre = pixels_to_ground(distorted, pose, [(127.5, 95.5)])[0]
    corner_ideal = pixels_to_ground(CAMERA, pose, [(0.0, 0.0)])[0]
    corner_distorted = pixels_to_ground(distorted, pose, [(0.0, 0.0)])[0]
    assert centre == pytest.approx([0.0, 0.0], abs=1e-9)
    # Barrel distortion (k1 < 0) squeezes the border, so the corner pixel looks further out once undistorted.
    assert np.linalg.norm(corner_distorted) > np.linalg.norm(corner_ideal) * 1.01


def test_invalid_intrinsics_are_rejected():
    with pytest.raises(ValueError, match="field of view"):
        PinholeCamera.from_horizontal_fov(256, 192, 3.5)
    with pytest.raises(ValueError, match="image size"):
        PinholeCamera(0, 192, 1.0, 1.0, 0.0, 0.0)


def test_a_camera_mounted_a_quarter_turn_left_has_the_body_left_at_the_image_top():
    pose = CameraPose(0.0, 0.0, 1.0, camera_yaw_body_rad=math.pi / 2)  # body forward = +x, left = +y
    u, v = project(CAMERA, pose, (0.0, 0.2))
    assert u == pytest.approx(127.5) and v == pytest.approx(95.5 - CAMERA.fy_px * 0.2)
    u, v = project(CAMERA, pose, (0.2, 0.0))  # forward is now on the image's right
    assert u == pytest.approx(127.5 + CAMERA.fx_px * 0.2) and v == pytest.approx(95.5)
    ground = pixels_to_ground(CAMERA, pose, [(10.0, 20.0)])[0]
    assert project(CAMERA, pose, ground) == pytest.approx([10.0, 20.0])
