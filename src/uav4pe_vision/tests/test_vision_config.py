"""The vision settings loader and the frame bookkeeping of the node (no ROS master)."""
import threading

import pytest
import yaml

from uav4pe_environments import resources
from uav4pe_vision.config import VisionConfigError, load_settings
from uav4pe_vision.pipeline import VisionConfig
from uav4pe_vision.stream import LatestSlot
from uav4pe_vision.surface import HsvBox

CONFIG_FILE = resources.find("uav4pe_vision", "config", "vision.yaml")


def test_shipped_yaml_equals_the_code_defaults():
    settings, vision = load_settings(yaml.safe_load(CONFIG_FILE.read_text()), str(CONFIG_FILE))
    defaults_settings, defaults_vision = load_settings({})
    assert settings == defaults_settings
    assert vision == defaults_vision == VisionConfig()


def test_values_are_taken_and_typed():
    red = {"hue": [160, 8], "saturation": [120, 250], "value": [60, 255]}
    settings, vision = load_settings({"transport": "compressed", "width_px": 416, "height_px": 416,
                                      "surface": {"red": red, "roi_fraction": 0.5, "analysis_width_px": 160},
                                      "markers": {"target_id": 3, "dictionary": "DICT_5X5_50",
                                                  "detection_width_px": 640, "threshold_window_min_rate": 0.02,
                                                  "threshold_window_max_rate": 0.1, "threshold_window_count": 3},
                                      "start_cell": [7, 9]})
    assert settings.transport == "compressed" and settings.camera().width_px == 416
    assert vision.surface.red == HsvBox(160, 8, 120, 60, saturation_max=250) and vision.surface.roi_fraction == 0.5
    assert vision.surface.red.to_mapping() == red and vision.surface.analysis_width_px == 160
    assert vision.markers.target_id == 3 and vision.start_cell == (7, 9)
    assert (vision.markers.detection_width_px, vision.markers.threshold_window_min_rate,
            vision.markers.threshold_window_max_rate, vision.markers.threshold_window_count) == (640, 0.02, 0.1, 3)


@pytest.mark.parametrize("params, message", [
    ({"colour": 1}, "unknown key\\(s\\) colour"),
    ({"transport": "mjpeg"}, "transport: expected 'raw' or 'compressed'"),
    ({"width_px": 2.5}, "width_px: expected an integer"),
    ({"max_frame_age_s": 0}, "max_frame_age_s: value 0.0 out of range"),
    ({"use_camera_info": "yes"}, "use_camera_info: expected true or false"),
    ({"surface": {"red": [165, 10, 110, 40]}}, "surface.red: expected {hue: \\[low, high\\]"),
    ({"surface": {"red": {"hue": [0, 2], "saturation": [3, 4]}}}, "surface.red: expected {hue"),
    ({"surface": {"red": {"hue": [0, 2.5], "saturation": [3, 4], "value": [5, 6]}}},
     "surface.red.hue: expected two integers"),
    ({"surface": {"red": {"hue": [0, 200], "saturation": [3, 4], "value": [5, 6]}}},
     "surface.red: HsvBox: hue limits"),
    ({"surface": {"green": {"hue": [0, 20], "saturation": [40, 4], "value": [5, 6]}}},
     "surface.green: HsvBox: a minimum is above its maximum"),
    ({"surface": {"blue": [0, 2, 3, 4]}}, "surface.blue: unknown key"),
    ({"surface": {"analysis_width_px": 4}}, "analysis_width_px must be an integer >= 16"),
    ({"markers": {"detection_width_px": 10}}, "detection_width_px must be 0 \\(full image\\) or at least 64"),
    ({"markers": {"threshold_window_min_rate": 0.2, "threshold_window_max_rate": 0.1}},
     "need 0 < threshold_window_min_rate <= threshold_window_max_rate"),
    ({"markers": {"threshold_window_count": 2.0}}, "markers.threshold_window_count: expected an integer"),
    ({"markers": {"dictionary": "DICT_1X1"}}, "unknown ArUco dictionary"),
    ({"markers": {"target_id": "0"}}, "markers.target_id: expected an integer"),
    ({"start_cell": [8]}, "start_cell: expected \\[row, col\\]"),
])
def test_bad_settings_name_the_source_and_key(params, message):
    with pytest.raises(VisionConfigError, match="^vision.yaml: .*" + message):
        load_settings(params, "vision.yaml")


def test_latest_slot_keeps_only_the_newest_frame_and_drops_stale_ones():
    slot = LatestSlot()
    slot.put(1.0, "a")
    slot.put(2.0, "b")
    assert slot.replaced == 1
    assert slot.take(lambda: 2.1, max_age_s=0.5, timeout_s=0.0) == (2.0, "b")
    assert slot.take(lambda: 2.1, max_age_s=0.5, timeout_s=0.0) is None  # nothing waiting
    slot.put(3.0, "c")
    assert slot.take(lambda: 4.0, max_age_s=0.5, timeout_s=0.0) is None and slot.stale == 1


def test_latest_slot_wakes_a_waiting_worker_and_close_releases_it():
    slot = LatestSlot()
    got = []
    worker = threading.Thread(target=lambda: got.append(slot.take(lambda: 0.0, 1.0, timeout_s=5.0)))
    worker.start()
    slot.put(0.0, "frame")
    worker.join(timeout=5.0)
    assert got == [(0.0, "frame")]
    worker = threading.Thread(target=lambda: got.append(slot.take(lambda: 0.0, 1.0, timeout_s=5.0)))
    worker.start()
    slot.close()
    worker.join(timeout=5.0)
    assert not worker.is_alive() and got[-1] is None
