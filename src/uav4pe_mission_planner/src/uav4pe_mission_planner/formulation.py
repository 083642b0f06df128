"""Formulations: a POMDP plus the two mappings that connect it to the navigation.

A `Formulation` is the one object a researcher writes to try a new mission-planning model:

* ``model``: the POMDP (`pomdp.TabularPOMDP`, any generative `pomdp.POMDP`, or a
  `generative.CompiledGenerativePOMDP` whose numba-jitted step the compiled POMCP calls);
* ``observation(report)``: what the navigation reports (a `NavigationReport`: flight state, battery fraction,
  explored fraction, surface under the UAV, target found, mission time) -> an observation index of the model;
* ``command(action)``: an action index of the model -> the navigation command it sends
  (`uav4pe_environments.vocabulary.Action`);
* ``state_flight_states``: the navigation flight state of each model state, for the belief summarised over the
  five flight states (what the planner's Action message and the run log carry); ``belief_detail(probs)`` adds a
  formulation's own summary to the run log; ``rollout_policy()`` may give POMCP a rollout policy that knows the
  problem (``solver.rollout_policy: formulation``).

Formulations are registered by name (`registry`); a configuration names one under ``formulation:``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Optional, Sequence, Tuple

import numpy as np
from uav4pe_environments.vocabulary import ACTION_NAMES, FLIGHT_STATE_NAMES, N_ACTIONS, N_FLIGHT_STATES, Surface

from .pomdp import POMDP, ModelError, check_model

#: the fields of a NavigationReport besides the flight state (what a formulation may ask for)
REPORT_FIELDS = ("battery_fraction", "explored_fraction", "surface_type", "target_found", "mission_time_s")


class FormulationError(ValueError):
    """A formulation cannot be built or used (the message names the formulation and the problem)."""


@dataclass(frozen=True)
class NavigationReport:
    """What the navigation reports at a decision (uav4pe_msgs/MissionState carries the same fields).

    Only the flight state is always known; a harness that cannot tell a field leaves it None, and a formulation
    that needs it says so (`require`)."""
    flight_state: int
    battery_fraction: Optional[float] = None
    explored_fraction: Optional[float] = None
    surface_type: Optional[int] = None     # vocabulary.Surface: 0 safe, 1 unknown, -3 dangerous
    target_found: Optional[bool] = None
    mission_time_s: Optional[float] = None

    def __post_init__(self):
        state = self.flight_state
        if isinstance(state, bool) or not isinstance(state, (int, np.integer)) or not 0 <= int(state) < N_FLIGHT_STATES:
            raise ValueError("flight_state must be an int in 0..%d, got %r" % (N_FLIGHT_STATES - 1, state))
        for name in ("battery_fraction", "explored_fraction"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, (int, float, np.floating)) and 0.0 <= value <= 1.0):
                raise ValueError("%s must be a fraction in 0..1, got %r" % (name, value))
        if self.surface_type is not None and int(self.surface_type) not in tuple(int(s) for s in Surface):
            raise ValueError("surface_type must be one of %s, got %r"
                             % (", ".join("%d (%s)" % (s, s.name) for s in Surface), self.surface_type))
        if self.mission_time_s is not None and not (math.isfinite(self.mission_time_s) and self.mission_time_s >= 0):
            raise ValueError("mission_time_s must be >= 0, got %r" % (self.mission_time_s,))

    def require(self, field: str, formulation: str):
        """The value of `field`; a clear error when the harness did not report it."""
        value = getattr(self, field)
        if value is None:
            raise FormulationError("formulation %s needs the navigation's %s in its observation, but the report "
                                   "has none (the harness gives only the flight state)" % (formulation, field))
        return value


class Formulation:
    """A POMDP and its mappings to and from the navigation (see the module docstring).

    `commands[a]` is the navigation command of action a; by default actions named as the vocabulary names the
    five commands map to them. `state_flight_states[s]` is the flight state of model state s; by default states
    named as the flight states map to them. Subclasses override `observation` unless the observations are named as
    the flight states (then the flight state is the observation)."""

    def __init__(self, name: str, model: POMDP, commands: Optional[Sequence[int]] = None,
                 state_flight_states: Optional[Sequence[int]] = None, source: str = ""):
        self.name = name
        self.model = model
        self.source = source
        if commands is None:
            commands = _by_name(model.action_names, ACTION_NAMES, "action", name,
                                "give commands= (the navigation command of each action)")
        self.commands = tuple(int(c) for c in commands)
        if len(self.commands) != model.n_actions or not all(0 <= c < N_ACTIONS for c in self.commands):
            raise FormulationError("formulation %s: commands must give one navigation command 0..%d per action (%d "
                                   "actions), got %r" % (name, N_ACTIONS - 1, model.n_actions, self.commands))
        if state_flight_states is None:
            try:
                state_flight_states = _by_name(model.state_names, FLIGHT_STATE_NAMES, "state", name, "")
            except FormulationError:
                state_flight_states = None
        self.state_flight_states = None if state_flight_states is None else np.asarray(state_flight_states,
                                                                                       dtype=np.int64)
        if self.state_flight_states is not None and (
                self.state_flight_states.shape != (model.n_states,)
                or np.any((self.state_flight_states < 0) | (self.state_flight_states >= N_FLIGHT_STATES))):
            raise FormulationError("formulation %s: state_flight_states must give a flight state 0..%d for each of "
                                   "the %d states" % (name, N_FLIGHT_STATES - 1, model.n_states))
        self._observation_is_flight_state = tuple(model.observation_names) == FLIGHT_STATE_NAMES

    # --- the mappings ---------------------------------------------------------------------------------------
    def observation(self, report: NavigationReport) -> int:
        """The observation index of what the navigation reports."""
        if self._observation_is_flight_state:
            return int(report.flight_state)
        raise FormulationError("formulation %s: its observations are not the flight states, so it must define "
                               "observation(report)" % self.name)

    def command(self, action: int) -> int:
        """The navigation command (vocabulary.Action) of model action `action`."""
        return self.commands[action]

    def action_for_command(self, command: int) -> Optional[int]:
        """The first model action that sends `command`, or None."""
        for action, sent in enumerate(self.commands):
            if sent == command:
                return action
        return None

    # --- summaries for messages and logs --------------------------------------------------------------------
    def flight_state_belief(self, probs: np.ndarray) -> Tuple[float, ...]:
        """The belief summed over the five flight states (nan everywhere when states have no flight state)."""
        if self.state_flight_states is None:
            return (math.nan,) * N_FLIGHT_STATES
        out = np.bincount(self.state_flight_states, weights=np.asarray(probs, dtype=np.float64),
                          minlength=N_FLIGHT_STATES)
        return tuple(float(p) for p in out)

    def belief_detail(self, probs: np.ndarray) -> Dict[str, object]:
        """A formulation's own summary of the belief for the run log (default: none)."""
        return {}

    def rollout_policy(self) -> Optional[np.ndarray]:
        """A formulation's own rollout policy for POMCP (``solver.rollout_policy: formulation``): an (S, A) matrix
        of action probabilities per state, or None (the default) when it has none."""
        return None

    def recover_belief(self, action: int, observation: int) -> Optional[np.ndarray]:
        """A belief (probabilities over the states) that `observation` allows, for a particle filter that no
        particle survived (a compiled generative formulation's filter draws from it); None (the default) keeps the
        prediction."""
        return None

    def per_command(self, values: Sequence[float], visits: Sequence[int]) -> Tuple[Tuple[float, ...], Tuple[int, ...]]:
        """Root values and visits by navigation command (best value and summed visits of the actions that send
        it; nan and 0 for a command no action sends), for the planner's Action message."""
        best = [math.nan] * N_ACTIONS
        count = [0] * N_ACTIONS
        for action, command in enumerate(self.commands):
            value = float(values[action])
            if not math.isnan(value) and (math.isnan(best[command]) or value > best[command]):
                best[command] = value
            count[command] += int(visits[action])
        return tuple(best), tuple(count)

    def check(self) -> None:
        """The model checker on the model; raises ModelError naming the formulation."""
        try:
            check_model(self.model)
        except ModelError as error:
            raise ModelError("formulation %s: %s" % (self.name, error)) from None


def _by_name(names: Sequence[str], vocabulary_names: Sequence[str], kind: str, formulation: str, hint: str):
    index = {n: i for i, n in enumerate(vocabulary_names)}
    missing = [n for n in names if n not in index]
    if missing:
        raise FormulationError("formulation %s: %s name(s) %s are not navigation names (%s)%s"
                               % (formulation, kind, ", ".join(map(repr, missing)), ", ".join(vocabulary_names),
                                  "; " + hint if hint else ""))
    return [index[n] for n in names]
