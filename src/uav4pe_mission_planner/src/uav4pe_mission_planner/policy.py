"""Mission policies: ``make_policy(config, seed)`` -> an object with ``reset()``, ``act()`` and ``observe()``.

    policy = make_policy(load_config("conf7.1"), seed=0)
    policy.reset()
    command, info = policy.act()              # a navigation command, int 0..4 (STAY_ON_GROUND ... LAND)
    policy.observe(command, flight_state)     # what followed: the navigation's flight state, int 0..4
    policy.observe_report(command, report)    # or everything the navigation reports (formulation.NavigationReport)

The configuration names the policy (``policy:``, looked up in `registry`) and the formulation it plans on
(``formulation:``); conf0 names ``always_explore``, the published configurations ``pomcp`` on the published
formulation. A harness that can tell more than the flight state calls ``observe_report`` when the policy has it
(the headless simulator and the planner node do); the formulation turns the report into its observation and
each of its actions into a navigation command. `info` is a `DecisionInfo`. The caller stops after
``config.n_steps`` decisions (the policies count them in ``info.step``).

`FormulationPolicy` does that bookkeeping for any policy: a new policy implements ``_reset_belief()``,
``_decide() -> (action, DecisionInfo)`` and ``_update(action, observation)``.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Optional, Tuple

import numpy as np
from uav4pe_environments.vocabulary import N_ACTIONS, N_FLIGHT_STATES, Action

from .belief import CompiledParticleFilter, ExactBayesFilter, UnweightedParticleFilter
from .config import ConfigError, MissionConfig, resolve_action
from .formulation import FormulationError, NavigationReport
from .generative import CompiledGenerativePOMDP
from .pomcp import POMCPPlanner, POMCPSettings
from .pomdp import TabularPOMDP
from .registry import PolicyPlugin, policy_plugin


@dataclass
class DecisionInfo:
    """What one decision did (all policies fill every field). `root_values` and `root_visits` are indexed by the
    formulation's actions, `belief` by the five flight states (the belief summed over the formulation's states);
    `log_fields` holds what the policy adds to the run log's decision event (the search tree, a belief detail)."""
    step: int
    tree_queries: int
    planning_time_s: float
    root_values: Tuple[float, ...]
    root_visits: Tuple[int, ...]
    belief: Tuple[float, ...]
    policy: str
    nodes: int = 0
    default_action_used: bool = False
    belief_depletions: int = 0
    error: str = ""
    log_fields: Dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def _check_int(label: str, value, count: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= int(value) < count:
        raise ValueError("%s must be an int in 0..%d, got %r" % (label, count - 1, value))
    return int(value)


def make_belief_updater(config: MissionConfig, model, rng: np.random.Generator):
    """The configuration's belief updater for `model`: exact Bayes (tabular models only) or BasicPOMCP's
    unweighted particle filter (compiled for a `CompiledGenerativePOMDP`)."""
    solver = config.solver
    if solver.belief == "exact":
        if not isinstance(model, TabularPOMDP):
            raise ConfigError("%s: key 'solver.belief': exact needs a tabular formulation; formulation %s is "
                              "generative (use particle)" % (config.source or config.name, config.formulation_spec.name))
        return ExactBayesFilter(model)
    count = solver.particle_count or solver.tree_queries
    recover = config.formulation.recover_belief
    if isinstance(model, CompiledGenerativePOMDP):
        return CompiledParticleFilter(model, count, rng, recover=recover)
    return UnweightedParticleFilter(model, count, rng, recover=recover)


class FormulationPolicy:
    """The protocol's bookkeeping on a formulation: commands out, observations in, decision count."""

    name = "policy"

    def __init__(self, config: MissionConfig, seed: int, clock: Callable[[], float] = time.perf_counter):
        self.config = config
        self.seed = int(seed)
        self.clock = clock
        self.formulation = config.formulation
        self.model = self.formulation.model
        self.step = 0
        self._last_action: Optional[int] = None

    def reset(self) -> None:
        """Start a new mission: the initial belief, fresh generators from the seed."""
        self.step = 0
        self._last_action = None
        self._reset_belief()

    def act(self) -> Tuple[int, DecisionInfo]:
        action, info = self._decide()
        info.step = self.step
        self.step += 1
        self._last_action = int(action)
        return self.formulation.command(int(action)), info

    def observe(self, action: int, observation: int) -> None:
        """What followed `action` (the navigation command): the navigation's flight state only."""
        command = _check_int("action", action, N_ACTIONS)
        state = _check_int("observation", observation, N_FLIGHT_STATES)
        self.observe_report(command, NavigationReport(flight_state=state))

    def observe_report(self, action: int, report: NavigationReport) -> None:
        """What followed `action` (the navigation command), as the navigation reports it."""
        command = _check_int("action", action, N_ACTIONS)
        own = self._last_action
        if own is None or self.formulation.command(own) != command:
            own = self.formulation.action_for_command(command)  # the navigation did something else: believe it
            if own is None:
                raise FormulationError("formulation %s has no action that sends the navigation command %d"
                                       % (self.formulation.name, command))
        observation = self.formulation.observation(report)
        _check_int("observation of formulation %s" % self.formulation.name, observation, self.model.n_observations)
        self._update(own, observation)

    def _summary(self, probs) -> Tuple[Tuple[float, ...], Dict[str, Any]]:
        detail = self.formulation.belief_detail(probs)
        return self.formulation.flight_state_belief(probs), ({"belief_detail": detail} if detail else {})

    # --- what a policy implements ---------------------------------------------------------------------------
    def _reset_belief(self) -> None:
        raise NotImplementedError

    def _decide(self) -> Tuple[int, DecisionInfo]:
        raise NotImplementedError

    def _update(self, action: int, observation: int) -> None:
        raise NotImplementedError


class POMCPPolicy(FormulationPolicy):
    """POMCP on the configuration's formulation, one fresh tree per decision, belief updated from (action,
    observation). With ``solver.tree_log_depth`` > 0 each decision's tree goes to the run log."""

    name = "pomcp"

    def __init__(self, config: MissionConfig, seed: int, clock: Callable[[], float] = time.perf_counter,
                 backend: str = "auto"):
        super().__init__(config, seed, clock)
        self.backend = backend
        solver = config.solver
        if solver.rollout_policy == "random":
            rollout = None
        elif solver.rollout_policy == "formulation":
            rollout = self.formulation.rollout_policy()
        else:
            rollout = resolve_action(self.formulation, solver.rollout_policy)
        self.settings = POMCPSettings(
            tree_queries=solver.tree_queries, exploration_constant=solver.exploration_constant,
            max_depth=config.max_depth, max_time_s=solver.max_time_s, rollout_policy=rollout,
            final_action=solver.final_action,
            default_action=None if solver.default_action is None else resolve_action(self.formulation,
                                                                                    solver.default_action))
        self._planner: Optional[POMCPPlanner] = None
        self.reset()

    def _reset_belief(self) -> None:
        plan_seed, filter_seed = np.random.SeedSequence(self.seed).spawn(2)
        plan_rng = np.random.default_rng(plan_seed)
        if self._planner is None:
            self._planner = POMCPPlanner(self.model, self.settings, rng=plan_rng, backend=self.backend,
                                         clock=self.clock)
        else:
            self._planner.rng = plan_rng  # keep the preallocated tree
        self.updater = make_belief_updater(self.config, self.model, np.random.default_rng(filter_seed))
        self.belief = self.updater.initial()

    def belief_probabilities(self) -> Tuple[float, ...]:
        return tuple(float(p) for p in self.belief.probabilities(self.model.n_states))

    def _decide(self) -> Tuple[int, DecisionInfo]:
        action, plan = self._planner.plan(self.belief)
        belief, log_fields = self._summary(self.belief.probabilities(self.model.n_states))
        depth = self.config.solver.tree_log_depth
        if depth > 0 and not plan.default_action_used:
            log_fields["tree"] = self._planner.tree_snapshot(depth, self.config.solver.tree_log_children)
        info = DecisionInfo(step=self.step, tree_queries=plan.tree_queries, planning_time_s=plan.planning_time_s,
                            root_values=plan.root_values, root_visits=plan.root_visits, belief=belief,
                            policy=self.name, nodes=plan.nodes, default_action_used=plan.default_action_used,
                            belief_depletions=self.updater.depletions, error=plan.error, log_fields=log_fields)
        return int(action), info

    def _update(self, action: int, observation: int) -> None:
        self.belief = self.updater.update(self.belief, action, observation)


class AlwaysExplorePolicy(FormulationPolicy):
    """conf0's baseline: Explore at every decision. The belief is tracked for the info record only."""

    name = "always_explore"

    def __init__(self, config: MissionConfig, seed: int, clock: Callable[[], float] = time.perf_counter):
        super().__init__(config, seed, clock)
        self.action = self.formulation.action_for_command(int(Action.EXPLORE))
        if self.action is None:
            raise FormulationError("policy always_explore: formulation %s has no action that sends Explore"
                                   % self.formulation.name)
        self.reset()

    def _reset_belief(self) -> None:
        if isinstance(self.model, TabularPOMDP):
            self.updater = ExactBayesFilter(self.model)
        else:
            self.updater = make_belief_updater(self.config, self.model, np.random.default_rng(self.seed))
        self.belief = self.updater.initial()

    def _decide(self) -> Tuple[int, DecisionInfo]:
        start = self.clock()
        belief, log_fields = self._summary(self.belief.probabilities(self.model.n_states))
        info = DecisionInfo(step=self.step, tree_queries=0, planning_time_s=self.clock() - start,
                            root_values=(math.nan,) * self.model.n_actions, root_visits=(0,) * self.model.n_actions,
                            belief=belief, policy=self.name, belief_depletions=self.updater.depletions,
                            log_fields=log_fields)
        return self.action, info

    def _update(self, action: int, observation: int) -> None:
        self.belief = self.updater.update(self.belief, action, observation)


def _build_pomcp(formulation, parameters, config, seed, clock):
    return POMCPPolicy(config, seed, clock=clock)


def _build_always_explore(formulation, parameters, config, seed, clock):
    return AlwaysExplorePolicy(config, seed, clock=clock)


POMCP_PLUGIN = PolicyPlugin(name="pomcp", build=_build_pomcp,
                            description="POMCP (BasicPOMCP.jl semantics); settings in the solver: block")
ALWAYS_EXPLORE_PLUGIN = PolicyPlugin(name="always_explore", build=_build_always_explore,
                                     description="Explore at every decision (conf0's baseline)")


def make_policy(config: MissionConfig, seed: int, clock: Callable[[], float] = time.perf_counter):
    """The configuration's policy on its formulation (after the model checker has passed the formulation)."""
    formulation = config.formulation
    formulation.check()
    plugin = policy_plugin(config.policy)
    return plugin.build(formulation, config.policy_parameters, config, seed, clock)
