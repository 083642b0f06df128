"""ArUco detection and marker ground position on emulated views: the rates the issue asks for, and the edge cases.

The rates are printed (run with -s to see them) and asserted against floors well under what the benchmark measures
(all 1.00 except the partial views and the two strongest blurs at 1.2 m), so a regression shows without the test
being flaky. At real camera sizes the detector is held against OpenCV's default parameters on the same frames.
"""
import math

import numpy as np
import pytest

from uav4pe_environments.camera import CameraConfig, DownwardCamera
from uav4pe_environments.camera_model import CameraPose, ground_to_image_homography
from uav4pe_environments.maps import load_map
from uav4pe_environments.geometry import cell_to_world
from uav4pe_vision.evaluation import (OpenCvDefaultDetector, Scenario, compare_scenarios, format_comparison,
                                     format_results, motion_blur, run_scenarios, standard_scenarios)
from uav4pe_vision.markers import (MarkerConfig, MarkerDetection, MarkerDetector, locate_marker, plausible_size,
                                   threshold_windows_px)
from uav4pe_vision.pipeline import VisionPipeline

HALF_CELL_M = 0.125
FRAMES = 30


@pytest.fixture(scope="module")
def grid_map():
    return load_map("map-16A")


@pytest.fixture(scope="module")
def camera(grid_map):
    return DownwardCamera.from_grid_map(grid_map, CameraConfig(), np.random.default_rng(7))


@pytest.fixture(scope="module")
def scenario_results(camera, grid_map):
    (row, col), = grid_map.target_cells()
    results = run_scenarios(camera, VisionPipeline(camera.camera), cell_to_world(row, col), (row, col),
                            standard_scenarios(), FRAMES, seed=11)
    print("\n" + format_results(results))
    return {r.scenario.name: r for r in results}


@pytest.mark.parametrize("altitude", ["1.2m", "0.7m"])
def test_marker_fully_in_view_is_detected_at_both_altitudes(scenario_results, altitude):
    assert scenario_results["full " + altitude].rate >= 0.95


@pytest.mark.parametrize("altitude", ["1.2m", "0.7m"])
@pytest.mark.parametrize("degradation", ["noise20", "blur0.6%", "dark0.4", "bright1.6"])
def test_detection_survives_noise_blur_and_brightness_changes(scenario_results, degradation, altitude):
    assert scenario_results["%s %s" % (degradation, altitude)].rate >= 0.9


@pytest.mark.parametrize("altitude", ["1.2m", "0.7m"])
def test_a_marker_cut_by_the_image_edge_never_gives_a_wrong_fix(scenario_results, altitude):
    # ArUco needs the whole marker border; a cut marker may go undetected, but must never be placed wrongly.
    result = scenario_results["partial " + altitude]
    assert result.false_fixes == 0
    assert result.detected == 0 or result.max_error_m < HALF_CELL_M


def test_no_false_fixes_and_every_fix_within_half_a_cell(scenario_results):
    for result in scenario_results.values():
        assert result.false_fixes == 0, result
        if result.detected:
            assert result.max_error_m < HALF_CELL_M, result
    # In fact the fixes are good to about 2 cm, a tenth of the marker.
    assert max(r.max_error_m for r in scenario_results.values() if r.detected) < 0.02


def test_marker_ground_position_with_a_tilted_uav_is_within_half_a_cell(camera, grid_map):
    (row, col), = grid_map.target_cells()
    x, y = cell_to_world(row, col)
    pipeline = VisionPipeline(camera.camera)
    for roll, pitch in [(0.1, 0.0), (0.0, -0.1), (-0.08, 0.08)]:
        pose = camera.pose(x + 0.05, y - 0.05, 1.2, 0.7, roll, pitch)
        fix = pipeline.process(camera.render(pose), pose).target
        assert fix is not None and (fix.cell_row, fix.cell_col) == (row, col)
        assert math.hypot(fix.x_m - x, fix.y_m - y) < HALF_CELL_M
        assert fix.ground_side_m == pytest.approx(0.2, rel=0.05)


def test_a_wrong_pose_altitude_makes_the_fix_implausible(camera, grid_map):
    (row, col), = grid_map.target_cells()
    x, y = cell_to_world(row, col)
    pose = camera.pose(x, y, 1.2)
    detections = MarkerDetector().detect(camera.render(pose))
    assert [d.marker_id for d in detections] == [0]
    wrong = camera.pose(x, y, 2.6)  # the marker would have to be 0.43 m wide
    fix = locate_marker(detections[0], camera.camera, wrong)
    assert fix.ground_side_m == pytest.approx(0.2 * 2.6 / 1.2, rel=0.05)
    assert not plausible_size(fix, MarkerConfig())
    assert VisionPipeline(camera.camera).process(camera.render(pose), wrong).fixes == []


def test_locate_marker_is_exact_for_projected_corners(camera):
    pose = CameraPose(0.3, -0.2, 1.0, yaw_rad=0.4, roll_rad=0.05)
    h = ground_to_image_homography(camera.camera, pose)
    corners_world = np.array([[0.6, 0.1], [0.6, -0.1], [0.4, -0.1], [0.4, 0.1]])
    projected = (h @ np.column_stack([corners_world, np.ones(4)]).T).T
    detection = MarkerDetection(0, projected[:, :2] / projected[:, 2:])
    fix = locate_marker(detection, camera.camera, pose)
    assert (fix.x_m, fix.y_m) == pytest.approx((0.5, 0.0), abs=1e-9)
    assert (fix.cell_row, fix.cell_col) == (6, 8)
    assert fix.ground_side_m == pytest.approx(0.2)


def test_other_ids_are_detected_but_are_not_the_target():
    cells = np.ones((9, 9), np.int8)
    cells[4, 4] = 2
    other = DownwardCamera(cells, 0.25, (4, 4), CameraConfig(marker_id=7), np.random.default_rng(0))
    pose = other.pose(0.0, 0.0, 1.0)
    result = VisionPipeline(other.camera, ).process(other.render(pose), pose)
    assert [d.marker_id for d in result.detections] == [7]
    assert [f.marker_id for f in result.fixes] == [7] and result.target is None


def test_plain_ground_gives_no_detection(camera):
    detector = MarkerDetector()
    for x, y in [(0.0, 0.0), (0.0, 1.25), (-1.0, -1.0), (1.5, -1.5)]:
        assert detector.detect(camera.render(camera.pose(x, y, 1.2, 0.5))) == []


def test_grey_images_and_bad_inputs():
    detector = MarkerDetector()
    assert detector.detect(np.full((48, 64), 128, np.uint8)) == []
    with pytest.raises(ValueError, match="rgb8"):
        detector.detect(np.zeros((48, 64, 4), np.uint8))
    with pytest.raises(ValueError, match="unknown ArUco dictionary"):
        MarkerConfig(dictionary="DICT_NOPE")


def test_scenario_validation():
    with pytest.raises(ValueError, match="placement"):
        Scenario("x", 1.0, placement="sideways")
    with pytest.raises(ValueError, match="must be >= 0"):
        Scenario("x", 1.0, motion_blur_rate=-0.01)


def test_a_rotated_camera_mount_still_places_the_marker(grid_map):
    config = CameraConfig(camera_yaw_body_rad=math.radians(90))
    rotated = DownwardCamera.from_grid_map(grid_map, config, np.random.default_rng(2))
    x, y = cell_to_world(3, 3)
    pose = rotated.pose(x + 0.1, y, 1.2, yaw_rad=0.3)
    fix = VisionPipeline(rotated.camera).process(rotated.render(pose), pose).target
    assert fix is not None and (fix.cell_row, fix.cell_col) == (3, 3)
    assert math.hypot(fix.x_m - x, fix.y_m - y) < 0.02
    # the same image read with the wrong mount (no rotation) puts the marker elsewhere
    wrong = CameraPose(pose.x_m, pose.y_m, pose.z_m, pose.yaw_rad)
    misplaced = VisionPipeline(rotated.camera).process(rotated.render(pose), wrong).target
    assert misplaced is None or math.hypot(misplaced.x_m - x, misplaced.y_m - y) > 0.05


@pytest.mark.parametrize("size", [(256, 192), (640, 480), (1280, 720)])
def test_at_every_camera_size_the_detector_finds_every_marker_opencvs_defaults_find(grid_map, size):
    # The same frames through both detectors (compare_scenarios), every scenario of the project, including the
    # blurs that 256x192-tuned windows lost at these sizes (Gaussian 0.8 % and motion 4 % of the width).
    camera = DownwardCamera.from_grid_map(grid_map, CameraConfig(width_px=size[0], height_px=size[1]),
                                          np.random.default_rng(7))
    (row, col), = grid_map.target_cells()
    ours = VisionPipeline(camera.camera)
    defaults = VisionPipeline(camera.camera, detector=OpenCvDefaultDetector())
    tuned, reference = compare_scenarios(camera, [ours, defaults], cell_to_world(row, col), (row, col),
                                         standard_scenarios(), 5, seed=11)
    print("\n%dx%d\n%s" % (size + (format_comparison(tuned, reference),)))
    for a, b in zip(tuned, reference):
        assert a.detected >= b.detected, (a, b)
        assert a.false_fixes == 0 and (a.detected == 0 or a.max_error_m < 0.02), a
    rates = {r.scenario.name: r.rate for r in tuned}
    for name in ("full", "noise20", "blur0.6%", "dark0.4", "bright1.6"):
        assert rates[name + " 1.2m"] == rates[name + " 0.7m"] == 1.0, name
    assert rates["blur0.8% 0.7m"] == rates["motion4% 0.7m"] == 1.0


def test_threshold_windows_are_fractions_of_the_searched_width():
    config = MarkerConfig()
    assert threshold_windows_px(config, 256) == (3, 23, 10)  # OpenCV's 3, 13, 23 at the emulator's 256 px
    assert threshold_windows_px(config, 320) == (3, 29, 12)  # what a reduced 640 or 1280 px frame gets
    low, high, step = threshold_windows_px(config, 1280)
    assert (low, high) == (15, 115) and low % 2 == high % 2 == 1 and step % 2 == 0
    assert threshold_windows_px(MarkerConfig(threshold_window_count=1), 1280) == (15, 15, 1)
    assert threshold_windows_px(config, 64) == (3, 5, 2)  # never below OpenCV's smallest window
    assert threshold_windows_px(MarkerConfig(threshold_window_max_rate=0.012), 64) == (3, 3, 1)


def test_a_large_image_is_searched_reduced_and_its_corners_are_refined_at_full_size(grid_map):
    # A 1280x960 view is searched at 320x240; the corners come back in full-image pixels, refined there: within
    # 4 px (3.7 mm on the ground at 0.9 m, 2 % of the marker's 216 px side) of the true corners, and closer than
    # the reduced search's own corners scaled up.
    (row, col), = grid_map.target_cells()
    x, y = cell_to_world(row, col)
    camera = DownwardCamera(grid_map.cells, 0.25, (8, 8), CameraConfig(width_px=1280, height_px=960, noise_std=0.0))
    pose = camera.pose(x + 0.1, y - 0.05, 0.9, 0.4)
    h = ground_to_image_homography(camera.camera, pose)
    corners_world = np.array([[x + 0.1, y + 0.1], [x + 0.1, y - 0.1], [x - 0.1, y - 0.1], [x - 0.1, y + 0.1]])
    projected = (h @ np.column_stack([corners_world, np.ones(4)]).T).T
    truth = projected[:, :2] / projected[:, 2:]
    image = camera.render(pose)
    errors = {}
    for subpixel in (True, False):
        detections = MarkerDetector(MarkerConfig(subpixel=subpixel)).detect(image)
        assert [d.marker_id for d in detections] == [0]
        errors[subpixel] = np.abs(detections[0].corners_px - truth).max()
    assert errors[True] < 4.0 and errors[True] < errors[False], errors


def test_motion_blur_keeps_its_length_and_brightness():
    image = np.zeros((41, 41), np.uint8)
    image[20, 20] = 200
    smeared = motion_blur(image, 11.0, 0.0)
    assert int(smeared.sum()) == pytest.approx(200, abs=12)
    row = smeared[20]
    assert np.count_nonzero(row) in (11, 12, 13) and np.count_nonzero(smeared[:18]) == 0
