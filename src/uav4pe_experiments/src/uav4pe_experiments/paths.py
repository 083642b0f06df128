"""Where the experiments package finds its files: its catkin share folder (through uav4pe_environments.resources),
never a path relative to this module or to the current directory.

The 2022 reference data (the three result CSVs, the 23 original configuration files and the maps in the original
formats) is package data, ``data/uav4pe-2022/`` of this package, installed to ``share/uav4pe_experiments/data``.
The navigation-log archive of 2022 is not shipped: it is looked for in ``$UAV4PE_LEGACY_DATA`` or in
``shared/data/uav4pe-2022`` beside the catkin workspace (only known when running from a devel space).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Optional

from uav4pe_environments import resources

PACKAGE = 'uav4pe_experiments'
LEGACY_DATA_ENV = 'UAV4PE_LEGACY_DATA'


def package_root() -> Path:
    """The package's share folder: ``src/uav4pe_experiments`` in a devel space, ``<prefix>/share/...`` installed."""
    return resources.share_dir(PACKAGE)


def workspace_root() -> Optional[Path]:
    """The catkin workspace whose source space holds this package (a devel space), or None when installed."""
    source_space = resources.source_space(PACKAGE)
    return source_space.parent if source_space else None


def _beside_workspace(*parts: str) -> Optional[Path]:
    """``<workspace>/../shared/<parts>`` when running from a devel space and it exists, else None."""
    workspace = workspace_root()
    if workspace is None:
        return None
    path = workspace.parent.joinpath('shared', *parts)
    return path if path.exists() else None


def bundled_legacy_dir() -> Path:
    """The package's copy of the 2022 CSVs, configurations and maps (``data/uav4pe-2022``)."""
    return resources.find(PACKAGE, 'data', 'uav4pe-2022')


def navigation_log_sample_dir() -> Path:
    """A few 2022 navigation logs per mode (gzip-compressed, in the archive's ``<type>/<conf>/<Exp>/<map>/`` tree):
    the replay test's input (``data/uav4pe-2022/navigation-log-sample``)."""
    return resources.find(PACKAGE, 'data', 'uav4pe-2022', 'navigation-log-sample')


def legacy_data_dir() -> Path:
    """The original 2022 data set: ``$UAV4PE_LEGACY_DATA``, else ``shared/data/uav4pe-2022`` beside the workspace
    when it is there (it adds the navigation-log archive), else the package's copy."""
    configured = os.environ.get(LEGACY_DATA_ENV)
    if configured:
        return Path(configured)
    return _beside_workspace('data', 'uav4pe-2022') or bundled_legacy_dir()


def legacy_archive() -> Path:
    return legacy_data_dir() / 'navigation_logs_2022.tar.gz'


def legacy_csvs() -> list:
    """The three stored result CSVs of 2022 (simulation, emulation, real), those that exist."""
    return sorted(legacy_data_dir().glob('*_planetExpGlobalResults-*.csv'))


def legacy_configurations_dir() -> Path:
    return legacy_data_dir() / 'configurations'


def reference_dir() -> Optional[Path]:
    """``shared/reference`` beside the workspace (the paper's text), or None when it is not there."""
    return _beside_workspace('reference')
