"""Tabular formulations written in YAML: the forms of the tables, the observe rules, the commands, and the
line-numbered errors of a malformed file."""
import subprocess
import sys

import numpy as np
import pytest

from uav4pe_mission_planner.config import ConfigError, config_dir, load_config
from uav4pe_mission_planner.formulation import NavigationReport
from uav4pe_mission_planner.policy import make_policy
from uav4pe_mission_planner.pomcp import POMCPPlanner

SHIPPED = config_dir() / "tabular-uav4pe.yaml"

HEAD = """name: small
formulation:
  name: tabular
  parameters:
"""
TAIL = """policy: pomcp
discount: 0.9
n_steps: 10
max_depth: 5
max_run_time_s: 60
"""
# a three-state formulation with its own names, rules and per-state tables
SMALL = """    states: [ground, air, low]
    actions: [wait, go, home]
    observations: [grounded, flying, low_battery]
    commands: {wait: stay_on_ground, go: explore, home: land}
    flight_states: {ground: landed, air: exploring, low: hovering}
    T:
      ground: {wait: [1, 0, 0], go: {air: 0.9, low: 0.1}, home: [1, 0, 0]}
      air: {wait: [1, 0, 0], go: [0, 0.8, 0.2], home: [1, 0, 0]}
      low: {wait: [1, 0, 0], go: [0, 0, 1], home: [1, 0, 0]}
    Z:
      wait: [1, 0, 0]
      go: {ground: [1, 0, 0], air: [0, 0.9, 0.1], low: [0, 0.2, 0.8]}
      home: {grounded: 1.0}
    R:
      wait: -1
      go: 5
      home: -2
    b0: {ground: 1.0}
    terminal: []
    observe:
      - {observation: low_battery, when: {battery_below: 0.3, flight_state: [Hovering, Exploring]}}
      - observation: grounded
        when: {flight_state: [Landed, Landing]}
      - {observation: flying}
"""


def _write(tmp_path, parameters, name="small.yaml"):
    path = tmp_path / name
    path.write_text(HEAD + parameters + TAIL)
    return path


def test_the_shipped_tabular_file_is_the_published_conf71_model():
    tabular, published = load_config(SHIPPED).model(), load_config("conf7.1").model()
    for array in ("T", "Z", "R", "b0", "terminal"):
        assert np.array_equal(getattr(tabular, array), getattr(published, array)), array
    assert tabular.state_names == published.state_names and tabular.action_names == published.action_names


def test_it_plans_exactly_as_conf71():
    tabular, published = make_policy(load_config(SHIPPED), seed=9), make_policy(load_config("conf7.1"), seed=9)
    assert isinstance(tabular._planner, POMCPPlanner) and tabular._planner.backend == "compiled"
    for observation in (0, 2, 2, 3, 1, 2):
        a, info_a = tabular.act()
        b, info_b = published.act()
        assert (a, info_a.root_values, info_a.belief) == (b, info_b.root_values, info_b.belief)
        tabular.observe(a, observation)
        published.observe(b, observation)


def test_names_rows_per_state_rewards_per_action_and_rules(tmp_path):
    config = load_config(_write(tmp_path, SMALL))
    m = config.model()
    assert m.state_names == ("ground", "air", "low") and m.n_observations == 3
    assert np.allclose(m.T[0, 1], [0, 0.9, 0.1]) and np.allclose(m.T[1, 1], [0, 0.8, 0.2])
    assert np.allclose(m.Z[1, 2], [0, 0.2, 0.8]) and np.allclose(m.Z[0, 1], [1, 0, 0]) and np.allclose(m.Z[2, 1], [1, 0, 0])
    assert np.array_equal(m.R[:, 1], [5, 5, 5]) and np.array_equal(m.b0, [1, 0, 0])
    f = config.formulation
    assert f.commands == (0, 2, 4) and list(f.state_flight_states) == [0, 2, 1]
    report = dict(battery_fraction=0.2, explored_fraction=0.0, surface_type=1, target_found=False, mission_time_s=0)
    assert f.observation(NavigationReport(flight_state=2, **report)) == 2                  # low battery in the air
    assert f.observation(NavigationReport(flight_state=0, **report)) == 0                  # on the ground
    assert f.observation(NavigationReport(flight_state=2, **dict(report, battery_fraction=0.5))) == 1
    policy = make_policy(config, seed=0)
    command, info = policy.act()
    assert command in (0, 2, 4) and len(info.root_values) == 3 and sum(info.belief) == pytest.approx(1.0)
    policy.observe_report(command, NavigationReport(flight_state=2, **report))


def test_a_rule_needing_a_field_the_harness_does_not_report_says_so(tmp_path):
    f = load_config(_write(tmp_path, SMALL)).formulation
    with pytest.raises(ValueError, match="needs the navigation's battery_fraction"):
        f.observation(NavigationReport(flight_state=2))


@pytest.mark.parametrize("old,new,expected", [
    ("go: [0, 0.8, 0.2]", "go: [0, 0.8, 0.3]", "small.yaml:12: key 'formulation.parameters.T.air.go': row sums to 1.1"),
    ("go: [0, 0.8, 0.2]", "go: [0, 0.8]", "key 'formulation.parameters.T.air.go': row has 2 entries, expected 3"),
    ("go: [0, 0.8, 0.2]", "go: [0, 1.8, -0.8]", "key 'formulation.parameters.T.air.go': value 1.8 is out of range"),
    ("      home: {grounded: 1.0}", "      home: {grounded: 0.5, crashed: 0.5}",
     "small.yaml:17: key 'formulation.parameters.Z.home.crashed': unknown key (allowed: grounded, flying, low_battery)"),
    ("      home: -2\n", "", "key 'formulation.parameters.R.home': missing required key"),
    ("    b0: {ground: 1.0}", "    b0: sky", "key 'formulation.parameters.b0': 'sky' is not one of the states"),
    ("    terminal: []", "    terminal: [sea]", "key 'formulation.parameters.terminal': 'sea' is not one of the states"),
    ("home: land}", "home: teleport}", "key 'formulation.parameters.commands.home': value 'teleport' is not one of"),
    ("    commands: {wait: stay_on_ground, go: explore, home: land}\n", "",
     "key 'formulation.parameters.commands': missing: the names (wait, go, home) are not the navigation's"),
    ("      - {observation: flying}\n", "",
     "key 'formulation.parameters.observe': the last rule must have no when:"),
    ("      - {observation: flying}", "      - {observation: flying}\n      - {observation: grounded}",
     "key 'formulation.parameters.observe.[2]': only the last rule may have no when:"),
    ("battery_below: 0.3,", "battery_below: 1.3,", "small.yaml:25: key 'formulation.parameters.observe.[0].when."
                                                   "battery_below': value 1.3 is out of range"),
    ("flight_state: [Landed, Landing]", "flight_state: [Landed, Parked]",
     "small.yaml:27: key 'formulation.parameters.observe.[1].when.flight_state': 'Parked' is not one of the flight"),
    ("        when: {flight_state: [Landed, Landing]}", "        when: {altitude_below: 1}",
     "key 'formulation.parameters.observe.[1].when.altitude_below': unknown key"),
    ("    observations: [grounded, flying, low_battery]", "    observations: [grounded, flying, flying]",
     "key 'formulation.parameters.observations': duplicate name(s) flying"),
])
def test_malformed_tables_name_file_line_and_key(tmp_path, old, new, expected):
    assert old in SMALL
    path = _write(tmp_path, SMALL.replace(old, new, 1))
    with pytest.raises(ConfigError) as error:
        load_config(path)
    message = str(error.value)
    assert expected in message and message.startswith(str(path)) and "\n" not in message, message


def test_observe_flight_state_needs_the_flight_state_names(tmp_path):
    text = SMALL.replace(SMALL[SMALL.index("    observe:"):], "    observe: flight_state\n")
    with pytest.raises(ConfigError, match="flight_state needs the observations to be the five flight states"):
        load_config(_write(tmp_path, text))


def test_the_checker_cli_accepts_the_shipped_file_and_rejects_a_bad_row(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(SHIPPED.read_text().replace("Hover:        [0.05, 0.90, 0.01, 0.01, 0.03]",
                                               "Hover:        [0.05, 0.90, 0.01, 0.01, 0.13]", 1))
    result = subprocess.run([sys.executable, "-m", "uav4pe_mission_planner.config", "check", str(SHIPPED), str(bad)],
                            capture_output=True, text=True)
    assert result.returncode == 1 and result.stdout.startswith("ok tabular-uav4pe:")
    assert result.stderr.strip() == ("error: %s:15: key 'formulation.parameters.T.Hover': row sums to 1.1, not 1 "
                                     "(tolerance 1e-09)" % bad)
