"""The mission setup loader shared by the headless simulator and the navigation node."""
from types import SimpleNamespace

import pytest

from uav4pe_environments.maps import MapError
from uav4pe_navigation.mission_setup import MissionSetupError, default_max_run_time, load_mission_setup


def test_names_defaults_and_the_target_detection_override():
    setup = load_mission_setup("conf7.1", "map-16A", 4, None, "navigation", target_detection="vision")
    assert setup.conf_name == "conf7.1" and setup.grid.name == "map-16A" and setup.seed == 4
    assert setup.max_run_time_s == 720.0 and setup.max_decisions == setup.config.n_steps
    assert setup.nav_config.target_detection == "vision" and setup.navigation_name == "navigation+vision"
    same = load_mission_setup("conf7.1", "map-16A", 0, 30.0, "navigation", target_detection="position")
    assert same.navigation_name == "navigation" and same.max_run_time_s == 30.0
    own = load_mission_setup("my-policy", "map-16B", 0, 60.0, with_planner_config=False)
    assert own.config is None and own.conf_name == "my-policy" and own.max_decisions is None


@pytest.mark.parametrize("kwargs, error, message", [
    (dict(seed=True), MissionSetupError, "seed must be a non-negative integer"),
    (dict(max_run_time_s=float("inf")), MissionSetupError, "max run time must be a positive number"),
    (dict(target_detection="sonar"), MissionSetupError, "target_detection: .*sonar"),
    (dict(map_name="map-99"), MapError, "map-99"),
    (dict(with_planner_config=False), MissionSetupError, "max_run_time_s is required"),
])
def test_bad_input_is_named(kwargs, error, message):
    args = dict(conf="conf7.1", map_name="map-16A", seed=0)
    args.update(kwargs)
    with pytest.raises(error, match=message):
        load_mission_setup(**args)


def test_default_run_time_is_the_last_batch_length():
    assert default_max_run_time(SimpleNamespace(name="c", max_run_time_s=[300.0, 720.0])) == 720.0
    with pytest.raises(MissionSetupError, match="configuration c has an empty max_run_time_s"):
        default_max_run_time(SimpleNamespace(name="c", max_run_time_s=[]))
