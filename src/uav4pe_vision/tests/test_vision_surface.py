"""Surface type from the HSV boxes, over red, green, neutral and mixed ground rendered by the emulator, colours outside
the calibrated boxes (a Mars-like soil), and the calibration tool on the emulator and on image files."""
import cv2
import numpy as np
import pytest
import yaml

from uav4pe_environments.camera import (DANGEROUS, GREEN_CARPET_RGB, RED_CARPET_RGB, SAFE, UNEXPLORED, CameraConfig,
                                        DownwardCamera, add_gaussian_noise)
from uav4pe_environments.maps import load_map
from uav4pe_environments.geometry import cell_to_world
from uav4pe_vision.calibrate import GAINS, calibrate, emulator_frames, measure
from uav4pe_vision.calibrate import main as calibrate_main
from uav4pe_vision.config import load_settings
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


MARS_LIKE_RGB = [(150, 75, 45), (193, 68, 14), (183, 65, 14), (160, 90, 60), (130, 60, 40), (120, 70, 50),
                 (177, 122, 80), (200, 120, 80)]


def filled(rgb, width=256, height=192, seed=0):
    """A view filled with one colour plus the emulated camera's pixel noise."""
    image = np.empty((height, width, 3), np.uint8)
    image[:] = rgb
    return add_gaussian_noise(image, CameraConfig().noise_std, np.random.default_rng(seed))


@pytest.mark.parametrize("size", [(256, 192), (1280, 720)])
@pytest.mark.parametrize("rgb", MARS_LIKE_RGB)
def test_reddish_brown_mars_like_ground_is_unknown_not_dangerous(rgb, size):
    observation = classify_surface(filled(rgb, *size))
    assert observation.surface_type == SurfaceType.UNKNOWN, (rgb, observation)
    assert observation.roi_dangerous_fraction < 0.01 and observation.roi_safe_fraction == 0.0


@pytest.mark.parametrize("rgb", [(240, 200, 40), (40, 60, 200), (150, 170, 40), (40, 160, 150), (255, 255, 255),
                                 (20, 20, 20), (200, 80, 160)])
def test_colours_outside_the_calibrated_boxes_are_unknown(rgb):
    assert classify_surface(filled(rgb)).surface_type == SurfaceType.UNKNOWN, rgb


@pytest.mark.parametrize("size", [(256, 192), (640, 480), (1280, 720)])
def test_the_carpet_colours_are_classified_at_every_image_size(size):
    assert classify_surface(filled(RED_CARPET_RGB, *size)).surface_type == SurfaceType.DANGEROUS
    assert classify_surface(filled(GREEN_CARPET_RGB, *size)).surface_type == SurfaceType.SAFE


def test_the_shipped_boxes_are_what_the_calibration_proposes_for_the_emulator_ground():
    calibration = calibrate(emulator_frames(seed=0))
    assert calibration.problems == []
    assert (calibration.red, calibration.green) == (SurfaceConfig().red, SurfaceConfig().green)


def _write_class(folder, name, frames):
    folder.mkdir()
    for k, frame in enumerate(frames):
        cv2.imwrite(str(folder / ("%s-%d.png" % (name, k))), cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
    return "%s=%s" % (name, folder / "*.png")


def test_calibrating_a_real_camera_from_image_files_writes_boxes_the_node_loads(tmp_path, capsys):
    # A "real" camera: carpets of other shades than the emulator's, and a Mars-like soil to reject.
    red = [filled((140, 40, 80), seed=k) for k in range(3)]
    green = [filled((90, 170, 70), seed=10 + k) for k in range(3)]
    soil = [filled(rgb, seed=20 + k) for k, rgb in enumerate(MARS_LIKE_RGB)]
    specs = [_write_class(tmp_path / name, name, frames) for name, frames in
             (("red", red), ("green", green), ("soil", soil))]
    out = tmp_path / "surface.yaml"
    assert calibrate_main(sum((["--images", spec] for spec in specs), []) + ["--write", str(out)]) == 0
    _, vision = load_settings(yaml.safe_load(out.read_text()), str(out))
    assert vision.surface.red != SurfaceConfig().red  # a new calibration, not the defaults
    for frame in red:
        assert classify_surface(frame, vision.surface).surface_type == SurfaceType.DANGEROUS
    for frame in green:
        assert classify_surface(frame, vision.surface).surface_type == SurfaceType.SAFE
    for frame in soil:
        assert classify_surface(frame, vision.surface).surface_type == SurfaceType.UNKNOWN
    # The emulator's red carpet is outside this camera's calibration: unknown, not dangerous.
    assert classify_surface(filled(RED_CARPET_RGB), vision.surface).surface_type == SurfaceType.UNKNOWN
    assert "written: " in capsys.readouterr().out


def test_calibration_refuses_classes_it_cannot_separate_and_writes_nothing(tmp_path, capsys):
    specs = [_write_class(tmp_path / "red", "red", [filled((150, 75, 45))]),
             _write_class(tmp_path / "green", "green", [filled(GREEN_CARPET_RGB)]),
             _write_class(tmp_path / "soil", "soil", [filled((150, 72, 45), seed=3)])]  # the same soil, "red"
    out = tmp_path / "surface.yaml"
    assert calibrate_main(sum((["--images", spec] for spec in specs), []) + ["--write", str(out)]) == 1
    err = capsys.readouterr().err
    assert "the red box accepts" in err and "of the soil images" in err and "nothing written" in err
    assert not out.exists()
    assert calibrate_main(["--images", specs[0], "--images", "green=%s" % (tmp_path / "none" / "*.png")]) == 2
    assert "--images green: no file matches" in capsys.readouterr().err
