"""Mission configurations: one loader for the shipped YAML files and the original UAV4PE INI files.

``load_config(path) -> MissionConfig`` reads

* YAML (``.yaml``/``.yml``, the package's ``config/`` folder holds conf0..conf12, conf7.1..conf7.9, conf8.1), and
* the original INI files (``.cfg``/``.ini``) in both of their layouts: layout A (sections ``[pomcp]``,
  ``[problem]`` with ``discountFactor``, ``[heuristics]``, ``[simulation]`` with ``nSteps``) and layout B
  (``[conf]``, ``[experiment]`` with ``maxSteps``, ``[code]``, ``[solver]`` with ``discountFactor``, ``[problem]``,
  ``[heuristics]``). An INI file does not carry the policy, ``maxRunTime``, ``maxDepthTree``, where it was used, or
  solver settings: those come from the shipped YAML file of the same name when there is one (the paper's Tables
  A1/A2), else from the defaults below.

A YAML file names its formulation and policy (``formulation:`` and ``policy:``, each a registered name, or a
mapping with ``name:`` and ``parameters:``; see `registry`). Without ``formulation:`` it is the published UAV4PE
formulation, whose rewards are the ``rewards:`` block; POMCP's settings are the ``solver:`` block.

Every problem (unknown key or section, wrong type, value out of range, missing key, a formulation or policy that
is unknown, fails to import or refuses its parameters) raises `ConfigError` whose one-line message names the file,
the line and the key. Command line::

    python -m uav4pe_mission_planner.config check FILE...     # one line per file, exit 1 if any is malformed
"""
from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import pathlib
import re
import sys
import typing
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import yaml
from uav4pe_environments.vocabulary import ACTION_KEYS

from uav4pe_environments import resources

from .uav4pe_model import Rewards

BELIEF_UPDATERS = ("particle", "exact")
USED_IN = ("simulation", "emulation", "real")
#: rollout policies: "random", "formulation" (the formulation's own, when it has one), the snake_case name of a
#: navigation command or the name of a formulation's action to take at every rollout step
ROLLOUT_POLICIES = ("random", "formulation") + ACTION_KEYS
DEFAULT_FORMULATION = "uav4pe"
DEFAULT_MAX_RUN_TIME_S = 720.0   # run_experiment.py's maxRunTime
DEFAULT_MAX_DEPTH = 20           # BasicPOMCP's max_depth (the paper's maxDepthTree)

# The documented range of every numeric setting (README, "Ranges"); the loader rejects anything outside them with
# a one-line error, so a configuration that passes `config check` can be planned with in bounded memory and time.
#: (tree_queries + 1) preallocated tree nodes of 8 * (1 + 2 |A| + |A| |O|) bytes: 288 B for UAV4PE, <= 288 MB
MAX_TREE_QUERIES = 1_000_000
MAX_TREE_DEPTH = 1_000
#: tree_queries * max_depth, the simulation steps of one decision when no solver.max_time_s bounds it: about 20 s
#: at the compiled planner's 1 million steps per second (README, "Speed")
MAX_STEPS_PER_DECISION = 20_000_000
MAX_N_STEPS = 100_000
MAX_RUN_TIME_S = 86_400.0        # one day of mission
MAX_PLANNING_TIME_S = 3_600.0    # solver.max_time_s per decision
MAX_PARTICLES = 1_000_000        # solver.particle_count
MAX_ABS_VALUE = 1e6              # rewards, legacy numbers, exploration_constant
MAX_TREE_LOG_CHILDREN = 1_000    # solver.tree_log_children (solver.tree_log_depth: at most MAX_TREE_DEPTH)
#: the preallocated tree of any formulation (more actions and observations than UAV4PE's take more per node)
MAX_TREE_BYTES = 1_000_000_000


class ConfigError(ValueError):
    """A configuration file is malformed; the message is one line naming file, line and key."""


def config_dir() -> pathlib.Path:
    """The package's config/ folder in its catkin share folder (the source package in devel, share/ installed)."""
    return resources.find("uav4pe_mission_planner", "config")


def shipped_config_paths() -> List[pathlib.Path]:
    """The shipped YAML configurations, sorted by name."""
    return sorted(config_dir().glob("conf*.yaml"), key=lambda p: _name_key(p.stem))


def _name_key(name: str):
    return tuple(int(part) if part.isdigit() else part for part in re.split(r"[.]", name.replace("conf", "")))


@dataclass(frozen=True)
class SolverConfig:
    """POMCP settings not in the paper's tables; defaults are BasicPOMCP's."""
    tree_queries: int = 1000
    exploration_constant: float = 1.0
    max_time_s: Optional[float] = None
    rollout_policy: str = "random"
    #: action (snake_case name) returned if planning fails; None re-raises the error
    default_action: Optional[str] = None
    belief: str = "particle"
    #: particle filter tries per update; None = tree_queries (BasicPOMCP's default updater)
    particle_count: Optional[int] = None
    #: the action POMCP returns: "value" (the root action of highest value, BasicPOMCP) or "visits" (most visited)
    final_action: str = "value"
    #: write each decision's search tree to the run log down to this many action levels (0: do not)
    tree_log_depth: int = 0
    #: in that tree, the most visited observation nodes kept under each action node
    tree_log_children: int = 10


@dataclass(frozen=True)
class FormulationSpec:
    """The configuration's ``formulation:``: a registered name and its parameters (checked, the plugin's type)."""
    name: str = DEFAULT_FORMULATION
    parameters: Any = None


@dataclass(frozen=True)
class MissionConfig:
    name: str
    #: the policy's registered name (pomcp, always_explore, qmdp or an installed plugin's)
    policy: str
    discount: float
    n_steps: int
    max_depth: int
    #: the published formulation's six rewards (None for other formulations, whose rewards are parameters)
    rewards: Optional[Rewards]
    max_run_time_s: List[float]
    solver: SolverConfig = SolverConfig()
    map_name: Optional[str] = None
    used_in: Tuple[str, ...] = ()
    #: original INI parameters the published formulation does not use (targetFoundReward, crashReward, ...)
    legacy: Dict[str, Any] = field(default_factory=dict)
    notes: str = ""
    source: str = ""
    formulation_spec: FormulationSpec = FormulationSpec()
    #: the policy's parameters (an instance of its plugin's parameter dataclass, or None)
    policy_parameters: Any = None

    @functools.cached_property
    def formulation(self):
        """The `formulation.Formulation` of this configuration (built once per configuration object)."""
        from .registry import formulation_plugin
        return formulation_plugin(self.formulation_spec.name).build(self.formulation_spec.parameters, self)

    def model(self):
        """The POMDP of this configuration's formulation."""
        return self.formulation.model

    def with_tree_log(self, depth: int) -> "MissionConfig":
        """The same configuration, writing each decision's search tree to the run log down to `depth`."""
        if isinstance(depth, bool) or not isinstance(depth, int) or depth < 0:
            raise ConfigError("%s: tree log depth must be an integer >= 0, got %r" % (self.source or self.name, depth))
        return dataclasses.replace(self, solver=dataclasses.replace(self.solver, tree_log_depth=depth))


# ---------------------------------------------------------------------------------------------- validation
class _Checker:
    """Typed reads from a mapping with errors naming file, line and key."""

    def __init__(self, path: str, lines: Dict[Tuple[str, ...], int]):
        self.path = path
        self.lines = lines

    def fail(self, key_path: Tuple[str, ...], message: str):
        key_path = tuple(key_path)
        line = next((self.lines[key_path[:n]] for n in range(len(key_path), 0, -1) if key_path[:n] in self.lines),
                    None)  # the key's line, else its closest parent's
        where = "%s:%d" % (self.path, line) if line else self.path
        raise ConfigError("%s: key '%s': %s" % (where, ".".join(key_path) or "<top>", message))

    def mapping(self, data, key_path, allowed, required=()):
        if not isinstance(data, dict):
            self.fail(key_path, "expected a mapping, got %s" % _describe(data))
        for key in data:
            if key not in allowed:
                self.fail(key_path + (str(key),), "unknown key (allowed: %s)" % ", ".join(allowed))
        for key in required:
            if key not in data:
                self.fail(key_path + (key,), "missing required key")
        return data

    def number(self, value, key_path, low=None, high=None, low_open=False, high_open=False):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key_path, "value %r is not a number" % (value,))
        value = float(value)
        if not math.isfinite(value):
            self.fail(key_path, "value %r is not finite" % (value,))
        if low is not None and (value < low or (low_open and value == low)):
            self.fail(key_path, "value %r is out of range %s" % (value, _range_text(low, high, low_open, high_open)))
        if high is not None and (value > high or (high_open and value == high)):
            self.fail(key_path, "value %r is out of range %s" % (value, _range_text(low, high, low_open, high_open)))
        return value

    def integer(self, value, key_path, low=None, high=None):
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key_path, "value %r is not an integer" % (value,))
        if low is not None and value < low:
            self.fail(key_path, "value %r must be >= %d" % (value, low))
        if high is not None and value > high:
            self.fail(key_path, "value %r is out of range [%d, %d]" % (value, low, high))
        return value

    def choice(self, value, key_path, choices):
        if not isinstance(value, str) or value not in choices:
            self.fail(key_path, "value %r is not one of %s" % (value, ", ".join(choices)))
        return value

    def string(self, value, key_path):
        if not isinstance(value, str):
            self.fail(key_path, "value %r is not a string" % (value,))
        return value


def _describe(value):
    return "%s %r" % (type(value).__name__, value) if not isinstance(value, dict) else "a mapping"


def _range_text(low, high, low_open, high_open):
    return "%s%s, %s%s" % ("(" if low_open else "[", "-inf" if low is None else "%g" % low,
                           "inf" if high is None else "%g" % high, ")" if high_open else "]")


_TOP_KEYS = ("name", "formulation", "policy", "discount", "n_steps", "max_depth", "max_run_time_s", "map", "used_in",
             "rewards", "solver", "legacy", "notes")
_REQUIRED_TOP = ("name", "policy", "discount", "n_steps", "max_depth", "max_run_time_s")
_PLUGIN_KEYS = ("name", "parameters")
_REWARD_KEYS = tuple(f.name for f in dataclasses.fields(Rewards))
_SOLVER_KEYS = tuple(f.name for f in dataclasses.fields(SolverConfig))


def _plugin_choice(check: _Checker, value, key: str, lookup):
    """(plugin, parameters data or None, key path of the parameters) of a ``formulation:``/``policy:`` entry: a
    registered name, or a mapping with ``name`` and optional ``parameters``."""
    from .registry import PluginError
    name_path = (key,)
    params, params_path = None, (key, "parameters")
    if isinstance(value, dict):
        check.mapping(value, (key,), _PLUGIN_KEYS, ("name",))
        name_path = (key, "name")
        value, params = value["name"], value.get("parameters")
    if not isinstance(value, str):
        check.fail(name_path, "value %r is not a name (a string, or a mapping with name and parameters)" % (value,))
    try:
        plugin = lookup(value)
    except PluginError as error:
        check.fail(name_path, str(error))
    return plugin, params, params_path


def parse_parameters(spec: type, data, check: _Checker, key_path: Tuple[str, ...]):
    """An instance of the dataclass `spec` from the mapping `data`: unknown and missing keys, and values that are
    not of the field's type (float, int, bool, str, Optional, List/Tuple of those, Dict of str to those), are
    errors naming the key and its line; a `registry.ParameterError` (or ValueError) from the dataclass's
    ``__post_init__`` too."""
    from .registry import ParameterError
    fields = [f for f in dataclasses.fields(spec) if f.init]
    names = tuple(f.name for f in fields)
    required = tuple(f.name for f in fields
                     if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING)
    check.mapping(data if data is not None else {}, key_path, names, required)
    hints = typing.get_type_hints(spec)
    values = {key: _typed_value(check, value, key_path + (key,), hints[key]) for key, value in (data or {}).items()}
    try:
        return spec(**values)
    except ParameterError as error:
        check.fail(key_path + (error.field,), error.message)
    except (ValueError, TypeError) as error:
        check.fail(key_path, str(error))


def _typed_value(check: _Checker, value, key_path, hint):
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is typing.Union:
        if value is None and type(None) in args:
            return None
        hint = next(a for a in args if a is not type(None))
        origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is float:
        return check.number(value, key_path)
    if hint is int:
        return check.integer(value, key_path)
    if hint is bool:
        if not isinstance(value, bool):
            check.fail(key_path, "value %r is not true/false" % (value,))
        return value
    if hint is str:
        return check.string(value, key_path)
    if origin in (list, tuple):
        if not isinstance(value, list):
            check.fail(key_path, "value %r is not a list" % (value,))
        items = [_typed_value(check, item, key_path, args[0]) for item in value]
        return items if origin is list else tuple(items)
    if origin is dict:
        if not isinstance(value, dict):
            check.fail(key_path, "expected a mapping, got %s" % _describe(value))
        return {str(k): _typed_value(check, v, key_path + (str(k),), args[1]) for k, v in value.items()}
    if hint is typing.Any:
        return value
    raise TypeError("parameter %s: unsupported annotation %r (use float, int, bool, str, Optional, List, Tuple, Dict)"
                    % (".".join(key_path), hint))


def _build(data: Dict[str, Any], check: _Checker) -> MissionConfig:
    from .registry import formulation_plugin, policy_plugin
    check.mapping(data, (), _TOP_KEYS, _REQUIRED_TOP)
    name = check.string(data["name"], ("name",))
    formulation, formulation_data, formulation_path = _plugin_choice(
        check, data.get("formulation", DEFAULT_FORMULATION), "formulation", formulation_plugin)
    if formulation.parse is not None:
        formulation_parameters = formulation.parse(formulation_data, check, formulation_path)
    elif formulation.parameters is not None:
        formulation_parameters = parse_parameters(formulation.parameters, formulation_data, check, formulation_path)
    elif formulation_data is not None:
        check.fail(formulation_path, "formulation %s takes no parameters" % formulation.name)
    else:
        formulation_parameters = None
    policy, policy_data, policy_path = _plugin_choice(check, data["policy"], "policy", policy_plugin)
    if policy.parameters is not None:
        policy_parameters = parse_parameters(policy.parameters, policy_data, check, policy_path)
    elif policy_data is not None:
        check.fail(policy_path, "policy %s takes no parameters%s" % (
            policy.name, " (its settings are the solver: block)" if policy.name == "pomcp" else ""))
    else:
        policy_parameters = None
    discount = check.number(data["discount"], ("discount",), 0.0, 1.0, low_open=True)
    n_steps = check.integer(data["n_steps"], ("n_steps",), 1, MAX_N_STEPS)
    max_depth = check.integer(data["max_depth"], ("max_depth",), 1, MAX_TREE_DEPTH)
    run_times = data["max_run_time_s"]
    if not isinstance(run_times, list):
        run_times = [run_times]
    if not run_times:
        check.fail(("max_run_time_s",), "empty list")
    max_run_time_s = [check.number(v, ("max_run_time_s",), 0.0, MAX_RUN_TIME_S, low_open=True) for v in run_times]
    if formulation.name == DEFAULT_FORMULATION:
        if "rewards" not in data:
            check.fail(("rewards",), "missing required key (the uav4pe formulation's six rewards)")
        rewards_data = check.mapping(data["rewards"], ("rewards",), _REWARD_KEYS, _REWARD_KEYS)
        rewards = Rewards(**{k: check.number(rewards_data[k], ("rewards", k), -MAX_ABS_VALUE, MAX_ABS_VALUE)
                             for k in _REWARD_KEYS})
    elif "rewards" in data:
        check.fail(("rewards",), "only the uav4pe formulation reads rewards: here; formulation %s takes its rewards "
                                 "under formulation.parameters" % formulation.name)
    else:
        rewards = None
    solver_data = check.mapping(data.get("solver") or {}, ("solver",), _SOLVER_KEYS)
    solver_values = {}
    for key, value in solver_data.items():
        kp = ("solver", key)
        if key == "tree_queries":
            solver_values[key] = check.integer(value, kp, 1, MAX_TREE_QUERIES)
        elif key == "exploration_constant":
            solver_values[key] = check.number(value, kp, 0.0, MAX_ABS_VALUE)
        elif key == "max_time_s":
            solver_values[key] = None if value is None else check.number(value, kp, 0.0, MAX_PLANNING_TIME_S,
                                                                         low_open=True)
        elif key == "rollout_policy":
            solver_values[key] = value  # checked against the formulation's actions below
        elif key == "default_action":
            solver_values[key] = value
        elif key == "belief":
            solver_values[key] = check.choice(value, kp, BELIEF_UPDATERS)
        elif key == "particle_count":
            solver_values[key] = None if value is None else check.integer(value, kp, 1, MAX_PARTICLES)
        elif key == "final_action":
            solver_values[key] = check.choice(value, kp, ("value", "visits"))
        elif key == "tree_log_depth":
            solver_values[key] = check.integer(value, kp, 0, MAX_TREE_DEPTH)
        elif key == "tree_log_children":
            solver_values[key] = check.integer(value, kp, 1, MAX_TREE_LOG_CHILDREN)
    steps = solver_values.get("tree_queries", SolverConfig.tree_queries) * max_depth
    if solver_values.get("max_time_s") is None and steps > MAX_STEPS_PER_DECISION:
        check.fail(("solver", "tree_queries"), "tree_queries x max_depth = %d simulation steps per decision is more "
                   "than %d (about 20 s each); lower one of them or set solver.max_time_s"
                   % (steps, MAX_STEPS_PER_DECISION))
    map_name = data.get("map")
    if map_name is not None:
        check.string(map_name, ("map",))
    used_in = data.get("used_in") or []
    if not isinstance(used_in, list):
        check.fail(("used_in",), "value %r is not a list" % (used_in,))
    used_in = tuple(check.choice(v, ("used_in",), USED_IN) for v in used_in)
    legacy = data.get("legacy") or {}
    check.mapping(legacy, ("legacy",), tuple(_INI_LEGACY_KEYS))
    for key, value in legacy.items():
        _check_legacy(check, ("legacy", key), key, value)
    notes = data.get("notes") or ""
    check.string(notes, ("notes",))
    config = MissionConfig(name=name, policy=policy.name, discount=discount, n_steps=n_steps, max_depth=max_depth,
                           rewards=rewards, max_run_time_s=max_run_time_s, solver=SolverConfig(**solver_values),
                           map_name=map_name, used_in=used_in, legacy=dict(legacy), notes=notes.strip(),
                           source=check.path, formulation_spec=FormulationSpec(formulation.name, formulation_parameters),
                           policy_parameters=policy_parameters)
    from .formulation import FormulationError
    from .pomdp import ModelError
    try:
        built = config.formulation
    except (FormulationError, ModelError, ValueError) as error:
        check.fail(("formulation",) if "formulation" in data else (), "formulation %s: %s" % (formulation.name, error))
    model = built.model
    tree_bytes = ((solver_values.get("tree_queries", SolverConfig.tree_queries) + 1)
                  * 8 * (1 + 2 * model.n_actions + model.n_actions * model.n_observations))
    if tree_bytes > MAX_TREE_BYTES:
        check.fail(("solver", "tree_queries"), "the search tree of formulation %s (%d actions x %d observations) "
                   "would take %.1f GB, more than %.1f GB; lower tree_queries"
                   % (formulation.name, model.n_actions, model.n_observations, tree_bytes / 1e9,
                      MAX_TREE_BYTES / 1e9))
    action_keys = tuple(ACTION_KEYS) + tuple(n for n in built.model.action_names if n not in ACTION_KEYS)
    rollouts = ("random",) + (("formulation",) if built.rollout_policy() is not None else ()) + action_keys
    for key, choices in (("rollout_policy", rollouts), ("default_action", action_keys)):
        value = solver_values.get(key)
        if value is not None:
            check.choice(value, ("solver", key), choices)
    return config


def resolve_action(formulation, name: str) -> int:
    """The formulation's action for a ``solver:`` action name: one of its own action names, or the snake_case name
    of a navigation command (the first action sending that command)."""
    if name in formulation.model.action_names:
        return formulation.model.action_names.index(name)
    action = formulation.action_for_command(ACTION_KEYS.index(name)) if name in ACTION_KEYS else None
    if action is None:
        raise ConfigError("formulation %s has no action %r" % (formulation.name, name))
    return action


# ---------------------------------------------------------------------------------------------- YAML
def _yaml_lines(node, prefix=(), lines=None, path=""):
    """Map each key path of a YAML mapping tree to its 1-based line; reject duplicate keys."""
    if lines is None:
        lines = {}
    if isinstance(node, yaml.MappingNode):
        seen = set()
        for key_node, value_node in node.value:
            key = str(key_node.value)
            if key in seen:
                raise ConfigError("%s:%d: key '%s': duplicate key"
                                  % (path, key_node.start_mark.line + 1, ".".join(prefix + (key,))))
            seen.add(key)
            lines[prefix + (key,)] = key_node.start_mark.line + 1
            _yaml_lines(value_node, prefix + (key,), lines, path)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):  # list items are key "[i]" (the formulation tables' rules)
            lines[prefix + ("[%d]" % index,)] = item.start_mark.line + 1
            _yaml_lines(item, prefix + ("[%d]" % index,), lines, path)
    return lines


def _read_text(path: pathlib.Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ConfigError("%s: cannot read the file: %s" % (path, error)) from None


def _load_yaml(path: pathlib.Path) -> MissionConfig:
    text = _read_text(path)
    try:
        loader = yaml.SafeLoader(text)
        try:
            node = loader.get_single_node()
            lines = _yaml_lines(node, path=str(path)) if node is not None else {}
            data = loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = "%s:%d" % (path, mark.line + 1) if mark else str(path)
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise ConfigError("%s: YAML syntax error: %s" % (where, problem)) from None
    if data is None:
        raise ConfigError("%s: the file is empty" % path)
    return _build(data, _Checker(str(path), lines))


# ---------------------------------------------------------------------------------------------- INI
_INI_REWARDS = {"inspectingReward": "inspecting", "exploringReward": "exploring", "landedReward": "landed",
                "landingReward": "landing", "hoveringReward": "hovering",
                "illegalMovePenalty": "illegal_move_penalty"}
#: keys of the original files that the published formulation does not use, kept in MissionConfig.legacy
_INI_LEGACY_KEYS = {"targetFoundReward": "number", "crashReward": "number", "exitReward": "number",
                    "toleranceIntegrity": "number", "toleranceConsistency": "number",
                    "minIntegrityStartFly": "number", "minSafeIntegrity": "number", "minSafeConsistency": "number",
                    "useStateIndex": "bool", "savePolicy": "bool", "nRuns": "int", "pathLog": "str"}
#: optional planner keys an INI file may set (the paper's names)
_INI_PLANNER_KEYS = ("maxDepthTree", "treeQueries", "explorationConstant", "maxRunTime")
_PROBLEM_KEYS = ("map",) + tuple(_INI_REWARDS) + ("targetFoundReward", "crashReward", "exitReward",
                                                   "toleranceIntegrity", "toleranceConsistency",
                                                   "minIntegrityStartFly", "minSafeIntegrity", "minSafeConsistency")
_LAYOUTS = {
    "A": {"pomcp": ("useStateIndex",) + _INI_PLANNER_KEYS, "problem": ("discountFactor",) + _PROBLEM_KEYS,
          "heuristics": (), "simulation": ("savePolicy", "nSteps", "nRuns")},
    "B": {"conf": (), "experiment": ("maxSteps", "savePolicy", "pathLog", "nRuns"), "code": (),
          "solver": ("discountFactor",) + _INI_PLANNER_KEYS, "problem": _PROBLEM_KEYS, "heuristics": ()},
}


def _check_legacy(check: _Checker, key_path, key, value):
    kind = _INI_LEGACY_KEYS[key]
    if kind == "number":
        check.number(value, key_path, -MAX_ABS_VALUE, MAX_ABS_VALUE)
    elif kind == "int":
        check.integer(value, key_path, 0, MAX_N_STEPS)
    elif kind == "bool" and not isinstance(value, bool):
        check.fail(key_path, "value %r is not true/false" % (value,))
    elif kind == "str":
        check.string(value, key_path)


def _parse_ini_value(text: str):
    lowered = text.lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _read_ini(path: pathlib.Path):
    """Sections -> {key: (value, line)}; '#' and ';' start comments (also after a value)."""
    sections: Dict[str, Dict[str, Tuple[Any, int]]] = {}
    current = None
    for number, raw in enumerate(_read_text(path).splitlines(), start=1):
        line = re.split(r"\s[#;]|^[#;]", raw, maxsplit=1)[0].strip()
        if not line:
            continue
        match = re.fullmatch(r"\[([^\]]+)\]", line)
        if match:
            current = match.group(1).strip()
            if current in sections:
                raise ConfigError("%s:%d: section [%s]: duplicate section" % (path, number, current))
            sections[current] = {}
            continue
        if "=" not in line:
            raise ConfigError("%s:%d: expected 'key = value' or '[section]', got %r" % (path, number, raw.strip()))
        if current is None:
            raise ConfigError("%s:%d: key outside any [section]" % (path, number))
        key, value = (part.strip() for part in line.split("=", 1))
        if key in sections[current]:
            raise ConfigError("%s:%d: key '%s.%s': duplicate key" % (path, number, current, key))
        sections[current][key] = (_parse_ini_value(value), number)
    return sections


def _load_ini(path: pathlib.Path) -> MissionConfig:
    sections = _read_ini(path)
    if "solver" in sections or "experiment" in sections:
        layout = "B"
    elif "simulation" in sections or "pomcp" in sections:
        layout = "A"
    else:
        raise ConfigError("%s: not a UAV4PE INI file: found sections %s, expected layout A ([pomcp], [problem], "
                          "[simulation]) or layout B ([experiment], [solver], [problem])"
                          % (path, ", ".join("[%s]" % s for s in sections) or "none"))
    allowed = _LAYOUTS[layout]
    values: Dict[str, Tuple[Any, int]] = {}
    lines: Dict[Tuple[str, ...], int] = {}
    for section, entries in sections.items():
        if section not in allowed:
            first_line = min((line for _v, line in entries.values()), default=0)
            raise ConfigError("%s%s: section [%s]: unknown section for layout %s (allowed: %s)"
                              % (path, ":%d" % first_line if first_line else "", section, layout,
                                 ", ".join(allowed)))
        for key, (value, line) in entries.items():
            if key not in allowed[section]:
                raise ConfigError("%s:%d: key '%s.%s': unknown key for layout %s (allowed in [%s]: %s)"
                                  % (path, line, section, key, layout, section,
                                     ", ".join(allowed[section]) or "none"))
            values[key] = (value, line)
            lines[(key,)] = line
    check = _Checker(str(path), lines)
    steps_key = "nSteps" if layout == "A" else "maxSteps"
    for key in ("discountFactor", steps_key) + tuple(_INI_REWARDS):
        if key not in values:
            check.fail((key,), "missing required key (layout %s)" % layout)
    defaults = _shipped_defaults(path.stem)
    data: Dict[str, Any] = {
        "name": path.stem,
        "policy": defaults.get("policy", "pomcp"),
        "discount": values["discountFactor"][0],
        "n_steps": values[steps_key][0],
        "max_depth": defaults.get("max_depth", DEFAULT_MAX_DEPTH),
        "max_run_time_s": defaults.get("max_run_time_s", [DEFAULT_MAX_RUN_TIME_S]),
        "used_in": list(defaults.get("used_in", ())),
        "rewards": {field_name: values[key][0] for key, field_name in _INI_REWARDS.items()},
        "solver": dict(defaults.get("solver", {})),
        "legacy": {key: values[key][0] for key in _INI_LEGACY_KEYS if key in values},
        "notes": "read from the original INI file (layout %s)" % layout,
    }
    if "map" in values:
        data["map"] = str(values["map"][0])
    # keep the INI key names in error messages
    remap = {("discount",): "discountFactor", ("n_steps",): steps_key, ("max_depth",): "maxDepthTree",
             ("max_run_time_s",): "maxRunTime", ("map",): "map"}
    remap.update({("rewards", f): k for k, f in _INI_REWARDS.items()})
    remap.update({("legacy", k): k for k in _INI_LEGACY_KEYS})
    remap.update({("solver", "tree_queries"): "treeQueries", ("solver", "exploration_constant"): "explorationConstant"})
    for key in _INI_PLANNER_KEYS:
        if key in values:
            value = values[key][0]
            if key == "maxDepthTree":
                data["max_depth"] = value
            elif key == "treeQueries":
                data["solver"]["tree_queries"] = value
            elif key == "explorationConstant":
                data["solver"]["exploration_constant"] = value
            elif key == "maxRunTime":
                data["max_run_time_s"] = value
    return _build(data, _IniChecker(str(path), lines, remap))


class _IniChecker(_Checker):
    """Reports INI key names (discountFactor, nSteps, ...) and their lines instead of the YAML key paths."""

    def __init__(self, path, lines, remap):
        super().__init__(path, lines)
        self.remap = remap

    def fail(self, key_path, message):
        ini_key = self.remap.get(tuple(key_path), ".".join(key_path))
        line = self.lines.get((ini_key,))
        where = "%s:%d" % (self.path, line) if line else self.path
        raise ConfigError("%s: key '%s': %s" % (where, ini_key, message))


def _shipped_defaults(name: str) -> Dict[str, Any]:
    """Fields an INI file lacks, taken from the shipped YAML of the same name (the paper's tables)."""
    yaml_path = config_dir() / ("%s.yaml" % name)
    if not yaml_path.is_file():
        return {}
    shipped = _load_yaml(yaml_path)
    solver = {f.name: getattr(shipped.solver, f.name) for f in dataclasses.fields(SolverConfig)
              if getattr(shipped.solver, f.name) != f.default}
    return {"policy": shipped.policy, "max_depth": shipped.max_depth, "max_run_time_s": shipped.max_run_time_s,
            "used_in": shipped.used_in, "solver": solver}


# ---------------------------------------------------------------------------------------------- entry points
_SUFFIXES = (".yaml", ".yml", ".cfg", ".ini")


def load_config(path) -> MissionConfig:
    """Load and validate a YAML or INI configuration; a bare name like 'conf7.1' means the shipped YAML."""
    path = pathlib.Path(path)
    if not path.exists() and path.parent == pathlib.Path(".") and path.suffix.lower() not in _SUFFIXES:
        path = config_dir() / ("%s.yaml" % path.name)
    if not path.is_file():
        raise ConfigError("%s: no such configuration file" % path)
    suffix = path.suffix.lower()
    if suffix in (".yaml", ".yml"):
        return _load_yaml(path)
    if suffix in (".cfg", ".ini"):
        return _load_ini(path)
    raise ConfigError("%s: unknown configuration format '%s' (expected .yaml, .yml, .cfg or .ini)"
                      % (path, path.suffix))


def _summary(config: MissionConfig) -> str:
    r = config.rewards
    if r is not None:
        model_text = ("rewards=(insp %g, expl %g, landed %g, landing %g, hover %g, illegal %g)"
                      % (r.inspecting, r.exploring, r.landed, r.landing, r.hovering, r.illegal_move_penalty))
    else:
        m = config.model()
        model_text = ("formulation=%s (%d states, %d actions, %d observations)"
                      % (config.formulation_spec.name, m.n_states, m.n_actions, m.n_observations))
    return ("%s: policy=%s discount=%g n_steps=%d max_depth=%d max_run_time_s=%s %s tree_queries=%d"
            % (config.name, config.policy, config.discount, config.n_steps, config.max_depth,
               "/".join("%g" % t for t in config.max_run_time_s), model_text, config.solver.tree_queries))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m uav4pe_mission_planner.config",
                                     description="Check UAV4PE mission configuration files (YAML or INI).")
    sub = parser.add_subparsers(dest="command", required=True)
    check_parser = sub.add_parser("check", help="load and validate files; exit 1 if any is malformed")
    check_parser.add_argument("files", nargs="+")
    args = parser.parse_args(argv)
    from .pomdp import ModelError
    failed = 0
    for name in args.files:
        try:
            config = load_config(name)
            config.formulation.check()
        except (ConfigError, ModelError) as error:
            print("error: %s" % error, file=sys.stderr)
            failed += 1
            continue
        print("ok %s" % _summary(config))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
