"""Navigation settings: one typed, defaulted record, loaded once from YAML (unknown keys and bad values are errors
naming the file and the key).

The YAML mirrors the dataclasses (every key optional, defaults are the original framework's values)::

    strategy: paper            # paper (section 3.4 of the paper) | as_run (the 2022 code, original-framework 2.4)
    pose_cell: measured        # measured: plan from the cell under the measured position (the original)
                               # goal: plan from the last cell whose goal converged
    loop_rate_hz: 5.0          # navigation loop rate
    altitudes: {explore_m: 1.2, inspect_m: 0.7, landed_below_m: 0.3}
    flight_goals: {velocity_horizontal_m_s: 1.0, velocity_vertical_m_s: 1.0, position_radius_m: 0.25,
                   goal_timeout_s: 10.0, takeoff_delay_s: 3.0, arm_timeout_s: 5.0, land_alignment_radius_m: 0.05,
                   touchdown_timeout_s: 10.0}
    battery_safety: {critical_fraction: 0.10, resume_fraction: 0.30, reserve_margin: 1.5}
    battery: {model: draining, initial_fraction: 1.0, flight_endurance_s: 600.0, charge_time_s: 1200.0,
              constant_fraction: 0.58}                       # the emulated vehicle's battery
    dynamics: {rate_hz: 50.0, w0_xy: 1.0, w0_z: 1.0, max_vel_xy: 2.5, max_vel_z: 1.0, auto_disarm_height_m: 0.2}
    target_detection: position # position: reaching the target cell finds the target (the original simulation)
                               # vision: the camera seeing the target marker finds it (the ROS modes' default)
    execution: published       # published: a new command takes over at once (the paper)
                               # as_run: the 2022 node's two threads sharing one flight-goal slot
    command_timing: {start_s: 0.0, first_delay_s: 0.0}  # headless simulator: command k >= 1 at start_s + k *
                               # period, the first at start_s + first_delay_s (the 2022 planner's start-up)

Every numeric setting has a range (``RANGES`` below, inclusive), checked by the loader and by every
``NavigationConfig``; a value outside it is an error naming the file and the key path, e.g.
``nav.yaml: battery.flight_endurance_s = 5.0 is out of range [30, 36000]``. ``battery_safety.critical_fraction`` is
the floor of the emergency-landing reserve (:mod:`uav4pe_navigation.reserve`) and never below 0.10;
``battery_safety.reserve_margin`` (1.5, range 1..10) multiplies the estimated landing time.

Shipped presets in the package's ``config/`` folder: ``navigation`` (the defaults: the published behaviour) and
``navigation_as_run`` (the 2022 behaviour: as-run strategy and execution, the 2022 command timing, the constant
battery).
"""
from __future__ import annotations

import dataclasses
import math
import os
import pathlib
import typing
from typing import Any, Dict, Tuple, Union

import yaml

from uav4pe_environments import resources
from uav4pe_environments.battery import BatteryParams
from uav4pe_environments.dynamics import DynamicsParams

from uav4pe_navigation.strategy import STRATEGY_VARIANTS

POSE_CELL_SOURCES = ("measured", "goal")
# How commands are executed: "published" = as the paper describes (a new command takes over at once; executor.py),
# "as_run" = as the 2022 navigation node ran them (two threads sharing one flight-goal slot; as_run_executor.py).
EXECUTION_MODES = ("published", "as_run")
# How the target is found: "position" = by reaching its cell (the original simulation), "vision" = by the camera
# seeing its ArUco marker (uav4pe_vision; the executor's observe_vision).
TARGET_DETECTION_MODES = ("position", "vision")


class ConfigError(ValueError):
    """A navigation settings file or value that cannot be used (the message names the file and key)."""


#: The documented range (inclusive) of every numeric setting, by its key path; enforced for every NavigationConfig
#: (loaded or built in code). They bound what the reference UAV in its arena can fly and what the loops can keep
#: up with: a navigation loop of 0.5..50 Hz and dynamics of 10..1000 Hz (a tick per loop at least), speeds,
#: convergence radii and altitudes of a small multicopter indoors, and a battery of 30 s to 10 h (shorter than a
#: landing takes, an emergency landing could never finish).
RANGES: Dict[str, Tuple[float, float]] = {
    "loop_rate_hz": (0.5, 50.0),
    "altitudes.explore_m": (0.2, 50.0),
    "altitudes.inspect_m": (0.1, 50.0),
    "altitudes.landed_below_m": (0.05, 2.0),
    "flight_goals.velocity_horizontal_m_s": (0.05, 10.0),
    "flight_goals.velocity_vertical_m_s": (0.05, 5.0),
    "flight_goals.position_radius_m": (0.01, 2.0),
    "flight_goals.goal_timeout_s": (0.5, 600.0),
    "flight_goals.takeoff_delay_s": (0.0, 60.0),
    "flight_goals.arm_timeout_s": (0.5, 120.0),
    "flight_goals.land_alignment_radius_m": (0.005, 1.0),
    "flight_goals.touchdown_timeout_s": (0.5, 600.0),
    "battery_safety.critical_fraction": (0.10, 0.90),
    "battery_safety.resume_fraction": (0.10, 1.0),
    "battery_safety.reserve_margin": (1.0, 10.0),
    "battery.initial_fraction": (0.0, 1.0),
    "battery.flight_endurance_s": (30.0, 36_000.0),
    "battery.charge_time_s": (1.0, 360_000.0),
    "battery.constant_fraction": (0.0, 1.0),
    "dynamics.rate_hz": (10.0, 1000.0),
    "dynamics.w0_xy": (0.05, 50.0),
    "dynamics.w0_z": (0.05, 50.0),
    "dynamics.max_vel_xy": (0.05, 20.0),
    "dynamics.max_vel_z": (0.05, 10.0),
    "dynamics.auto_disarm_height_m": (0.0, 5.0),
    "command_timing.start_s": (0.0, 3600.0),
    "command_timing.first_delay_s": (0.0, 600.0),
}


def _check_ranges(record, prefix: str = "") -> None:
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        key = prefix + f.name
        if dataclasses.is_dataclass(value):
            _check_ranges(value, key + ".")
        elif key in RANGES:
            low, high = RANGES[key]
            if not low <= value <= high:  # (NaN fails too)
                raise ValueError("%s = %r is out of range [%g, %g]" % (key, value, low, high))


@dataclasses.dataclass(frozen=True)
class Altitudes:
    explore_m: float = 1.2
    inspect_m: float = 0.7
    landed_below_m: float = 0.3

    def __post_init__(self):
        if not 0 < self.landed_below_m < self.inspect_m <= self.explore_m:
            raise ValueError("altitudes must satisfy 0 < landed_below_m < inspect_m <= explore_m")


@dataclasses.dataclass(frozen=True)
class FlightGoalParams:
    """How flight goals behave (the original's spar flight actions and their values)."""

    velocity_horizontal_m_s: float = 1.0
    velocity_vertical_m_s: float = 1.0
    position_radius_m: float = 0.25
    goal_timeout_s: float = 10.0
    takeoff_delay_s: float = 3.0
    arm_timeout_s: float = 5.0
    # Not in the original (it always landed at the map origin): before descending on a safe cell the UAV holds
    # until it is this close to the cell centre, so that the touchdown is inside the cell (0.25 m cells).
    land_alignment_radius_m: float = 0.05
    touchdown_timeout_s: float = 10.0

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "takeoff_delay_s":
                if value < 0:
                    raise ValueError("takeoff_delay_s must be >= 0")
            elif not value > 0:
                raise ValueError("%s must be positive, got %r" % (f.name, value))


@dataclasses.dataclass(frozen=True)
class BatterySafety:
    #: the floor of the emergency-landing reserve (uav4pe_navigation.reserve)
    critical_fraction: float = 0.10
    resume_fraction: float = 0.30
    #: the reserve is this many times the estimated landing time's share of the endurance
    reserve_margin: float = 1.5

    def __post_init__(self):
        if not 0.0 <= self.critical_fraction < self.resume_fraction <= 1.0:
            raise ValueError("battery_safety needs 0 <= critical_fraction < resume_fraction <= 1")


@dataclasses.dataclass(frozen=True)
class CommandTiming:
    """When the planner's commands reach the navigation in the headless simulator (the ROS modes keep the planner
    node's own schedule): command k >= 1 at ``start_s + k * period``, the first one ``first_delay_s`` after
    ``start_s``. The defaults put the first command at t = 0 and the next ones a period apart."""

    start_s: float = 0.0
    first_delay_s: float = 0.0

    def __post_init__(self):
        if not (self.start_s >= 0 and self.first_delay_s >= 0):
            raise ValueError("command_timing start_s and first_delay_s must be >= 0")


@dataclasses.dataclass(frozen=True)
class NavigationConfig:
    strategy: str = "paper"
    pose_cell: str = "measured"
    loop_rate_hz: float = 5.0
    altitudes: Altitudes = Altitudes()
    flight_goals: FlightGoalParams = FlightGoalParams()
    battery_safety: BatterySafety = BatterySafety()
    battery: BatteryParams = BatteryParams()
    dynamics: DynamicsParams = DynamicsParams()
    target_detection: str = "position"
    execution: str = "published"
    command_timing: CommandTiming = CommandTiming()

    def __post_init__(self):
        if self.strategy not in STRATEGY_VARIANTS:
            raise ValueError("strategy must be one of %s, got %r" % (", ".join(STRATEGY_VARIANTS), self.strategy))
        if self.pose_cell not in POSE_CELL_SOURCES:
            raise ValueError("pose_cell must be one of %s, got %r" % (", ".join(POSE_CELL_SOURCES), self.pose_cell))
        if not self.loop_rate_hz > 0:
            raise ValueError("loop_rate_hz must be positive")
        if self.execution not in EXECUTION_MODES:
            raise ValueError("execution must be one of %s, got %r" % (", ".join(EXECUTION_MODES), self.execution))
        if self.target_detection not in TARGET_DETECTION_MODES:
            raise ValueError("target_detection must be one of %s, got %r"
                             % (", ".join(TARGET_DETECTION_MODES), self.target_detection))
        _check_ranges(self)


def config_dir() -> pathlib.Path:
    """The package's folder of shipped settings files (in its catkin share folder)."""
    return resources.find("uav4pe_navigation", "config")


def _build(cls, data: Any, where: str, prefix: str = ""):
    if not isinstance(data, dict):
        raise ConfigError("%s: expected a mapping, got %s" % (where, type(data).__name__))
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs: Dict[str, Any] = {}
    for key, value in data.items():
        if key not in fields:
            raise ConfigError("%s: unknown key '%s' (known: %s)" % (where, key, ", ".join(fields)))
        kind = hints[key]
        key_where = "%s.%s" % (where, key) if not where.endswith(":") else "%s %s" % (where, key)
        if dataclasses.is_dataclass(kind):
            kwargs[key] = _build(kind, value, key_where, prefix + key + ".")
        elif kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError("%s: expected a number, got %r" % (key_where, value))
            low, high = RANGES.get(prefix + key, (-math.inf, math.inf))
            if not low <= value <= high:  # before the record's own checks, so the message names the key
                raise ConfigError("%s = %r is out of range [%g, %g]" % (key_where, float(value), low, high))
            kwargs[key] = float(value)
        elif kind is str:
            if not isinstance(value, str):
                raise ConfigError("%s: expected a string, got %r" % (key_where, value))
            kwargs[key] = value
        elif kind is bool:
            if not isinstance(value, bool):
                raise ConfigError("%s: expected true or false, got %r" % (key_where, value))
            kwargs[key] = value
        else:  # pragma: no cover - every field type is handled above
            raise TypeError("unsupported settings field type %r" % kind)
    try:
        return cls(**kwargs)
    except ValueError as err:
        raise ConfigError("%s: %s" % (where, err)) from None


def parse_navigation_config(data: Any, source: str = "<settings>") -> NavigationConfig:
    return _build(NavigationConfig, {} if data is None else data, source + ":")


def load_navigation_config(name_or_path: Union[str, os.PathLike] = "navigation") -> NavigationConfig:
    """Load a shipped preset by name ('navigation', 'navigation_as_run') or a YAML file by path."""
    text_name = os.fspath(name_or_path)
    path = pathlib.Path(text_name)
    if not (text_name.endswith((".yaml", ".yml")) or os.sep in text_name):
        path = config_dir() / (text_name + ".yaml")
        if not path.is_file():
            known = sorted(p.stem for p in config_dir().glob("navigation*.yaml"))
            raise ConfigError("unknown navigation settings '%s' (known: %s, or a path to a .yaml file)"
                              % (text_name, ", ".join(known)))
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ConfigError("%s: cannot read navigation settings: %s" % (path, err)) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ConfigError("%s: invalid YAML: %s" % (path, str(err).replace("\n", " "))) from None
    return parse_navigation_config(data, str(path))
