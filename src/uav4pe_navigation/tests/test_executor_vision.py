"""target_detection: the target found by reaching its cell (position) or by the camera seeing its marker (vision)."""
import dataclasses

import pytest

from uav4pe_environments.maps import load_map
from uav4pe_navigation.config import ConfigError, NavigationConfig, parse_navigation_config
from uav4pe_navigation.executor import ActionExecutor
from uav4pe_environments.vehicle import EmulatedVehicle
from uav4pe_environments.vocabulary import Action

VISION = dataclasses.replace(NavigationConfig(), target_detection="vision")


def make(config):
    events = []
    executor = ActionExecutor(load_map("map-16A"), EmulatedVehicle(config.dynamics, config.battery), config,
                              emit=events.append)
    return executor, events


def test_with_vision_detection_reaching_the_cell_does_not_find_the_target_but_the_marker_does():
    executor, events = make(VISION)
    newly, is_target = executor.exploration.mark_reached((3, 3))
    assert newly and is_target and not executor.exploration.target_found
    executor.observe_vision(12.4, surface_type=1)
    assert executor.surface_type == 1 and not executor.exploration.target_found
    executor.observe_vision(12.6, surface_type=1, target_cell=(3, 3), target_position_m=(1.251, 1.248))
    assert executor.exploration.target_found and executor.target_found_time_s == 12.6
    assert executor.target_found_cell == (3, 3) and executor.target_found_position_m == (1.251, 1.248)
    found = [e for e in events if e["event"] == "target_found"]
    assert found == [{"t": 12.6, "event": "target_found", "cell": [3, 3], "source": "vision",
                      "position_m": [1.251, 1.248]}]
    executor.observe_vision(20.0, target_cell=(3, 4), target_position_m=(1.0, 1.25))  # later sightings: no change
    assert executor.target_found_time_s == 12.6 and executor.target_found_cell == (3, 3)


def test_with_position_detection_markers_do_not_find_the_target():
    executor, events = make(NavigationConfig())
    executor.observe_vision(5.0, surface_type=0, target_cell=(3, 3), target_position_m=(1.25, 1.25))
    assert not executor.exploration.target_found and executor.surface_type == 0
    assert executor.exploration.mark_reached((3, 3)) == (True, True) and executor.exploration.target_found


def test_vision_detection_in_flight_records_where_the_marker_was_seen():
    executor, events = make(VISION)
    vehicle = executor.vehicle
    now = 0.0
    executor.command(Action.EXPLORE, now)
    for tick in range(60 * 5):  # one minute of exploring; the camera "sees" the marker when within 0.6 m
        state = vehicle.state(now)
        x, y, _ = state.position_enu_m
        if abs(x - 1.25) < 0.6 and abs(y - 1.25) < 0.6 and state.position_enu_m[2] > 1.0:
            executor.observe_vision(now, 1, (3, 3), (1.25, 1.25))
        executor.update(now, state)
        vehicle.advance(10)
        now = round(now + 0.2, 6)
    assert executor.exploration.target_found and executor.target_found_position_m == (1.25, 1.25)
    reached = [e for e in events if e["event"] == "cell_reached" and e["cell"] == [3, 3]]
    found = [e for e in events if e["event"] == "target_found"]
    assert len(found) == 1 and found[0]["source"] == "vision"
    assert not reached or reached[0]["t"] >= found[0]["t"]  # seen before (or without) reaching the cell


def test_target_detection_setting_is_validated():
    assert parse_navigation_config({"target_detection": "vision"}).target_detection == "vision"
    with pytest.raises(ConfigError, match="target_detection must be one of position, vision"):
        parse_navigation_config({"target_detection": "smell"}, "nav.yaml")
