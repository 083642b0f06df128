"""The registries of formulations and policies, built in and from other packages' entry points.

A configuration names a formulation (``formulation:``, default ``uav4pe``) and a policy (``policy:``); both are
looked up here. Built in:

* formulations ``uav4pe`` (the published one, `uav4pe_model`), ``tabular`` (tables in the YAML file,
  `tabular`), ``uav4pe-energy`` (energy- and target-aware, partially observable, `energy`);
* policies ``always_explore``, ``pomcp`` (`policy`) and ``qmdp`` (`qmdp`).

Another package adds its own without editing this workspace: it exposes a `FormulationPlugin` or `PolicyPlugin`
object and declares it under the entry-point group ``uav4pe.formulations`` or ``uav4pe.policies``, the entry
point's name being the plugin's name::

    [project.entry-points."uav4pe.formulations"]
    my-formulation = "my_package.formulation:PLUGIN"

Parameters: a plugin names a dataclass; the configuration's ``parameters:`` mapping is checked against its fields
(unknown or missing keys, types) like every other key, and the dataclass's ``__post_init__`` may raise
`ParameterError` (field, message) for a bad value. A built-in name always means the built-in (an entry point of
that name is never loaded); two installed plugins with one name, a plugin that fails to import or an entry point that is not a plugin object give a
`PluginError` naming the entry point and its distribution.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from importlib import metadata
from typing import Any, Callable, Dict, List, Optional

FORMULATION_GROUP = "uav4pe.formulations"
POLICY_GROUP = "uav4pe.policies"

_BUILTIN_FORMULATIONS = {
    "uav4pe": "uav4pe_mission_planner.uav4pe_model:FORMULATION_PLUGIN",
    "tabular": "uav4pe_mission_planner.tabular:FORMULATION_PLUGIN",
    "uav4pe-energy": "uav4pe_mission_planner.energy:FORMULATION_PLUGIN",
}
_BUILTIN_POLICIES = {
    "always_explore": "uav4pe_mission_planner.policy:ALWAYS_EXPLORE_PLUGIN",
    "pomcp": "uav4pe_mission_planner.policy:POMCP_PLUGIN",
    "qmdp": "uav4pe_mission_planner.qmdp:QMDP_PLUGIN",
}


class PluginError(ValueError):
    """A formulation or policy cannot be found or loaded (one line naming it and the problem)."""


class ParameterError(ValueError):
    """A parameter value a plugin refuses; `field` is its key below ``parameters:``."""

    def __init__(self, field: str, message: str):
        super().__init__("%s: %s" % (field, message))
        self.field = field
        self.message = message


@dataclass(frozen=True)
class FormulationPlugin:
    """A formulation for the registry.

    ``build(parameters, config) -> formulation.Formulation``: `parameters` is an instance of the `parameters`
    dataclass (None when the plugin has none), `config` the `config.MissionConfig` (name, discount, source file).
    `parse`, when given, replaces the dataclass check: ``parse(data, check, key_path) -> parameters`` with the
    loader's checker (for parameters that are not a flat record, like the tabular formulation's tables)."""
    name: str
    build: Callable[..., Any]
    parameters: Optional[type] = None
    parse: Optional[Callable[..., Any]] = None
    description: str = ""


@dataclass(frozen=True)
class PolicyPlugin:
    """A policy for the registry.

    ``build(formulation, parameters, config, seed, clock) -> policy`` where the policy has ``reset()``,
    ``act() -> (navigation command, info)`` and ``observe(command, flight_state)`` (and, to see everything the
    navigation reports, ``observe_report(command, report)``); `policy.FormulationPolicy` does the bookkeeping."""
    name: str
    build: Callable[..., Any]
    parameters: Optional[type] = None
    description: str = ""


def _load_object(path: str):
    module_name, _, attribute = path.partition(":")
    return getattr(importlib.import_module(module_name), attribute)


def _entry_points(group: str) -> Dict[str, List[metadata.EntryPoint]]:
    found: Dict[str, List[metadata.EntryPoint]] = {}
    for entry in metadata.entry_points(group=group):
        found.setdefault(entry.name, []).append(entry)
    return found


def _describe(entry: metadata.EntryPoint) -> str:
    dist = getattr(entry, "dist", None)
    owner = " of %s %s" % (dist.metadata["Name"], dist.version) if dist is not None else ""
    return "entry point %s '%s = %s'%s" % (entry.group, entry.name, entry.value, owner)


def _lookup(name: str, builtins: Dict[str, str], group: str, kind: str, plugin_type: type):
    if not isinstance(name, str) or not name:
        raise PluginError("%s name must be a non-empty string, got %r" % (kind, name))
    if name in builtins:
        return _load_object(builtins[name])
    entries = _entry_points(group).get(name)
    if not entries:
        raise PluginError("unknown %s %r (known: %s)" % (kind, name, ", ".join(available(group))))
    if len(entries) > 1:
        raise PluginError("%s %r is registered twice: %s" % (kind, name, "; ".join(_describe(e) for e in entries)))
    entry = entries[0]
    try:
        plugin = entry.load()
    except Exception as error:  # any import-time failure of third-party code is reported, not raised through
        raise PluginError("%s plugin %r failed to import (%s): %s: %s"
                          % (kind, name, _describe(entry), type(error).__name__, error)) from None
    if not isinstance(plugin, plugin_type):
        raise PluginError("%s plugin %r (%s) is a %s, not a uav4pe_mission_planner.registry.%s"
                          % (kind, name, _describe(entry), type(plugin).__name__, plugin_type.__name__))
    if plugin.name != name:
        raise PluginError("%s plugin %r (%s) calls itself %r; the entry point's name must be the plugin's name"
                          % (kind, name, _describe(entry), plugin.name))
    return plugin


def formulation_plugin(name: str) -> FormulationPlugin:
    """The formulation registered as `name` (built in, or from an installed package's entry point)."""
    return _lookup(name, _BUILTIN_FORMULATIONS, FORMULATION_GROUP, "formulation", FormulationPlugin)


def policy_plugin(name: str) -> PolicyPlugin:
    """The policy registered as `name` (built in, or from an installed package's entry point)."""
    return _lookup(name, _BUILTIN_POLICIES, POLICY_GROUP, "policy", PolicyPlugin)


def available(group: str) -> List[str]:
    """Names of the built-in and installed formulations (`FORMULATION_GROUP`) or policies (`POLICY_GROUP`)."""
    builtins = _BUILTIN_FORMULATIONS if group == FORMULATION_GROUP else _BUILTIN_POLICIES
    installed = sorted(n for n in _entry_points(group) if n not in builtins)
    return list(builtins) + installed
