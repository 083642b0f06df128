"""Surface type from the HSV thresholds, over red, green, neutral and mixed ground rendered by the emulator."""
import numpy as np
import pytest

from uav4pe_environments.camera import DANGEROUS, SAFE, UNEXPLORED, CameraConfig, DownwardCamera
from uav4pe_environments.maps import load_map
from uav4pe_environments.geometry import cell_to_world
from uav4pe_vision.calibrate import GAINS, measure
from uav4pe_vision.surface import HsvBox, SurfaceConfig, SurfaceType, classify_surface


@pytest.fixture(scope="module")
def camera():
    return DownwardCamera.from_grid_map(load_map("map-16A"), CameraConfig(), np.random.default_rng(1))


@pytest.mark.parametrize("altitude_m", [1.2, 0.7])
@pytest.mark.parametrize("cell, expected", [((8, 2), SurfaceType.DANGEROUS), ((9, 3), SurfaceType.DANGEROUS),
                                            ((8, 8), SurfaceType.SAFE), ((9, 9), SurfaceType.SAFE),
                                            ((4, 10), SurfaceType.UNKNOWN), ((3, 3), SurfaceType.UNKNOWN)])
def test_surface_under_the_uav_on_map_16a(camera, cell, expected, altitude_m):
    x, y = cell_to_world(*cell)
    observation = classify_surface(camera.render(camera.pose(x, y, altitude_m, yaw_rad=0.3)))
    assert observation.surface_type == expected
    if expected == SurfaceType.DANGEROUS:
        assert observation.roi_dangerous_fraction > 0.95 and observation.roi_safe_fraction == 0.0
    elif expected == SurfaceType.SAFE:
        assert observation.roi_safe_fraction > 0.95 and observation.roi_dangerous_fraction == 0.0
    else:
        assert observation.roi_safe_fraction == 0.0 and observation.roi_dangerous_fraction == 0.0


def half_and_half(left_code, right_code):
    """A 12x12 grid whose columns 0..5 hold left_code and 6..11 right_code (start cell (6, 6))."""
    cells = np.full((12, 12), left_code, np.int8)
    cells[:, 6:] = right_code
    return DownwardCamera(cells, 0.25, (6, 6), CameraConfig(), np.random.default_rng(2))


def test_mixed_red_and_green_ground_reports_both_fractions_and_is_not_safe():
    camera = half_and_half(DANGEROUS, SAFE)
    x, _ = cell_to_world(6, 6, origin_cell=(6, 6))
    y_border = cell_to_world(6, 6, origin_cell=(6, 6))[1] + 0.125  # between columns 5 and 6
    observation = classify_surface(camera.render(camera.pose(x, y_border, 1.2)))
    assert observation.roi_dangerous_fraction == pytest.approx(0.5, abs=0.08)
    assert observation.roi_safe_fraction == pytest.approx(0.5, abs=0.08)
    assert observation.view_dangerous_fraction == pytest.approx(0.5, abs=0.05)
    assert observation.roi_safe_fraction + observation.roi_dangerous_fraction <= 1.0
    assert observation.surface_type == SurfaceType.DANGEROUS  # any sizeable red vetoes a landing


def test_mostly_green_with_a_little_floor_is_safe_and_half_green_is_unknown():
    camera = half_and_half(UNEXPLORED, SAFE)
    x, y_centre = cell_to_world(6, 6, origin_cell=(6, 6))
    border = y_centre + 0.125
    view_width_m = camera.camera.footprint_m(1.2)[0]
    roi_half_m = 0.3 * view_width_m / 2
    # The window mostly over green: 80 % of its width.
    mostly = classify_surface(camera.render(camera.pose(x, border - 0.6 * roi_half_m, 1.2)))
    assert mostly.roi_safe_fraction == pytest.approx(0.8, abs=0.08) and mostly.surface_type == SurfaceType.SAFE
    half = classify_surface(camera.render(camera.pose(x, border, 1.2)))
    assert half.roi_safe_fraction == pytest.approx(0.5, abs=0.08) and half.surface_type == SurfaceType.UNKNOWN


def test_calibrated_boxes_separate_the_ground_classes_at_every_brightness():
    rows = measure(SurfaceConfig(), gains=GAINS, seed=3)
    for row in rows:
        if row.name == "red":
            assert row.red_accepted > 0.99 and row.green_accepted == 0.0, row
        elif row.name == "green":
            assert row.green_accepted > 0.99 and row.red_accepted == 0.0, row
        else:
            assert row.red_accepted < 0.001 and row.green_accepted < 0.001, row


def test_hue_box_wraps_around_zero():
    box = HsvBox(hue_low=170, hue_high=5, saturation_min=100, value_min=50)
    hsv = np.array([[[175, 200, 200], [2, 200, 200], [90, 200, 200], [175, 50, 200]]], np.uint8)
    assert (box.mask(hsv)[0] > 0).tolist() == [True, True, False, False]


def test_bad_thresholds_and_images_are_rejected():
    with pytest.raises(ValueError, match="hue limits"):
        HsvBox(0, 200, 10, 10)
    with pytest.raises(ValueError, match="roi_fraction"):
        SurfaceConfig(roi_fraction=0.0)
    with pytest.raises(ValueError, match="rgb8"):
        classify_surface(np.zeros((10, 10), np.uint8))
