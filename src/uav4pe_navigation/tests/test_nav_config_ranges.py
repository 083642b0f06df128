"""Every numeric navigation setting has a documented range (config.RANGES) that the loader enforces: a value
outside it is a one-line error naming the file and the key; every shipped preset is inside."""
import math

import pytest
import yaml

from uav4pe_navigation import config as nav_config
from uav4pe_navigation.config import RANGES, ConfigError, NavigationConfig, load_navigation_config


def _numeric_keys(record=NavigationConfig(), prefix=""):
    import dataclasses
    keys = []
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if dataclasses.is_dataclass(value):
            keys += _numeric_keys(value, prefix + f.name + ".")
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            keys.append(prefix + f.name)
    return keys


def test_every_numeric_setting_has_a_range_that_holds_its_default():
    keys = _numeric_keys()
    assert sorted(keys) == sorted(RANGES)
    for key in keys:
        value = NavigationConfig()
        for part in key.split("."):
            value = getattr(value, part)
        low, high = RANGES[key]
        assert low <= value <= high, key
    for preset in ("navigation", "navigation_as_run"):
        load_navigation_config(preset)


def _write(tmp_path, key, value):
    data = {}
    node = data
    parts = key.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value
    path = tmp_path / "nav.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("key", sorted(RANGES))
@pytest.mark.parametrize("side", ["above", "below", "infinite", "nan"])
def test_out_of_range_values_name_file_and_key(tmp_path, key, side):
    low, high = RANGES[key]
    value = {"above": high * 10 + 1, "below": low - 1 if low > 0 else -1.0, "infinite": math.inf,
             "nan": math.nan}[side]
    path = _write(tmp_path, key, value)
    with pytest.raises(ConfigError) as err:
        load_navigation_config(str(path))
    message = str(err.value)
    assert str(path) in message and key in message and "\n" not in message
    assert "out of range" in message or "must" in message or "needs" in message


def test_the_issue_cases(tmp_path):
    # a 10^9 s battery, a navigation loop of 10 kHz: both out of range
    for key, value, text in (("battery.flight_endurance_s", 1e9, "battery.flight_endurance_s = 1000000000.0 is out "
                              "of range [30, 36000]"),
                             ("loop_rate_hz", 10000.0, "loop_rate_hz = 10000.0 is out of range [0.5, 50]")):
        with pytest.raises(ConfigError, match=text.replace("[", r"\[").replace("]", r"\]")):
            load_navigation_config(str(_write(tmp_path, key, value)))


def test_ranges_hold_for_settings_built_in_code():
    from uav4pe_environments.battery import BatteryParams
    with pytest.raises(ValueError, match=r"battery.flight_endurance_s = 5.0 is out of range \[30, 36000\]"):
        NavigationConfig(battery=BatteryParams(flight_endurance_s=5.0))
    assert nav_config.RANGES["battery_safety.critical_fraction"][0] == 0.10  # the reserve's floor never below 10 %
