"""The headless simulator with the emulated camera and the vision detector in the loop."""
import math

from uav4pe_experiments.simulator import run_mission


class AlwaysExplore:
    def reset(self):
        pass

    def act(self):
        return 2, None

    def observe(self, action, observation):
        pass


def test_the_camera_finds_the_target_before_the_uav_reaches_its_cell():
    by_position = run_mission(map_name="map-16A", policy=AlwaysExplore(), max_run_time_s=60.0)
    by_vision = run_mission(map_name="map-16A", policy=AlwaysExplore(), max_run_time_s=60.0, vision=True)
    assert by_position.targetFound == 1 and by_vision.targetFound == 1
    assert by_vision.timeToTarget_s < by_position.timeToTarget_s  # the marker is in view cells ahead
    assert by_vision.navigationSettings == "navigation+vision"
    found = [e for e in by_vision.events if e["event"] == "target_found"]
    assert len(found) == 1 and found[0]["cell"] == [3, 3] and found[0]["source"] == "vision"
    assert math.hypot(found[0]["position_m"][0] - 1.25, found[0]["position_m"][1] - 1.25) < 0.125
    assert by_vision.timing["vision_s"] > 0.0 and "vision_s" not in by_position.timing
    # the flight itself is the same until the target is seen: vision only changes who finds it
    assert by_vision.exploredArea == by_position.exploredArea


def test_vision_in_the_loop_is_deterministic():
    one = run_mission(map_name="map-16A", policy=AlwaysExplore(), max_run_time_s=45.0, vision=True, seed=3)
    two = run_mission(map_name="map-16A", policy=AlwaysExplore(), max_run_time_s=45.0, vision=True, seed=3)
    assert [e for e in one.events] == [e for e in two.events]
