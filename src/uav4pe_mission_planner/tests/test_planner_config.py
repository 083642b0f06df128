"""The shipped YAML configurations, the original INI files and the loader's error messages."""
import math
import subprocess
import sys

import pytest

from planner_testutils import ALL_NAMES, original_config_files
from uav4pe_mission_planner.config import (ConfigError, MissionConfig, Rewards, config_dir, load_config,
                                           shipped_config_paths)

# Tables A1 and A2 of the paper: discount, nSteps, maxDepthTree, maxRunTime, the six rewards
# (inspecting, exploring, landed, landing, hovering, illegal-move penalty)
PAPER = {
    "conf1": (0.9, 100, 20, [360], (20, 50, 1, -15, -10, -2)),
    "conf2": (0.99, 100, 20, [360], (20, 50, 1, -15, -10, -2)),
    "conf3": (0.9, 100, 20, [360], (1, 5, 0, -2, -2, -2)),
    "conf4": (0.99, 100, 20, [360], (1, 5, 0, -2, -2, -2)),
    "conf5": (0.9, 100, 20, [360], (2, 5, -2, -2, -2, -2)),
    "conf6": (0.99, 100, 20, [360], (2, 5, -2, -2, -2, -2)),
    "conf7": (0.99, 100, 20, [360, 600, 720], (20, 50, -10, -15, -10, -2)),
    "conf7.1": (0.9, 100, 20, [360, 600, 720], (20, 50, -10, -15, -10, -2)),
    "conf8": (0.99, 100, 20, [360, 600], (20, 50, -10, -10, -10, -2)),
    "conf8.1": (0.9, 100, 20, [600], (20, 50, -10, -10, -10, -2)),
    "conf9": (0.99, 100, 20, [600], (0, 5, 0, 0, 0, -100)),
    "conf10": (0.99, 100, 20, [600], (2, 5, 1, 0, 0, -10)),
    "conf11": (0.99, 100, 20, [600], (2, 5, 1, 0, 0, -50)),
    "conf12": (0.99, 100, 20, [600], (2, 5, 1, -1, -1, -50)),
}
for _i, _d in zip(range(2, 10), (0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1)):
    PAPER["conf7.%d" % _i] = (_d, 100, 20, [720], (20, 50, -10, -15, -10, -2))


def _rewards_tuple(config: MissionConfig):
    r = config.rewards
    return (r.inspecting, r.exploring, r.landed, r.landing, r.hovering, r.illegal_move_penalty)


def test_all_23_configurations_are_shipped():
    assert sorted(p.stem for p in shipped_config_paths()) == sorted(ALL_NAMES)


@pytest.mark.parametrize("name", sorted(PAPER))
def test_shipped_yaml_matches_the_paper_tables(name):
    config = load_config(config_dir() / ("%s.yaml" % name))
    discount, n_steps, depth, run_times, rewards = PAPER[name]
    assert config.name == name and config.policy == "pomcp"
    assert config.discount == pytest.approx(discount)
    assert (config.n_steps, config.max_depth) == (n_steps, depth)
    assert config.max_run_time_s == [float(t) for t in run_times]
    assert _rewards_tuple(config) == rewards
    # solver settings not in the tables: BasicPOMCP's defaults
    assert (config.solver.tree_queries, config.solver.exploration_constant, config.solver.rollout_policy) == \
        (1000, 1.0, "random")


def test_conf0_is_the_always_explore_baseline():
    config = load_config("conf0")
    assert config.policy == "always_explore"
    assert config.max_run_time_s == [720.0]
    assert "baseline" in config.notes


def test_every_original_ini_file_loads_and_agrees_with_its_yaml():
    files = original_config_files()
    assert len(files) == 23
    layouts = set()
    for path in files:
        ini = load_config(path)
        shipped = load_config(config_dir() / (path.stem + ".yaml"))
        layouts.add(path.read_text().count("[solver]"))
        assert ini.name == shipped.name
        assert ini.policy == shipped.policy
        assert math.isclose(ini.discount, shipped.discount)
        assert ini.n_steps == shipped.n_steps
        assert _rewards_tuple(ini) == _rewards_tuple(shipped)
        assert ini.max_run_time_s == shipped.max_run_time_s
        assert ini.map_name == shipped.map_name
        assert ini.legacy["targetFoundReward"] == shipped.legacy["targetFoundReward"]
    assert layouts == {0, 1}, "both INI layouts (A without [solver], B with it) must be covered"


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def _yaml_with(tmp_path, old, new, name="bad.yaml"):
    text = (config_dir() / "conf7.1.yaml").read_text()
    assert old in text
    return _write(tmp_path, name, text.replace(old, new, 1))


@pytest.mark.parametrize("old,new,expected", [
    ("discount: 0.9", "discount: 1.5", "bad.yaml:4: key 'discount': value 1.5 is out of range (0, 1]"),
    ("discount: 0.9", "discount: 0", "key 'discount': value 0.0 is out of range (0, 1]"),
    ("n_steps: 100", "n_steps: many", "key 'n_steps': value 'many' is not an integer"),
    ("n_steps: 100", "n_steps: 100.5", "key 'n_steps': value 100.5 is not an integer"),
    ("max_depth: 20", "max_depth: 0", "key 'max_depth': value 0 must be >= 1"),
    ("  landed: -10.0", "  landed: high", "key 'rewards.landed': value 'high' is not a number"),
    ("  landed: -10.0", "  landed: .inf", "key 'rewards.landed': value inf is not finite"),
    ("  landed: -10.0\n", "", "key 'rewards.landed': missing required key"),
    ("  hovering: -10.0", "  hovering: -10.0\n  crashing: 3", "key 'rewards.crashing': unknown key"),
    ("policy: pomcp", "policy: greedy", "key 'policy': unknown policy 'greedy' (known: always_explore, pomcp, qmdp)"),
    ("  tree_queries: 1000", "  tree_queries: true", "key 'solver.tree_queries': value True is not an integer"),
    ("  exploration_constant: 1.0", "  exploration_constant: -1", "key 'solver.exploration_constant'"),
    ("  belief: particle", "  belief: kalman", "key 'solver.belief'"),
    ("max_run_time_s: [360.0, 600.0, 720.0]", "max_run_time_s: [360.0, -1]", "key 'max_run_time_s'"),
    ("name: conf7.1", "name: conf7.1\nname: again", "key 'name': duplicate key"),
    ("name: conf7.1", "nmae: conf7.1", "key 'nmae': unknown key"),
])
def test_malformed_yaml_names_file_line_key_and_value(tmp_path, old, new, expected):
    path = _yaml_with(tmp_path, old, new)
    with pytest.raises(ConfigError) as error:
        load_config(path)
    message = str(error.value)
    assert expected in message and str(path) in message and "\n" not in message


def test_yaml_syntax_error_and_empty_file(tmp_path):
    with pytest.raises(ConfigError, match=r"x.yaml:2: YAML syntax error"):
        load_config(_write(tmp_path, "x.yaml", "name: [conf\n"))
    with pytest.raises(ConfigError, match="empty"):
        load_config(_write(tmp_path, "e.yaml", "# nothing\n"))
    with pytest.raises(ConfigError, match="no such configuration file"):
        load_config(tmp_path / "missing.yaml")
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(b"name: \xff\xfe\n")
    with pytest.raises(ConfigError, match="cannot read the file"):
        load_config(binary)
    with pytest.raises(ConfigError, match="unknown configuration format"):
        load_config(_write(tmp_path, "c.json", "{}"))


def _ini(tmp_path, old, new, source="conf7.2.cfg"):
    files = {p.name: p for p in original_config_files()}
    text = files[source].read_text()
    assert old in text
    return _write(tmp_path, "bad.cfg", text.replace(old, new, 1))


@pytest.mark.parametrize("source,old,new,expected", [
    ("conf7.2.cfg", "discountFactor =0.80", "discountFactor =0.8x", "bad.cfg:21: key 'discountFactor': value '0.8x' is not a number"),
    ("conf7.1.cfg", "discountFactor =0.90", "discountFactor =2", "key 'discountFactor': value 2.0 is out of range"),
    ("conf7.2.cfg", "landedReward =-10", "landedRewrd =-10", "key 'problem.landedRewrd': unknown key for layout B"),
    ("conf7.1.cfg", "hoveringReward =-10\n", "", "key 'hoveringReward': missing required key (layout A)"),
    ("conf7.1.cfg", "nSteps = 100", "nSteps = -3", "key 'nSteps': value -3 must be >= 1"),
    ("conf7.1.cfg", "[heuristics]", "[heuristic]\nfoo = 1", "section [heuristic]: unknown section for layout A"),
    ("conf7.1.cfg", "savePolicy = true", "savePolicy = maybe", "key 'savePolicy': value 'maybe' is not true/false"),
    ("conf7.1.cfg", "nRuns = 1", "nRuns 1", "expected 'key = value' or '[section]'"),
])
def test_malformed_ini_names_file_line_and_key(tmp_path, source, old, new, expected):
    path = _ini(tmp_path, old, new, source)
    with pytest.raises(ConfigError) as error:
        load_config(path)
    assert expected in str(error.value) and "\n" not in str(error.value)


def test_ini_without_a_known_layout(tmp_path):
    with pytest.raises(ConfigError, match="not a UAV4PE INI file"):
        load_config(_write(tmp_path, "odd.ini", "[general]\nx = 1\n"))


def test_ini_optional_planner_keys_and_unknown_name_defaults(tmp_path):
    files = {p.name: p for p in original_config_files()}
    text = files["conf7.2.cfg"].read_text().replace("[solver]", "[solver]\nmaxDepthTree = 12\ntreeQueries = 64\n"
                                                    "maxRunTime = 300")
    config = load_config(_write(tmp_path, "conf99.cfg", text))
    assert (config.max_depth, config.solver.tree_queries, config.max_run_time_s) == (12, 64, [300.0])
    assert config.policy == "pomcp" and config.discount == pytest.approx(0.8)


def test_cli_check_ok_and_malformed(tmp_path):
    good = str(config_dir() / "conf7.1.yaml")
    ok = subprocess.run([sys.executable, "-m", "uav4pe_mission_planner.config", "check", good],
                        capture_output=True, text=True)
    assert ok.returncode == 0 and ok.stdout.startswith("ok conf7.1:")
    bad = _yaml_with(tmp_path, "discount: 0.9", "discount: -0.1")
    result = subprocess.run([sys.executable, "-m", "uav4pe_mission_planner.config", "check", good, str(bad)],
                            capture_output=True, text=True)
    assert result.returncode == 1
    errors = result.stderr.strip().splitlines()
    assert len(errors) == 1 and errors[0].startswith("error: %s:4: key 'discount'" % bad)


def test_rewards_are_typed():
    config = load_config("conf9")
    assert isinstance(config.rewards, Rewards)
    assert config.rewards.illegal_move_penalty == -100.0
