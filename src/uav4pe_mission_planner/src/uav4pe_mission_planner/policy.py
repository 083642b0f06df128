"""Mission policies: ``make_policy(config, seed)`` -> an object with ``reset()``, ``act()`` and ``observe()``.

    policy = make_policy(load_config("conf7.1"), seed=0)
    policy.reset()
    action, info = policy.act()            # action: int 0..4 (STAY_ON_GROUND, HOVER, EXPLORE, INSPECT, LAND)
    policy.observe(action, observation)    # observation: observed flight state int 0..4

conf0 (policy 'always_explore') gets `AlwaysExplorePolicy`; every other configuration a `POMCPPolicy` planning
on the UAV4PE POMDP with the configuration's solver settings and belief updater. `info` is a `DecisionInfo`.
The caller stops after ``config.n_steps`` decisions (the policies count them in ``info.step``).
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Callable, Optional, Tuple

import numpy as np

from uav4pe_environments.vocabulary import ACTION_KEYS, N_ACTIONS, Action

from .belief import ExactBayesFilter, UnweightedParticleFilter
from .config import MissionConfig
from .pomcp import POMCPPlanner, POMCPSettings


@dataclass
class DecisionInfo:
    """What one decision did (all policies fill every field)."""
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

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def _check_action_observation(action, observation):
    for label, value in (("action", action), ("observation", observation)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= int(value) < N_ACTIONS:
            raise ValueError("%s must be an int in 0..%d, got %r" % (label, N_ACTIONS - 1, value))


class POMCPPolicy:
    """POMCP on the UAV4PE model, one fresh tree per decision, belief updated from (action, observation)."""

    name = "pomcp"

    def __init__(self, config: MissionConfig, seed: int, clock: Callable[[], float] = time.perf_counter,
                 backend: str = "auto"):
        self.config = config
        self.seed = int(seed)
        self.clock = clock
        self.backend = backend
        self.model = config.model()
        solver = config.solver
        self.settings = POMCPSettings(
            tree_queries=solver.tree_queries, exploration_constant=solver.exploration_constant,
            max_depth=config.max_depth, max_time_s=solver.max_time_s,
            rollout_policy=None if solver.rollout_policy == "random" else ACTION_KEYS.index(solver.rollout_policy),
            default_action=None if solver.default_action is None else ACTION_KEYS.index(solver.default_action))
        self._planner: Optional[POMCPPlanner] = None
        self.reset()

    def reset(self) -> None:
        """Start a new mission: fresh generators from the seed, belief = Landed with certainty."""
        plan_seed, filter_seed = np.random.SeedSequence(self.seed).spawn(2)
        plan_rng = np.random.default_rng(plan_seed)
        if self._planner is None:
            self._planner = POMCPPlanner(self.model, self.settings, rng=plan_rng, backend=self.backend,
                                         clock=self.clock)
        else:
            self._planner.rng = plan_rng  # keep the preallocated tree
        if self.config.solver.belief == "exact":
            self.updater = ExactBayesFilter(self.model)
        else:
            count = self.config.solver.particle_count or self.config.solver.tree_queries
            self.updater = UnweightedParticleFilter(self.model, count, np.random.default_rng(filter_seed))
        self.belief = self.updater.initial()
        self.step = 0

    def belief_probabilities(self) -> Tuple[float, ...]:
        return tuple(float(p) for p in self.belief.probabilities(self.model.n_states))

    def act(self) -> Tuple[int, DecisionInfo]:
        action, plan = self._planner.plan(self.belief)
        info = DecisionInfo(step=self.step, tree_queries=plan.tree_queries, planning_time_s=plan.planning_time_s,
                            root_values=plan.root_values, root_visits=plan.root_visits,
                            belief=self.belief_probabilities(), policy=self.name, nodes=plan.nodes,
                            default_action_used=plan.default_action_used,
                            belief_depletions=self.updater.depletions, error=plan.error)
        self.step += 1
        return int(action), info

    def observe(self, action: int, observation: int) -> None:
        _check_action_observation(action, observation)
        self.belief = self.updater.update(self.belief, int(action), int(observation))


class AlwaysExplorePolicy:
    """conf0's baseline: Explore at every decision. The belief is tracked exactly for the info record only."""

    name = "always_explore"

    def __init__(self, config: MissionConfig, seed: int, clock: Callable[[], float] = time.perf_counter):
        self.config = config
        self.seed = int(seed)
        self.clock = clock
        self.model = config.model()
        self.updater = ExactBayesFilter(self.model)
        self.reset()

    def reset(self) -> None:
        self.updater.depletions = 0
        self.belief = self.updater.initial()
        self.step = 0

    def act(self) -> Tuple[int, DecisionInfo]:
        start = self.clock()
        action = int(Action.EXPLORE)
        info = DecisionInfo(step=self.step, tree_queries=0, planning_time_s=self.clock() - start,
                            root_values=(math.nan,) * N_ACTIONS, root_visits=(0,) * N_ACTIONS,
                            belief=tuple(float(p) for p in self.belief.probs), policy=self.name,
                            belief_depletions=self.updater.depletions)
        self.step += 1
        return action, info

    def observe(self, action: int, observation: int) -> None:
        _check_action_observation(action, observation)
        self.belief = self.updater.update(self.belief, int(action), int(observation))


def make_policy(config: MissionConfig, seed: int, clock: Callable[[], float] = time.perf_counter):
    """The configuration's policy: AlwaysExplore for policy 'always_explore' (conf0), POMCP otherwise."""
    if config.policy == "always_explore":
        return AlwaysExplorePolicy(config, seed, clock=clock)
    if config.policy == "pomcp":
        return POMCPPolicy(config, seed, clock=clock)
    raise ValueError("%s: unknown policy %r" % (config.source or config.name, config.policy))
