"""What a mission is run with, loaded and validated once before anything moves (ROS-free).

One loader for every harness (the headless simulator and the navigation node): the map, the planner configuration,
the navigation settings preset (with an optional ``target_detection`` override, which the settings name records as
"+vision" / "+position"), the seed and the run length (default: the configuration's). Errors are
:class:`MissionSetupError` (a ``ValueError``) or the loaders' own errors, each naming the input that is wrong.
"""
from __future__ import annotations

import dataclasses
import math
import os
from typing import Any, Optional, Union

from uav4pe_environments.maps import GridMap, load_map
from uav4pe_mission_planner.config import MissionConfig, load_config

from uav4pe_navigation.config import NavigationConfig, load_navigation_config


DEFAULT_NAVIGATION = "navigation"
DEFAULT_PLANNING_PERIOD_S = 10.0


class MissionSetupError(ValueError):
    """A mission input that cannot be used (the message says which and why)."""


def default_max_run_time(config: Any) -> float:
    """The configuration's run length: the last entry of ``max_run_time_s`` (the latest 2022 batch length)."""
    value = getattr(config, "max_run_time_s", None)
    if isinstance(value, (list, tuple)):
        if not value:
            raise MissionSetupError("configuration %s has an empty max_run_time_s" % getattr(config, "name", "?"))
        value = value[-1]
    if value is None:
        raise MissionSetupError("configuration %s has no max_run_time_s" % getattr(config, "name", "?"))
    return float(value)


def check_seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise MissionSetupError("seed must be a non-negative integer, got %r" % (seed,))
    return seed


@dataclasses.dataclass(frozen=True)
class MissionSetup:
    grid: GridMap
    nav_config: NavigationConfig
    navigation_name: str          # the preset's name or file, "custom" for a given object, + "+<detection>"
    conf_name: str                # the planner configuration's name (or the name given, without a configuration)
    config: Any                   # the planner configuration (uav4pe_mission_planner.config), or None
    seed: int
    max_run_time_s: float

    def run_name(self, planning_period_s: float = DEFAULT_PLANNING_PERIOD_S) -> str:
        """The run's file name stem: ``<conf>_<map>_seed<seed>`` and every setting that changes the result when it
        is not the default: the navigation settings (``_navigation_as_run``, a file's stem), the target detection
        override (``_vision``), a run length other than the configuration's (``_600s``) and a planning period
        other than 10 s (``_period5s``). Two runs with different settings never share a name."""
        parts = ["%s_%s_seed%d" % (self.conf_name, self.grid.name, self.seed)]
        settings, _, detection = self.navigation_name.partition("+")
        stem = os.path.splitext(os.path.basename(settings))[0]
        if stem != DEFAULT_NAVIGATION:
            parts.append(stem)
        if detection:
            parts.append(detection)
        if self.config is None or self.max_run_time_s != default_max_run_time(self.config):
            parts.append("%gs" % self.max_run_time_s)
        if planning_period_s != DEFAULT_PLANNING_PERIOD_S:
            parts.append("period%gs" % planning_period_s)
        return "_".join(parts)

    @property
    def max_decisions(self) -> Optional[int]:
        """The planner's decision limit (its configuration's ``n_steps``; None without a configuration)."""
        return None if self.config is None else int(self.config.n_steps)


def load_mission_setup(conf: Union[str, os.PathLike, MissionConfig] = "conf7.1", map_name: Union[str, GridMap] = "map-16A",
                       seed: int = 0, max_run_time_s: Optional[float] = None,
                       navigation: Union[str, os.PathLike, NavigationConfig] = "navigation",
                       target_detection: str = "", with_planner_config: bool = True,
                       navigation_name: Optional[str] = None) -> MissionSetup:
    """Load and check everything a mission needs.

    ``conf`` is a configuration name or file, or a loaded ``MissionConfig``. ``navigation`` is a preset name, a
    YAML file or a NavigationConfig (e.g. parsed from the parameter server); ``navigation_name`` names the latter
    in the record (default "custom"). ``max_run_time_s`` None takes the
    configuration's run length. ``target_detection`` ("" = the settings' value)
    overrides the navigation settings' ``target_detection``. With ``with_planner_config`` false (a harness that
    brings its own policy) ``conf`` is only a name and ``max_run_time_s`` is required.
    """
    seed = check_seed(seed)
    if max_run_time_s is not None and not (isinstance(max_run_time_s, (int, float)) and max_run_time_s > 0
                                           and math.isfinite(max_run_time_s)):
        raise MissionSetupError("max run time must be a positive number of seconds, got %r" % (max_run_time_s,))
    if not with_planner_config and max_run_time_s is None:
        raise MissionSetupError("max_run_time_s is required when a policy object is given")
    grid = map_name if isinstance(map_name, GridMap) else load_map(map_name)
    if isinstance(navigation, NavigationConfig):
        nav_config, nav_name = navigation, navigation_name or "custom"
    else:
        nav_config, nav_name = load_navigation_config(navigation), str(navigation)
    if target_detection and target_detection != nav_config.target_detection:
        try:
            nav_config = dataclasses.replace(nav_config, target_detection=target_detection)
        except ValueError as err:
            raise MissionSetupError("target_detection: %s" % err) from None
        nav_name += "+" + target_detection
    config = None
    conf_name = str(conf)
    if with_planner_config:
        config = conf if isinstance(conf, MissionConfig) else load_config(conf)
        conf_name = config.name
        if max_run_time_s is None:
            max_run_time_s = default_max_run_time(config)
    return MissionSetup(grid=grid, nav_config=nav_config, navigation_name=nav_name, conf_name=conf_name,
                        config=config, seed=seed, max_run_time_s=float(max_run_time_s))
