"""The emulator's downward camera renderer: what it draws where, determinism, and its settings."""
import math

import numpy as np
import pytest

from uav4pe_environments.camera import (MARKER_BLACK_RGB, OUTSIDE_RGB, CameraConfig, DownwardCamera,
                                        add_gaussian_noise)
from uav4pe_environments.camera_model import ground_to_image_homography
from uav4pe_environments.maps import load_map
from uav4pe_environments.geometry import cell_to_world


@pytest.fixture(scope="module")
def grid_map():
    return load_map("map-16A")


@pytest.fixture(scope="module")
def camera(grid_map):
    return DownwardCamera.from_grid_map(grid_map, CameraConfig(), np.random.default_rng(0))


@pytest.fixture(scope="module")
def quiet_camera(grid_map):
    return DownwardCamera.from_grid_map(grid_map, CameraConfig(noise_std=0.0), np.random.default_rng(0))


def centre_rgb(image, half=10):
    h, w = image.shape[:2]
    return image[h // 2 - half:h // 2 + half, w // 2 - half:w // 2 + half].reshape(-1, 3).mean(axis=0)


def test_frame_is_rgb8_of_the_configured_size(camera):
    frame = camera.render(camera.pose(0.0, 0.0, 1.2))
    assert frame.shape == (192, 256, 3) and frame.dtype == np.uint8
    small = DownwardCamera(np.ones((5, 5), np.int8), 0.25, (2, 2), CameraConfig(width_px=64, height_px=48))
    assert small.render(small.pose(0.0, 0.0, 1.0)).shape == (48, 64, 3)


def test_dangerous_cells_are_red_safe_cells_green_and_others_neutral(quiet_camera, grid_map):
    red_cell, green_cell, floor_cell = (8, 2), (8, 8), (4, 10)
    assert grid_map.cells[red_cell] == -3 and grid_map.cells[green_cell] == 0 and grid_map.cells[floor_cell] == 1
    r, g, b = centre_rgb(quiet_camera.render(quiet_camera.pose(*cell_to_world(*red_cell), 1.2)))
    assert r > g + 80 and r > b + 80
    r, g, b = centre_rgb(quiet_camera.render(quiet_camera.pose(*cell_to_world(*green_cell), 1.2)))
    assert g > r + 60 and g > b + 60
    rgb = centre_rgb(quiet_camera.render(quiet_camera.pose(*cell_to_world(*floor_cell), 1.2)))
    assert rgb.max() - rgb.min() < 30 and 100 < rgb.mean() < 200


def test_beyond_the_map_is_the_dark_surround(quiet_camera):
    frame = quiet_camera.render(quiet_camera.pose(8.0, 0.0, 1.2))
    assert np.abs(frame.reshape(-1, 3).mean(axis=0) - np.array(OUTSIDE_RGB)).max() < 8


def marker_box(image):
    """Bounding box (left, top, right, bottom) of the marker's black pixels."""
    dark = np.all(np.abs(image.astype(int) - np.array(MARKER_BLACK_RGB)) < 40, axis=2)
    rows, cols = np.nonzero(dark)
    return cols.min(), rows.min(), cols.max(), rows.max()


@pytest.mark.parametrize("altitude_m", [1.2, 0.7])
def test_marker_is_drawn_on_the_target_cell_with_the_perspective_size(quiet_camera, grid_map, altitude_m):
    (row, col), = grid_map.target_cells()
    x, y = cell_to_world(row, col)
    pose = quiet_camera.pose(x - 0.1, y + 0.05, altitude_m)  # target off-centre in the view
    frame = quiet_camera.render(pose)
    left, top, right, bottom = marker_box(frame)
    expected = ground_to_image_homography(quiet_camera.camera, pose) @ np.array([x, y, 1.0])
    expected = expected[:2] / expected[2]
    assert ((left + right) / 2, (top + bottom) / 2) == pytest.approx(tuple(expected), abs=1.5)
    side_px = quiet_camera.camera.fx_px * 0.2 / altitude_m
    assert right - left + 1 == pytest.approx(side_px, rel=0.08)
    assert bottom - top + 1 == pytest.approx(side_px, rel=0.08)


def test_same_seed_same_frames_and_noise_has_the_configured_spread(grid_map):
    config = CameraConfig(noise_std=8.0)
    a = DownwardCamera.from_grid_map(grid_map, config, np.random.default_rng(5))
    b = DownwardCamera.from_grid_map(grid_map, config, np.random.default_rng(5))
    poses = [a.pose(0.3 * k, -0.2 * k, 1.2, yaw_rad=0.4 * k) for k in range(3)]
    for pose in poses:
        assert np.array_equal(a.render(pose), b.render(pose))
    clean = a.render(poses[0], noise=False).astype(float)
    noisy = a.render(poses[0]).astype(float)
    assert np.std(noisy - clean) == pytest.approx(8.0, rel=0.15)
    assert not np.array_equal(a.render(poses[0]), a.render(poses[0]))  # fresh noise every frame


def test_add_gaussian_noise_is_seeded_and_clipped():
    image = np.full((20, 30, 3), 250, np.uint8)
    one = add_gaussian_noise(image, 20.0, np.random.default_rng(1))
    two = add_gaussian_noise(image, 20.0, np.random.default_rng(1))
    assert np.array_equal(one, two) and one.max() == 255 and one.min() < 250


def test_yaw_rotates_the_view(quiet_camera, grid_map):
    x, y = cell_to_world(8, 5)  # between the red (left at yaw 0) and the green (right) areas
    frame = quiet_camera.render(quiet_camera.pose(x, y, 1.2)).astype(int)
    left, right = frame[:, :60].reshape(-1, 3).mean(axis=0), frame[:, -60:].reshape(-1, 3).mean(axis=0)
    assert left[0] > left[1] + 40 and right[1] > right[0] + 40
    turned = quiet_camera.render(quiet_camera.pose(x, y, 1.2, yaw_rad=math.pi)).astype(int)
    left, right = turned[:, :60].reshape(-1, 3).mean(axis=0), turned[:, -60:].reshape(-1, 3).mean(axis=0)
    assert right[0] > right[1] + 40 and left[1] > left[0] + 40


def test_camera_info_matches_the_model(camera):
    info = camera.camera_info()
    assert (info["width"], info["height"]) == (256, 192)
    assert info["K"][0] == pytest.approx(camera.camera.fx_px) and info["K"][2] == pytest.approx(127.5)
    assert info["P"][3] == 0.0 and info["D"] == [0.0] * 5


@pytest.mark.parametrize("kwargs, message", [
    (dict(width_px=8), "width_px"), (dict(hfov_rad=0.0), "hfov_rad"), (dict(rate_hz=0.0), "rate_hz"),
    (dict(noise_std=-1.0), "noise_std"), (dict(marker_length_m=0.3, marker_board_m=0.2), "marker_length_m"),
])
def test_invalid_settings_are_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        CameraConfig(**kwargs)


def test_invalid_grid_and_unknown_dictionary_are_rejected():
    with pytest.raises(ValueError, match="2-D grid"):
        DownwardCamera(np.ones(5, np.int8))
    with pytest.raises(ValueError, match="unknown ArUco dictionary"):
        DownwardCamera(np.full((3, 3), 2, np.int8), 0.25, (1, 1), CameraConfig(aruco_dictionary="DICT_9X9_1"))
    flat = DownwardCamera(np.ones((3, 3), np.int8), 0.25, (1, 1))
    with pytest.raises(ValueError, match="not above the ground"):
        flat.render(flat.pose(0.0, 0.0, 0.0))
