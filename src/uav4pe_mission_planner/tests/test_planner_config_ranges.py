"""Every numeric planner setting has a documented range (config.py, README "Ranges") that the loader enforces with
a one-line error, so that a configuration that passes `config check` never exhausts memory or runs for minutes."""
import subprocess
import sys

import pytest

from uav4pe_mission_planner import config as planner_config
from uav4pe_mission_planner.config import ConfigError, config_dir, load_config


def _yaml_with(tmp_path, old, new):
    text = (config_dir() / "conf7.1.yaml").read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old,new,expected", [
    # the issue's cases: a MemoryError in `sim`, and minutes per decision
    ("  tree_queries: 1000", "  tree_queries: 10000000000",
     "key 'solver.tree_queries': value 10000000000 is out of range [1, 1000000]"),
    ("max_depth: 20", "max_depth: 100000000", "key 'max_depth': value 100000000 is out of range [1, 1000]"),
    # within their own ranges, but together about 10^9 simulation steps per decision
    ("max_depth: 20", "max_depth: 1000", None),
    ("n_steps: 100", "n_steps: 1000000000", "key 'n_steps': value 1000000000 is out of range [1, 100000]"),
    ("max_run_time_s: [360.0, 600.0, 720.0]", "max_run_time_s: [360.0, 1.0e+9]",
     "key 'max_run_time_s': value 1000000000.0 is out of range (0, 86400]"),
    ("  landed: -10.0", "  landed: -1.0e+300", "key 'rewards.landed': value -1e+300 is out of range [-1e+06, 1e+06]"),
    ("  exploration_constant: 1.0", "  exploration_constant: 1.0e12", "key 'solver.exploration_constant'"),
    ("  max_time_s: null", "  max_time_s: 1.0e+9", "key 'solver.max_time_s': value 1000000000.0 is out of range"),
    ("  particle_count: null", "  particle_count: 100000000000",
     "key 'solver.particle_count': value 100000000000 is out of range [1, 1000000]"),
    ("  crashReward: 0", "  crashReward: 1.0e+300", "key 'legacy.crashReward': value 1e+300 is out of range"),
    ("  nRuns: 1", "  nRuns: 10000000000", "key 'legacy.nRuns': value 10000000000 is out of range"),
])
def test_out_of_range_settings_are_one_line_errors(tmp_path, old, new, expected):
    if expected is None:  # the product check: both factors in range, their product not
        path = _yaml_with(tmp_path, "  tree_queries: 1000", "  tree_queries: 1000000")
        text = path.read_text().replace("max_depth: 20", "max_depth: 1000")
        path.write_text(text)
        expected = "key 'solver.tree_queries': tree_queries x max_depth = 1000000000 simulation steps per decision"
    else:
        path = _yaml_with(tmp_path, old, new)
    with pytest.raises(ConfigError) as error:
        load_config(path)
    message = str(error.value)
    assert expected in message and str(path) in message and "\n" not in message


def test_a_large_search_is_accepted_when_max_time_bounds_it(tmp_path):
    path = _yaml_with(tmp_path, "  tree_queries: 1000", "  tree_queries: 1000000")
    path.write_text(path.read_text().replace("max_depth: 20", "max_depth: 1000").replace(
        "  max_time_s: null", "  max_time_s: 2.0"))
    config = load_config(path)
    assert (config.solver.tree_queries, config.max_depth, config.solver.max_time_s) == (1000000, 1000, 2.0)


def test_the_limits_hold_what_the_docstring_says():
    # (tree_queries + 1) nodes of 288 bytes for UAV4PE's 5 actions x 5 observations: the bound is under 300 MB
    model = load_config("conf7.1").model()
    node_bytes = 8 * (1 + 2 * model.n_actions + model.n_actions * model.n_observations)
    assert node_bytes == 288 and (planner_config.MAX_TREE_QUERIES + 1) * node_bytes < 300e6
    for path in planner_config.shipped_config_paths():  # every shipped configuration is inside the ranges
        load_config(path)


def test_config_check_rejects_the_issue_case(tmp_path):
    bad = _yaml_with(tmp_path, "  tree_queries: 1000", "  tree_queries: 10000000000")
    result = subprocess.run([sys.executable, "-m", "uav4pe_mission_planner.config", "check", str(bad)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert result.stderr.strip().splitlines() == [
        "error: %s:18: key 'solver.tree_queries': value 10000000000 is out of range [1, 1000000]" % bad]


def test_ini_tree_queries_use_the_ini_key_name(tmp_path):
    from planner_testutils import original_config_files
    files = {p.name: p for p in original_config_files()}
    text = files["conf7.2.cfg"].read_text().replace("[solver]", "[solver]\nmaxDepthTree = 5000")
    path = tmp_path / "deep.cfg"
    path.write_text(text)
    with pytest.raises(ConfigError, match=r"key 'maxDepthTree': value 5000 is out of range \[1, 1000\]"):
        load_config(path)
