"""Run pomdp-py 1.3.5.1's POMCP on any `TabularPOMDP` (for the benchmark and the cross-implementation tests).

pomdp-py is a benchmark/test-only dependency (the development profile, requirements/development.txt). Its models sample with Python's global
`random` module (pomdp-py's own rollout does too), so `seed_everything(seed)` makes a run reproducible.
"""
from __future__ import annotations

import bisect
import random
import time
from dataclasses import dataclass
from typing import List, Sequence, Tuple

import numpy as np

from .pomdp import TabularPOMDP

INSTALL_HINT = ("pomdp-py is not installed; install the development profile, which holds the benchmark "
                "dependencies, with: ./setup.sh development")


def import_pomdp_py():
    """Import pomdp_py or raise ImportError with the install command."""
    try:
        import pomdp_py  # noqa: F401
    except ImportError as error:
        raise ImportError(INSTALL_HINT) from error
    return pomdp_py


def seed_everything(seed: int) -> None:
    random.seed(seed)


@dataclass
class PyPlanResult:
    action: int
    root_values: Tuple[float, ...]
    root_visits: Tuple[int, ...]
    sims: int
    planning_time_s: float


def _indexed_class(base, prefix):
    """A hashable pomdp-py State/Action/Observation subclass identified by an index."""

    class Indexed(base):
        def __init__(self, index):
            self.index = index

        def __hash__(self):
            return self.index

        def __eq__(self, other):
            return isinstance(other, Indexed) and other.index == self.index

        def __repr__(self):
            return "%s%d" % (prefix, self.index)

    Indexed.__name__ = base.__name__ + "Index"
    return Indexed


class TabularAgentFactory:
    """pomdp-py model classes built once per `TabularPOMDP`; `agent(particles)` makes a fresh Agent."""

    def __init__(self, model: TabularPOMDP):
        pomdp_py = import_pomdp_py()
        self.pomdp_py = pomdp_py
        self.model = model
        t_cum = np.cumsum(model.T, axis=2).tolist()
        z_cum = np.cumsum(model.Z, axis=2).tolist()
        rewards = model.R.tolist()
        n_s, n_a, n_o = model.n_states, model.n_actions, model.n_observations

        State = _indexed_class(pomdp_py.State, "S")
        ActionT = _indexed_class(pomdp_py.Action, "A")
        Observation = _indexed_class(pomdp_py.Observation, "O")
        states = [State(i) for i in range(n_s)]
        actions = [ActionT(i) for i in range(n_a)]
        observations = [Observation(i) for i in range(n_o)]

        def draw(cum_row):
            return min(bisect.bisect_right(cum_row, random.random()), len(cum_row) - 1)

        class Transition(pomdp_py.TransitionModel):
            def sample(self, state, action):
                return states[draw(t_cum[state.index][action.index])]

            def probability(self, next_state, state, action):
                return float(model.T[state.index, action.index, next_state.index])

            def get_all_states(self):
                return list(states)

        class ObservationModel(pomdp_py.ObservationModel):
            def sample(self, next_state, action):
                return observations[draw(z_cum[action.index][next_state.index])]

            def probability(self, observation, next_state, action):
                return float(model.Z[action.index, next_state.index, observation.index])

            def get_all_observations(self):
                return list(observations)

        class Reward(pomdp_py.RewardModel):
            def sample(self, state, action, next_state):
                return rewards[state.index][action.index]

        class RandomPolicy(pomdp_py.RolloutPolicy):
            def sample(self, state):
                return random.choice(actions)

            def get_all_actions(self, state=None, history=None):
                return list(actions)

            def rollout(self, state, history=None):
                return random.choice(actions)

        self.states, self.actions, self.observations = states, actions, observations
        self._classes = (Transition, ObservationModel, Reward, RandomPolicy)

    def agent(self, particles: Sequence[int]):
        Transition, ObservationModel, Reward, RandomPolicy = self._classes
        belief = self.pomdp_py.Particles([self.states[int(s)] for s in particles])
        return self.pomdp_py.Agent(belief, RandomPolicy(), Transition(), ObservationModel(), Reward())

    def planner(self, tree_queries: int, max_depth: int, exploration_constant: float):
        return self.pomdp_py.POMCP(max_depth=max_depth, discount_factor=self.model.discount,
                                   num_sims=tree_queries, exploration_const=exploration_constant,
                                   rollout_policy=self._classes[3]())

    def plan_fresh(self, particles: Sequence[int], tree_queries: int, max_depth: int,
                   exploration_constant: float) -> PyPlanResult:
        """One decision of pomdp-py's POMCP from a fresh tree."""
        agent = self.agent(particles)
        planner = self.planner(tree_queries, max_depth, exploration_constant)
        start = time.perf_counter()
        action = planner.plan(agent)
        elapsed = time.perf_counter() - start
        values, visits = [], []
        for a in self.actions:
            node = agent.tree[a] if a in agent.tree.children else None
            n = node.num_visits if node is not None else 0
            visits.append(int(n))
            values.append(float(node.value) if n > 0 else float("nan"))
        return PyPlanResult(action=action.index, root_values=tuple(values), root_visits=tuple(visits),
                            sims=planner.last_num_sims, planning_time_s=elapsed)


def initial_particles(model: TabularPOMDP, n: int, rng: np.random.Generator) -> List[int]:
    cum = np.cumsum(model.initial_belief())
    return np.minimum(np.searchsorted(cum, rng.random(n), side="right"), model.n_states - 1).tolist()


def run_episode(factory: TabularAgentFactory, steps: int, tree_queries: int, max_depth: int,
                exploration_constant: float, env_rng: np.random.Generator, seed: int,
                reuse_tree: bool = False) -> float:
    """Discounted return of one episode of pomdp-py's POMCP acting on the model itself as the environment; the
    true start state is drawn from b0 with `env_rng`. The belief is pomdp-py's own (tree particles plus its
    reinvigoration). With ``reuse_tree=False`` (default) the search tree is dropped after each belief update, so
    every decision gets exactly `tree_queries` fresh simulations, as in BasicPOMCP."""
    model = factory.model
    seed_everything(seed)
    state = int(np.minimum(np.searchsorted(np.cumsum(model.initial_belief()), env_rng.random(), side="right"),
                           model.n_states - 1))
    agent = factory.agent(initial_particles(model, tree_queries, np.random.default_rng(seed)))
    planner = factory.planner(tree_queries, max_depth, exploration_constant)
    total, discount = 0.0, 1.0
    for _ in range(steps):
        action = planner.plan(agent)
        state, observation, reward = model.step(state, action.index, env_rng)
        total += discount * reward
        discount *= model.discount
        real_action, real_observation = factory.actions[action.index], factory.observations[observation]
        agent.update_history(real_action, real_observation)
        planner.update(agent, real_action, real_observation)
        if not reuse_tree:
            agent.tree = None
    return total
