"""Navigation settings: shipped presets, defaults, and errors that name the file and key."""
import pytest

from uav4pe_navigation.config import ConfigError, NavigationConfig, load_navigation_config


def test_presets():
    default = load_navigation_config("navigation")
    assert default == NavigationConfig()
    assert default.strategy == "paper" and default.battery.model == "draining"
    assert default.flight_goals.velocity_horizontal_m_s == 1.0 and default.flight_goals.position_radius_m == 0.25
    assert default.flight_goals.goal_timeout_s == 10.0 and default.battery_safety.critical_fraction == 0.10
    as_run = load_navigation_config("navigation_as_run")
    assert as_run.strategy == "as_run" and as_run.battery.model == "constant"
    assert as_run.flight_goals == default.flight_goals and as_run.dynamics == default.dynamics


@pytest.mark.parametrize("body, message", [
    ("strategy: spiral\n", "strategy must be one of paper, as_run"),
    ("flight_goals: {speed: 2}\n", "flight_goals: unknown key 'speed'"),
    ("flight_goals: {goal_timeout_s: fast}\n", "flight_goals.goal_timeout_s: expected a number"),
    ("battery: {model: nuclear}\n", "battery: unknown battery model 'nuclear'"),
    ("battery_safety: {critical_fraction: 0.5, resume_fraction: 0.3}\n", "critical_fraction < resume_fraction"),
    ("loop_rate: 5\n", "unknown key 'loop_rate'"),
    ("strategy: [paper\n", "invalid YAML"),
    ("- a\n- b\n", "expected a mapping"),
])
def test_bad_settings_name_file_and_key(tmp_path, body, message):
    path = tmp_path / "nav.yaml"
    path.write_text(body)
    with pytest.raises(ConfigError) as err:
        load_navigation_config(str(path))
    assert str(path) in str(err.value) and message in str(err.value)


def test_unknown_preset_name():
    with pytest.raises(ConfigError, match="unknown navigation settings 'fast'.*navigation_as_run"):
        load_navigation_config("fast")
