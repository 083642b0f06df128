"""Shared helpers for the mission-planner tests."""
import pytest

from uav4pe_environments import resources

ALL_NAMES = ["conf%d" % i for i in range(13)] + ["conf7.%d" % i for i in range(1, 10)] + ["conf8.1"]


def original_config_files():
    """The 23 original UAV4PE 2022 configuration files (INI), shipped as reference data of uav4pe_experiments."""
    folder = resources.find("uav4pe_experiments", "data", "uav4pe-2022", "configurations")
    files = sorted(folder.glob("*.cfg"))
    assert len(files) == 23, "expected the 23 original configuration files in %s, found %d" % (folder, len(files))
    return files


def require_pomdp_py():
    """Skip the calling test unless pomdp-py (and scipy, which it needs) can be imported."""
    pytest.importorskip("pomdp_py", reason="pomdp-py is not installed: ./setup.sh development")
    return pytest.importorskip("scipy.stats")
