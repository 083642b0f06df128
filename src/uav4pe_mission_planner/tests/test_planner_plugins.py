"""The example plugin package (examples/uav4pe_plugin_example): installed with pip into a throw-away virtual
environment, its formulation and policy are found through the entry points uav4pe.formulations and uav4pe.policies,
with no change to the workspace."""
import os
import pathlib
import shutil
import subprocess
import sys

import pytest
from uav4pe_environments import resources

import uav4pe_mission_planner

EXAMPLE = resources.find("uav4pe_mission_planner", "examples", "uav4pe_plugin_example")
CONFIG = "src/uav4pe_plugin_example/example.yaml"

USE_PLUGIN = """
import sys
from uav4pe_mission_planner.config import load_config
from uav4pe_mission_planner.formulation import NavigationReport
from uav4pe_mission_planner.policy import make_policy
from uav4pe_mission_planner.registry import FORMULATION_GROUP, POLICY_GROUP, available

config = load_config(sys.argv[1])
policy = make_policy(config, seed=0)
policy.reset()
commands = []
for battery in (1.0, 0.9, 0.5, 0.25, 0.2, 0.15):
    command, info = policy.act()
    commands.append(command)
    policy.observe_report(command, NavigationReport(flight_state=2 if command == 2 else 4,
                                                    battery_fraction=battery))
print(config.formulation.name, type(policy).__name__, available(FORMULATION_GROUP)[-1],
      available(POLICY_GROUP)[-1], " ".join(map(str, commands)))
"""


def _workspace_path():
    """What env.sh puts on the path: the catkin devel space and the venv's packages (the planner and numba)."""
    return os.pathsep.join(p for p in sys.path
                           if p and os.path.isdir(p) and os.path.basename(p) in ("site-packages", "dist-packages"))


def _install(root, package):
    """A throw-away venv under `root` with `package` pip-installed into it; (its python, the environment)."""
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", "--system-site-packages", str(venv)], check=True)
    python = venv / "bin" / "python"
    env = dict(os.environ, PYTHONPATH=_workspace_path(), PIP_DISABLE_PIP_VERSION_CHECK="1")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet", "--no-index",
                    "--no-build-isolation", "--no-deps", str(package)], check=True, env=env, capture_output=True)
    return python, env


def _copy(destination):
    shutil.copytree(EXAMPLE, destination, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    return destination


@pytest.fixture(scope="module")
def plugin_venv(tmp_path_factory):
    root = tmp_path_factory.mktemp("plugin")
    source = _copy(root / "uav4pe_plugin_example")  # pip builds in the source folder: keep the repository clean
    python, env = _install(root, source)
    return python, env, source


def test_the_installed_example_registers_its_formulation_and_policy(plugin_venv):
    python, env, source = plugin_venv
    result = subprocess.run([str(python), "-c", USE_PLUGIN, str(source / CONFIG)], env=env, capture_output=True,
                            text=True, check=True)
    name, policy, formulation, policy_name, commands = result.stdout.split(" ", 4)
    assert (name, policy, formulation, policy_name) == ("battery-return", "ExploreUntilLowPolicy", "battery-return",
                                                        "explore-until-low")
    # Explore while the expected battery is above 30 %, then Land
    assert commands.split()[:3] == ["2", "2", "2"] and commands.split()[-1] == "4"
    check = subprocess.run([str(python), "-m", "uav4pe_mission_planner.config", "check", str(source / CONFIG)],
                           env=env, capture_output=True, text=True)
    assert check.returncode == 0 and check.stdout.startswith("ok battery-return-example: policy=explore-until-low")
    # the planner the venv imports is this workspace's, unchanged
    where = subprocess.run([str(python), "-c", "import uav4pe_mission_planner; print(uav4pe_mission_planner.__file__)"],
                           env=env, capture_output=True, text=True, check=True).stdout.strip()
    assert pathlib.Path(where).resolve() == pathlib.Path(uav4pe_mission_planner.__file__).resolve()


def test_without_the_package_the_configuration_names_an_unknown_formulation(plugin_venv):
    _python, env, source = plugin_venv
    result = subprocess.run([sys.executable, "-m", "uav4pe_mission_planner.config", "check", str(source / CONFIG)],
                            env=env, capture_output=True, text=True)
    assert result.returncode == 1
    assert result.stderr.strip() == ("error: %s:5: key 'formulation.name': unknown formulation 'battery-return' "
                                     "(known: uav4pe, tabular, uav4pe-energy)" % (source / CONFIG))


def test_a_plugin_whose_module_fails_to_import_is_one_error_naming_it(tmp_path):
    broken = _copy(tmp_path / "broken")
    project = (broken / "pyproject.toml").read_text()
    (broken / "pyproject.toml").write_text(project.replace('name = "uav4pe-plugin-example"',
                                                           'name = "uav4pe-plugin-broken"').replace(
        'battery-return = "uav4pe_plugin_example.formulation:PLUGIN"',
        'battery-broken = "uav4pe_plugin_example.missing_module:PLUGIN"'))
    python, env = _install(tmp_path, broken)
    config = tmp_path / "broken.yaml"
    config.write_text((broken / CONFIG).read_text().replace("name: battery-return\n", "name: battery-broken\n"))
    result = subprocess.run([str(python), "-m", "uav4pe_mission_planner.config", "check", str(config)], env=env,
                            capture_output=True, text=True)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 1 and len(lines) == 1
    assert ("key 'formulation.name': formulation plugin 'battery-broken' failed to import (entry point "
            "uav4pe.formulations 'battery-broken = uav4pe_plugin_example.missing_module:PLUGIN' of "
            "uav4pe-plugin-broken 0.1.0): ModuleNotFoundError") in lines[0]
