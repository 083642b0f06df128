"""Shared helpers for the mission-planner tests."""
import pathlib

import pytest

REPO_ROOT = pathlib.Path(__file__).resolve().parents[3]
#: the original UAV4PE 2022 configuration files: in the shared data folder next to the repository when it is
#: there, else the repository's copy in reference-data/
_BESIDE = REPO_ROOT.parent / "shared" / "data" / "uav4pe-2022" / "configurations"
ORIGINAL_CONFIG_DIR = _BESIDE if _BESIDE.is_dir() else REPO_ROOT / "reference-data" / "uav4pe-2022" / "configurations"

ALL_NAMES = ["conf%d" % i for i in range(13)] + ["conf7.%d" % i for i in range(1, 10)] + ["conf8.1"]


def original_config_files():
    if not ORIGINAL_CONFIG_DIR.is_dir():
        pytest.skip("original UAV4PE configuration files not found at %s" % ORIGINAL_CONFIG_DIR)
    return sorted(ORIGINAL_CONFIG_DIR.glob("*.cfg"))


def require_pomdp_py():
    """Skip the calling test unless pomdp-py (and scipy, which it needs) can be imported."""
    pytest.importorskip("pomdp_py", reason="pomdp-py is not installed: .venv/bin/pip install -c constraints.txt "
                                           "-r requirements-bench.txt")
    return pytest.importorskip("scipy.stats")
