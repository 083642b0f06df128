"""The ``tabular`` formulation: a POMDP written entirely in the YAML configuration, run on the compiled POMCP.

    formulation:
      name: tabular
      parameters:
        states: [Landed, Hovering, Exploring, Inspecting, Landing]
        actions: [StayOnGround, Hover, Explore, Inspect, Land]
        observations: [Landed, Hovering, Exploring, Inspecting, Landing]
        T:                        # per action (as the paper prints Table 2): the same next-state row in every state
          Explore: [0.01, 0.05, 0.90, 0.01, 0.03]
          ...
        Z:                        # per action (Table 1), or per action and next state: {Explore: {Landed: [...]}}
          Explore: [0.01, 0.05, 0.90, 0.01, 0.03]
          ...
        R:                        # per state and action, or per action ({Explore: 50, ...}: the same in every state)
          Landed: {StayOnGround: -10, Hover: -2, Explore: -2, Inspect: -2, Land: -15}
          ...
        b0: Landed                # a state name (certain), a list, or {name: probability}
        terminal: []              # optional: names of terminal states
        commands: {...}           # optional when the actions are named as the navigation's commands
        flight_states: {...}      # optional: the flight state of each state (default: states named as them)
        observe: flight_state     # or a list of rules (below)

A probability row is a list in the order of the names or a mapping {name: probability} (names left out are 0);
``T`` may also be given per state and action (``{Landed: {Explore: [...]}}``). ``commands`` maps each action to a
navigation command (stay_on_ground, hover, explore, inspect, land); ``flight_states`` each state to a flight state
(landed, hovering, exploring, inspecting, landing). ``observe`` turns what the navigation reports into an
observation: ``flight_state`` (the observations are named as the five flight states) or rules tried in order, the
first whose every condition holds giving the observation; the last rule has no ``when`` (the default)::

    observe:
      - {observation: low_battery, when: {battery_below: 0.3}}
      - {observation: grounded, when: {flight_state: [Landed, Landing]}}
      - {observation: flying}

Conditions: ``flight_state`` (a name or a list), ``battery_below`` / ``battery_at_least``, ``explored_below`` /
``explored_at_least`` (fractions), ``target_found`` (true/false), ``surface`` (safe, unknown, dangerous),
``time_below`` / ``time_at_least`` (mission seconds). Every problem (a name that is not declared, a row that does
not sum to 1, a missing row, a rule that cannot match) is an error naming the file, the line and the key.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np
from uav4pe_environments.vocabulary import ACTION_KEYS, ACTION_NAMES, FLIGHT_STATE_NAMES, Surface

from .formulation import Formulation, NavigationReport
from .pomdp import PROBABILITY_TOLERANCE, TabularPOMDP
from .registry import FormulationPlugin

_KEYS = ("states", "actions", "observations", "T", "Z", "R", "b0", "terminal", "commands", "flight_states",
         "observe")
_REQUIRED = ("states", "actions", "observations", "T", "Z", "R", "b0")
_FLIGHT_KEYS = tuple(name.lower() for name in FLIGHT_STATE_NAMES)
_SURFACES = {"safe": int(Surface.SAFE), "unknown": int(Surface.UNKNOWN), "dangerous": int(Surface.DANGEROUS)}
_CONDITIONS = ("flight_state", "battery_below", "battery_at_least", "explored_below", "explored_at_least",
               "target_found", "surface", "time_below", "time_at_least")
_REPORT_FIELD = {"battery_below": "battery_fraction", "battery_at_least": "battery_fraction",
                 "explored_below": "explored_fraction", "explored_at_least": "explored_fraction",
                 "time_below": "mission_time_s", "time_at_least": "mission_time_s", "target_found": "target_found",
                 "surface": "surface_type"}


@dataclass(frozen=True)
class Rule:
    """One ``observe`` rule: the observation, and the conditions on the navigation report (all must hold)."""
    observation: int
    flight_states: Optional[Tuple[int, ...]] = None
    bounds: Tuple[Tuple[str, str, float], ...] = ()      # (report field, "below" | "at_least", value)
    target_found: Optional[bool] = None
    surface: Optional[int] = None

    def matches(self, report: NavigationReport, formulation: str) -> bool:
        if self.flight_states is not None and int(report.flight_state) not in self.flight_states:
            return False
        for field, kind, value in self.bounds:
            measured = report.require(field, formulation)
            if (measured >= value) if kind == "below" else (measured < value):
                return False
        if self.target_found is not None and bool(report.require("target_found", formulation)) != self.target_found:
            return False
        if self.surface is not None and int(report.require("surface_type", formulation)) != self.surface:
            return False
        return True


@dataclass(frozen=True)
class TabularParameters:
    """The checked tables and mappings of a ``tabular`` formulation."""
    states: Tuple[str, ...]
    actions: Tuple[str, ...]
    observations: Tuple[str, ...]
    T: np.ndarray
    Z: np.ndarray
    R: np.ndarray
    b0: np.ndarray
    terminal: np.ndarray
    commands: Tuple[int, ...]
    flight_states: Optional[Tuple[int, ...]]
    rules: Optional[Tuple[Rule, ...]]      # None: the observation is the flight state


class TabularFormulation(Formulation):
    """A formulation whose tables come from the configuration (module docstring)."""

    def __init__(self, name: str, parameters: TabularParameters, discount: float, source: str = ""):
        self.parameters = parameters
        model = TabularPOMDP(name=name, state_names=parameters.states, action_names=parameters.actions,
                             observation_names=parameters.observations, T=parameters.T, Z=parameters.Z,
                             R=parameters.R, b0=parameters.b0, discount=discount, terminal=parameters.terminal)
        super().__init__("tabular", model, commands=parameters.commands,
                         state_flight_states=parameters.flight_states, source=source)
        if parameters.rules is None:
            index = {n: i for i, n in enumerate(parameters.observations)}
            self._by_flight_state = [index[n] for n in FLIGHT_STATE_NAMES]

    def observation(self, report: NavigationReport) -> int:
        rules = self.parameters.rules
        if rules is None:
            return self._by_flight_state[int(report.flight_state)]
        for rule in rules:
            if rule.matches(report, self.name):
                return rule.observation
        raise AssertionError("the last observe rule matches every report")  # checked when the file was read


# ------------------------------------------------------------------------------------------------ parsing
def parse(data, check, key_path: Tuple[str, ...]) -> TabularParameters:
    """The ``parameters`` of a tabular formulation, checked (errors name the file, line and key)."""
    check.mapping(data, key_path, _KEYS, _REQUIRED)
    names = {key: _names(check, data[key], key_path + (key,)) for key in ("states", "actions", "observations")}
    states, actions, observations = names["states"], names["actions"], names["observations"]
    n_s, n_a, n_o = len(states), len(actions), len(observations)
    T = np.zeros((n_s, n_a, n_s))
    t_data = check.mapping(data["T"], key_path + ("T",), tuple(actions) + tuple(states))
    if t_data and all(_rows(v) for v in t_data.values()):  # per state: {state: {action: row}}
        check.mapping(t_data, key_path + ("T",), states, states)
        for s, s_name in enumerate(states):
            row_path = key_path + ("T", s_name)
            per_action = check.mapping(t_data[s_name], row_path, actions, actions)
            for a, a_name in enumerate(actions):
                T[s, a] = _row(check, per_action[a_name], row_path + (a_name,), states)
    else:
        check.mapping(t_data, key_path + ("T",), actions, actions)
        for a, a_name in enumerate(actions):
            T[:, a] = _row(check, t_data[a_name], key_path + ("T", a_name), states)
    Z = np.zeros((n_a, n_s, n_o))
    z_data = check.mapping(data["Z"], key_path + ("Z",), actions, actions)
    for a, a_name in enumerate(actions):
        entry, row_path = z_data[a_name], key_path + ("Z", a_name)
        if _rows(entry):  # per action and next state: {action: {next state: row}}
            per_state = check.mapping(entry, row_path, states, states)
            for s, s_name in enumerate(states):
                Z[a, s] = _row(check, per_state[s_name], row_path + (s_name,), observations)
        else:
            Z[a, :] = _row(check, entry, row_path, observations)
    R = _rewards(check, data["R"], key_path + ("R",), states, actions)
    b0 = _b0(check, data["b0"], key_path + ("b0",), states)
    terminal = np.zeros(n_s, dtype=bool)
    for name in _names(check, data.get("terminal") or [], key_path + ("terminal",), allow_empty=True):
        terminal[_index(check, name, states, key_path + ("terminal",), "state")] = True
    commands = _mapping_to_vocabulary(check, data.get("commands"), key_path + ("commands",), actions, ACTION_NAMES,
                                      ACTION_KEYS, "commands", required=True)
    flight_states = _mapping_to_vocabulary(check, data.get("flight_states"), key_path + ("flight_states",), states,
                                           FLIGHT_STATE_NAMES, _FLIGHT_KEYS, "flight_states", required=False)
    rules = _rules(check, data.get("observe", "flight_state"), key_path + ("observe",), observations)
    return TabularParameters(states, actions, observations, T, Z, R, b0, terminal, commands, flight_states, rules)


def _rows(value) -> bool:
    """A mapping of rows ({name: row}) rather than one row ({name: probability} or a list)."""
    return isinstance(value, dict) and bool(value) and all(isinstance(v, (dict, list)) for v in value.values())


def _names(check, value, key_path, allow_empty=False) -> Tuple[str, ...]:
    if not isinstance(value, list) or (not value and not allow_empty):
        check.fail(key_path, "expected a list of names, got %r" % (value,))
    out = tuple(check.string(v, key_path) for v in value)
    duplicates = sorted({n for n in out if out.count(n) > 1})
    if duplicates:
        check.fail(key_path, "duplicate name(s) %s" % ", ".join(duplicates))
    return out


def _index(check, name, names: Sequence[str], key_path, kind: str) -> int:
    if not isinstance(name, str) or name not in names:
        check.fail(key_path, "%r is not one of the %ss (%s)" % (name, kind, ", ".join(names)))
    return list(names).index(name)


def _row(check, value, key_path, names: Sequence[str]) -> np.ndarray:
    """A probability row over `names`: a list in their order or a mapping name -> probability."""
    row = np.zeros(len(names))
    if isinstance(value, dict):
        check.mapping(value, key_path, tuple(names))
        for name, p in value.items():
            row[list(names).index(name)] = check.number(p, key_path + (str(name),), 0.0, 1.0)
    elif isinstance(value, list):
        if len(value) != len(names):
            check.fail(key_path, "row has %d entries, expected %d (%s)" % (len(value), len(names), ", ".join(names)))
        row[:] = [check.number(p, key_path, 0.0, 1.0) for p in value]
    else:
        check.fail(key_path, "expected a probability row (a list or a mapping of names), got %r" % (value,))
    total = row.sum()
    if abs(total - 1.0) > PROBABILITY_TOLERANCE:
        check.fail(key_path, "row sums to %.12g, not 1 (tolerance %g)" % (total, PROBABILITY_TOLERANCE))
    return row


def _rewards(check, value, key_path, states, actions) -> np.ndarray:
    R = np.zeros((len(states), len(actions)))
    data = check.mapping(value, key_path, tuple(states) + tuple(actions))
    if data and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in data.values()):
        check.mapping(data, key_path, actions, actions)
        for a, a_name in enumerate(actions):
            R[:, a] = check.number(data[a_name], key_path + (a_name,))
        return R
    check.mapping(data, key_path, states, states)
    for s, s_name in enumerate(states):
        entry, row_path = data[s_name], key_path + (s_name,)
        if isinstance(entry, list):
            if len(entry) != len(actions):
                check.fail(row_path, "has %d rewards, expected one per action (%s)" % (len(entry), ", ".join(actions)))
            R[s] = [check.number(v, row_path) for v in entry]
        else:
            per_action = check.mapping(entry, row_path, actions, actions)
            R[s] = [check.number(per_action[a], row_path + (a,)) for a in actions]
    return R


def _b0(check, value, key_path, states) -> np.ndarray:
    if isinstance(value, str):
        b0 = np.zeros(len(states))
        b0[_index(check, value, states, key_path, "state")] = 1.0
        return b0
    return _row(check, value, key_path, states)


def _mapping_to_vocabulary(check, value, key_path, names, vocabulary_names, vocabulary_keys, label, required):
    """Each declared name's index in the navigation's vocabulary: from `value` ({name: key}) or, without it, by
    name (the declared names are the vocabulary's names)."""
    if value is None:
        if all(n in vocabulary_names for n in names):
            return tuple(list(vocabulary_names).index(n) for n in names)
        if required:
            check.fail(key_path, "missing: the names (%s) are not the navigation's (%s); map each to one of %s"
                       % (", ".join(names), ", ".join(vocabulary_names), ", ".join(vocabulary_keys)))
        return None
    data = check.mapping(value, key_path, tuple(names), tuple(names))
    out = []
    for name in names:
        key = data[name]
        key = key.lower() if isinstance(key, str) and key in vocabulary_names else key
        if key not in vocabulary_keys:
            check.fail(key_path + (name,), "value %r is not one of %s" % (key, ", ".join(vocabulary_keys)))
        out.append(list(vocabulary_keys).index(key))
    return tuple(out)


def _rules(check, value, key_path, observations) -> Optional[Tuple[Rule, ...]]:
    if value == "flight_state":
        if sorted(observations) != sorted(FLIGHT_STATE_NAMES):
            check.fail(key_path, "flight_state needs the observations to be the five flight states (%s), got %s"
                       % (", ".join(FLIGHT_STATE_NAMES), ", ".join(observations)))
        return None
    if not isinstance(value, list) or not value:
        check.fail(key_path, "expected flight_state or a list of rules ({observation: NAME, when: {...}})")
    rules: List[Rule] = []
    for number, entry in enumerate(value, start=1):
        rule_path = key_path + ("[%d]" % (number - 1),)
        check.mapping(entry, rule_path, ("observation", "when"), ("observation",))
        observation = _index(check, entry["observation"], observations, rule_path, "observation")
        when = entry.get("when")
        if when is None:
            if number != len(value):
                check.fail(rule_path, "only the last rule may have no when: (the rules after it could never match)")
            rules.append(Rule(observation))
            continue
        when_path = rule_path + ("when",)
        conditions = check.mapping(when, when_path, _CONDITIONS)
        if not conditions:
            check.fail(when_path, "when: is empty (leave it out for the default rule)")
        flight, bounds, target, surface = None, [], None, None
        for key, condition in conditions.items():
            cpath = when_path + (key,)
            if key == "flight_state":
                listed = condition if isinstance(condition, list) else [condition]
                flight = tuple(_index(check, n, FLIGHT_STATE_NAMES, cpath, "flight state") for n in listed)
            elif key == "target_found":
                if not isinstance(condition, bool):
                    check.fail(cpath, "value %r is not true/false" % (condition,))
                target = condition
            elif key == "surface":
                if condition not in _SURFACES:
                    check.fail(cpath, "value %r is not one of %s" % (condition, ", ".join(_SURFACES)))
                surface = _SURFACES[condition]
            else:
                high = None if key.startswith("time") else 1.0
                bounds.append((_REPORT_FIELD[key], "below" if key.endswith("below") else "at_least",
                               check.number(condition, cpath, 0.0, high)))
        rules.append(Rule(observation, flight, tuple(bounds), target, surface))
    if rules[-1].flight_states is not None or rules[-1].bounds or rules[-1].target_found is not None \
            or rules[-1].surface is not None:
        check.fail(key_path, "the last rule must have no when: (the observation when no other rule matches)")
    return tuple(rules)


def _build(parameters: TabularParameters, config) -> TabularFormulation:
    return TabularFormulation(config.name, parameters, config.discount, source=config.source)


FORMULATION_PLUGIN = FormulationPlugin(name="tabular", build=_build, parse=parse,
                                       description="T, Z, R and b0 written in the configuration file")
