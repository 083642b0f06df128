"""Where the experiments package finds its files (one place, relative to this module, never to the cwd)."""
from __future__ import annotations

import os
from pathlib import Path

LEGACY_DATA_ENV = 'UAV4PE_LEGACY_DATA'


def package_root() -> Path:
    """The ``uav4pe_experiments`` catkin package folder (holds config/, scripts/, tests/)."""
    return Path(__file__).resolve().parents[2]


def workspace_root() -> Path:
    """The catkin workspace (repository root) holding ``src/``."""
    return package_root().parents[1]


def bundled_legacy_dir() -> Path:
    """The copy of the 2022 CSVs, configurations and maps kept in the repository (``reference-data/``)."""
    return workspace_root() / 'reference-data' / 'uav4pe-2022'


def legacy_data_dir() -> Path:
    """The original 2022 data set: ``$UAV4PE_LEGACY_DATA``, else ``shared/data/uav4pe-2022`` beside the workspace
    when it is there, else the repository's copy (which lacks only the navigation-log archive)."""
    configured = os.environ.get(LEGACY_DATA_ENV)
    if configured:
        return Path(configured)
    beside = workspace_root().parent / 'shared' / 'data' / 'uav4pe-2022'
    return beside if beside.is_dir() else bundled_legacy_dir()


def legacy_archive() -> Path:
    return legacy_data_dir() / 'navigation_logs_2022.tar.gz'


def legacy_csvs() -> list:
    """The three stored result CSVs of 2022 (simulation, emulation, real), those that exist."""
    return sorted(legacy_data_dir().glob('*_planetExpGlobalResults-*.csv'))


def legacy_configurations_dir() -> Path:
    return legacy_data_dir() / 'configurations'


def reference_dir() -> Path:
    return workspace_root().parent / 'shared' / 'reference'
