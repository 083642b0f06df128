"""The formulation interface and the registries: the published formulation as a registered one, the navigation
report, the mappings to and from the navigation, plugin look-up and its errors."""
import math
from dataclasses import dataclass
from importlib import metadata
from typing import List, Optional

import numpy as np
import pytest

from uav4pe_mission_planner import registry
from uav4pe_mission_planner.config import ConfigError, load_config
from uav4pe_mission_planner.formulation import Formulation, FormulationError, NavigationReport
from uav4pe_mission_planner.policy import POMCPPolicy, make_policy
from uav4pe_mission_planner.registry import FormulationPlugin, PluginError, PolicyPlugin
from uav4pe_mission_planner.tiger import build_tiger_pomdp
from uav4pe_mission_planner.uav4pe_model import TABLE1_OBSERVATION, TABLE2_TRANSITION, build_uav4pe_pomdp


def test_the_published_configurations_name_the_published_formulation_with_their_rewards():
    for name in ("conf0", "conf7.1", "conf12"):
        config = load_config(name)
        assert config.formulation_spec.name == "uav4pe" and config.formulation.name == "uav4pe"
        model = config.model()
        expected = build_uav4pe_pomdp(config.rewards, config.discount)
        for array in ("T", "Z", "R", "b0"):
            assert np.array_equal(getattr(model, array), getattr(expected, array))
    model = load_config("conf7.1").model()
    assert np.array_equal(model.T[3], TABLE2_TRANSITION) and np.array_equal(model.Z[:, 2], TABLE1_OBSERVATION)
    f = load_config("conf7.1").formulation
    assert f.commands == (0, 1, 2, 3, 4) and list(f.state_flight_states) == [0, 1, 2, 3, 4]
    assert f.observation(NavigationReport(flight_state=3, battery_fraction=0.2)) == 3


def test_a_configuration_object_builds_its_formulation_once():
    config = load_config("conf7.1")
    assert config.formulation is config.formulation and config.model() is config.model()


def test_navigation_report_rejects_values_outside_their_ranges():
    for kwargs, message in ((dict(flight_state=5), "flight_state must be an int in 0..4"),
                            (dict(flight_state=True), "flight_state"),
                            (dict(flight_state=0, battery_fraction=1.5), "battery_fraction must be a fraction"),
                            (dict(flight_state=0, explored_fraction=-0.1), "explored_fraction"),
                            (dict(flight_state=0, surface_type=7), "surface_type must be one of"),
                            (dict(flight_state=0, mission_time_s=-1.0), "mission_time_s")):
        with pytest.raises(ValueError, match=message):
            NavigationReport(**kwargs)
    with pytest.raises(FormulationError, match="formulation demo needs the navigation's battery_fraction"):
        NavigationReport(flight_state=1).require("battery_fraction", "demo")


def test_a_formulation_maps_actions_to_commands_and_summarises_the_belief_by_flight_state():
    tiger = build_tiger_pomdp()
    with pytest.raises(FormulationError, match="action name.*'listen'.*give commands="):
        Formulation("tiger", tiger)
    f = Formulation("tiger", tiger, commands=[1, 4, 4], state_flight_states=[1, 1])
    assert f.command(1) == 4 and f.action_for_command(4) == 1 and f.action_for_command(2) is None
    assert f.flight_state_belief([0.25, 0.75]) == (0.0, 1.0, 0.0, 0.0, 0.0)
    values, visits = f.per_command([3.0, 5.0, 7.0], [10, 20, 30])
    assert values[1] == 3.0 and values[4] == 7.0 and math.isnan(values[0]) and visits == (0, 10, 0, 0, 50)
    with pytest.raises(FormulationError, match="must define observation"):
        f.observation(NavigationReport(flight_state=0))
    assert all(math.isnan(p) for p in Formulation("tiger", tiger, commands=[1, 4, 4]).flight_state_belief([1, 0]))
    with pytest.raises(FormulationError, match="one navigation command 0..4 per action"):
        Formulation("tiger", tiger, commands=[1, 4])
    with pytest.raises(FormulationError, match="state_flight_states must give a flight state"):
        Formulation("tiger", tiger, commands=[1, 4, 4], state_flight_states=[0, 9])


def test_observe_report_and_observe_agree_for_the_published_formulation():
    config = load_config("conf7.1")
    a, b = make_policy(config, seed=4), make_policy(config, seed=4)
    for observation in (0, 1, 2, 2, 3):
        command_a, info_a = a.act()
        command_b, info_b = b.act()
        assert (command_a, info_a.root_values) == (command_b, info_b.root_values)
        a.observe(command_a, observation)
        b.observe_report(command_b, NavigationReport(flight_state=observation, battery_fraction=0.5,
                                                     explored_fraction=0.1, surface_type=0, target_found=True,
                                                     mission_time_s=40.0))


def test_a_command_other_than_the_policys_own_updates_the_belief_with_the_action_sending_it():
    policy = make_policy(load_config("conf7.1"), seed=0)
    policy.act()
    policy.observe(4, 4)  # the navigation landed (a failsafe, say), whatever the planner had chosen
    assert policy.belief_probabilities()[4] > 0.5


def _fake_entry_points(monkeypatch, entries):
    """Entry points as an installed package would declare them, for the look-up tests."""
    def entry_points(group=None):
        return [e for e in entries if e.group == group]
    monkeypatch.setattr(registry.metadata, "entry_points", entry_points)


def test_plugins_are_found_by_entry_point_and_their_errors_name_the_entry_point(monkeypatch):
    group = registry.FORMULATION_GROUP
    entries = [metadata.EntryPoint("demo", "uav4pe_mission_planner.uav4pe_model:FORMULATION_PLUGIN", group),
               metadata.EntryPoint("broken", "uav4pe_no_such_module:PLUGIN", group),
               metadata.EntryPoint("not-a-plugin", "uav4pe_mission_planner.uav4pe_model:STATE_NAMES", group),
               metadata.EntryPoint("twice", "a:b", group), metadata.EntryPoint("twice", "c:d", group),
               metadata.EntryPoint("uav4pe", "uav4pe_no_such_module:PLUGIN", group)]
    _fake_entry_points(monkeypatch, entries)
    with pytest.raises(PluginError, match="calls itself 'uav4pe'; the entry point's name must be the plugin's"):
        registry.formulation_plugin("demo")
    with pytest.raises(PluginError, match=r"formulation plugin 'broken' failed to import \(entry point "
                                          r"uav4pe.formulations 'broken = uav4pe_no_such_module:PLUGIN'\): "
                                          r"ModuleNotFoundError"):
        registry.formulation_plugin("broken")
    with pytest.raises(PluginError, match="is a tuple, not a uav4pe_mission_planner.registry.FormulationPlugin"):
        registry.formulation_plugin("not-a-plugin")
    with pytest.raises(PluginError, match="'twice' is registered twice"):
        registry.formulation_plugin("twice")
    assert registry.formulation_plugin("uav4pe").name == "uav4pe"  # a built-in name is never taken over
    assert registry.available(group)[:3] == ["uav4pe", "tabular", "uav4pe-energy"]
    assert "broken" in registry.available(group) and registry.available(group).count("uav4pe") == 1
    with pytest.raises(PluginError, match=r"unknown formulation 'nothing' \(known: uav4pe, tabular, "):
        registry.formulation_plugin("nothing")


def test_a_configuration_naming_a_plugin_that_fails_to_import_is_one_error_naming_file_line_and_plugin(
        tmp_path, monkeypatch):
    _fake_entry_points(monkeypatch, [metadata.EntryPoint("broken", "uav4pe_no_such_module:PLUGIN",
                                                         registry.POLICY_GROUP)])
    path = tmp_path / "c.yaml"
    text = (load_config("conf7.1").source and open(load_config("conf7.1").source).read())
    path.write_text(text.replace("policy: pomcp", "policy: {name: broken, parameters: {x: 1}}"))
    with pytest.raises(ConfigError) as error:
        load_config(path)
    message = str(error.value)
    assert message.startswith("%s:3: key 'policy.name': policy plugin 'broken' failed to import" % path)
    assert "\n" not in message


@dataclass(frozen=True)
class GreedyParameters:
    gain: float
    levels: int = 3
    names: List[str] = ()
    limit: Optional[float] = None

    def __post_init__(self):
        if self.levels > 9:
            raise registry.ParameterError("levels", "at most 9")


BUILT = []
GREEDY_PLUGIN = PolicyPlugin(name="greedy", parameters=GreedyParameters,
                             build=lambda f, p, c, s, k: BUILT.append(p) or POMCPPolicy(c, s, clock=k))


def test_plugin_parameters_are_checked_against_their_dataclass(tmp_path, monkeypatch):
    _fake_entry_points(monkeypatch, [metadata.EntryPoint("greedy", "%s:GREEDY_PLUGIN" % __name__,
                                                         registry.POLICY_GROUP)])
    Params, built = GreedyParameters, BUILT
    base = open(load_config("conf7.1").source).read()

    def load(parameters):
        path = tmp_path / "p.yaml"
        path.write_text(base.replace("policy: pomcp", "policy:\n  name: greedy\n  parameters:\n" + parameters))
        return load_config(path)

    config = load("    gain: 2\n    names: [a, b]\n")
    assert config.policy == "greedy" and config.policy_parameters == Params(2.0, 3, ["a", "b"], None)
    make_policy(config, seed=0)
    assert built == [config.policy_parameters]
    for text, expected in (("    levels: 2\n", "p.yaml:5: key 'policy.parameters.gain': missing required key"),
                           ("    gain: x\n", "p.yaml:6: key 'policy.parameters.gain': value 'x' is not a number"),
                           ("    gain: 1\n    levels: 12\n", "p.yaml:7: key 'policy.parameters.levels': at most 9"),
                           ("    gain: 1\n    speed: 3\n", "p.yaml:7: key 'policy.parameters.speed': unknown key"),
                           ("    gain: 1\n    names: a\n", "key 'policy.parameters.names': value 'a' is not a list")):
        with pytest.raises(ConfigError) as error:
            load(text)
        assert expected in str(error.value), str(error.value)


def test_pomcp_takes_its_settings_from_the_solver_block_not_parameters(tmp_path):
    base = open(load_config("conf7.1").source).read()
    path = tmp_path / "p.yaml"
    path.write_text(base.replace("policy: pomcp", "policy: {name: pomcp, parameters: {tree_queries: 5}}"))
    with pytest.raises(ConfigError, match="policy pomcp takes no parameters .its settings are the solver: block"):
        load_config(path)
    path.write_text(base.replace("policy: pomcp", "formulation: {name: uav4pe, parameters: {a: 1}}\npolicy: pomcp"))
    with pytest.raises(ConfigError, match="key 'formulation.parameters': formulation uav4pe takes no parameters"):
        load_config(path)


def test_rewards_belong_to_the_published_formulation_only(tmp_path):
    energy = open(load_config("uav4pe-energy").source).read()
    path = tmp_path / "e.yaml"
    path.write_text(energy + "rewards: {inspecting: 1}\n")
    with pytest.raises(ConfigError, match="only the uav4pe formulation reads rewards"):
        load_config(path)
    base = open(load_config("conf7.1").source).read()
    start, end = base.index("rewards:"), base.index("solver:")
    path.write_text(base[:start] + base[end:])
    with pytest.raises(ConfigError, match="key 'rewards': missing required key .the uav4pe formulation's six"):
        load_config(path)


def test_formulation_plugin_type_is_what_the_built_ins_use():
    for name in ("uav4pe", "tabular", "uav4pe-energy"):
        assert isinstance(registry.formulation_plugin(name), FormulationPlugin)
    for name in ("pomcp", "always_explore", "qmdp"):
        assert isinstance(registry.policy_plugin(name), PolicyPlugin)
